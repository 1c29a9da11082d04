#include "core/error.hpp"
#include "geometry/mesh.hpp"
#include "geometry/mesh_check.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>

using namespace slosh::geometry;

using slosh::test::uv_sphere;

namespace {

MeshReport check(const TriangleMesh& m, bool indexed = true, MeshCheckOptions o = {}) { return check_mesh(m, o, indexed); }


}  // namespace

TEST_CASE("a clean closed box checks clean", "[mesh_check]") {
  const MeshReport r = check(make_box(Vec3(0, 0, 0), Vec3(0.6, 0.2, 0.8)));
  CHECK(r.vertices == 8);
  CHECK(r.triangles == 12);
  CHECK(r.components == 1);
  CHECK(r.boundary_edges == 0);
  CHECK(r.inconsistent_edges == 0);
  CHECK(r.signed_volume == Approx(0.6 * 0.2 * 0.8).epsilon(1e-12));
  CHECK(r.verdict == Verdict::usable);
}

TEST_CASE("a box with one face missing has one open loop of 4 edges: not usable", "[mesh_check]") {
  TriangleMesh m = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 2);
  const MeshReport r = check(m);
  CHECK(r.boundary_edges == 4);
  CHECK(r.open_loops == 1);
  CHECK(r.verdict == Verdict::unusable);
}

TEST_CASE("a flipped face is three inconsistent edges: usable with warnings", "[mesh_check]") {
  TriangleMesh m = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  std::swap(m.triangles[5][1], m.triangles[5][2]);
  const MeshReport r = check(m);
  CHECK(r.inconsistent_edges == 3);
  CHECK(r.boundary_edges == 0);
  CHECK(r.verdict == Verdict::warnings);
}

TEST_CASE("a duplicated vertex is reported in indexed formats and welded", "[mesh_check]") {
  TriangleMesh m = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.vertices.push_back(m.vertices[m.triangles[0][0]]);
  m.triangles[0][0] = static_cast<int>(m.vertices.size()) - 1;
  const MeshReport r = check(m, true);
  CHECK(r.duplicate_vertices == 1);
  CHECK(r.boundary_edges == 0);  // welded before the topology checks
  CHECK(r.verdict == Verdict::warnings);
  CHECK(check(m, false).verdict == Verdict::usable);  // STL stores no shared vertices: welding is expected
}

TEST_CASE("a degenerate triangle is reported", "[mesh_check]") {
  TriangleMesh m = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.triangles.push_back({0, 0, 1});
  const MeshReport r = check(m);
  CHECK(r.degenerate_triangles == 1);
  CHECK(r.verdict == Verdict::warnings);
}

TEST_CASE("two boxes touching along an edge make a non-manifold edge: not usable", "[mesh_check]") {
  TriangleMesh a = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const TriangleMesh b = make_box(Vec3(1, 1, 0), Vec3(2, 2, 1));
  const int base = static_cast<int>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const MeshReport r = check(a, false);
  CHECK(r.non_manifold_edges == 1);
  CHECK(r.verdict == Verdict::unusable);
}

TEST_CASE("a box in millimetres is guessed as millimetres with scale 0.001", "[mesh_check]") {
  const MeshReport r = check(make_box(Vec3(0, 0, 0), Vec3(90, 90, 120)));
  CHECK(r.units_guess == "millimetres");
  CHECK(r.suggested_scale == 0.001);
  CHECK(r.verdict == Verdict::warnings);
}

TEST_CASE("an inside-out box has negative volume: usable with warnings", "[mesh_check]") {
  TriangleMesh m = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  const MeshReport r = check(m);
  CHECK(r.signed_volume == Approx(-1.0));
  CHECK(r.inconsistent_edges == 0);
  CHECK(r.verdict == Verdict::warnings);
}

TEST_CASE("repair round trip: the repaired mesh checks clean and encloses the same volume", "[mesh_check]") {
  TriangleMesh m = make_box(Vec3(0, 0, 0), Vec3(1, 2, 3));
  for (auto& t : m.triangles) std::swap(t[1], t[2]);  // inside out
  std::swap(m.triangles[3][1], m.triangles[3][2]);   // and one face flipped back: inconsistent
  m.vertices.push_back(m.vertices[m.triangles[0][0]]);
  m.triangles[0][0] = static_cast<int>(m.vertices.size()) - 1;  // a duplicate
  m.triangles.push_back({1, 1, 2});                              // a degenerate triangle
  RepairLog log;
  const TriangleMesh fixed = repair_mesh(m, log);
  CHECK(log.welded == 1);
  CHECK(log.dropped_degenerate == 1);
  CHECK(log.flipped_outward);
  const MeshReport r = check(fixed);
  CHECK(r.verdict == Verdict::usable);
  CHECK(r.signed_volume == Approx(6.0).epsilon(1e-12));
  const std::string path = slosh::test::temp_dir() + "/repaired.stl";
  write_stl(fixed, path);
  const TriangleMesh back = load_mesh(path, 1.0);
  CHECK(back.triangles.size() == fixed.triangles.size());
  CHECK(check(back, false).verdict == Verdict::usable);
}

TEST_CASE("volume and fill of a box and a sphere against their analytic values", "[mesh_check]") {
  const TriangleMesh box = make_box(Vec3(0, 0, 0), Vec3(2, 3, 4));
  CHECK(volume_below(box, 1.0) == Approx(6.0).epsilon(1e-12));
  CHECK(volume_below(box, 4.0) == Approx(24.0).epsilon(1e-12));
  CHECK(volume_below(box, -1.0) == Approx(0.0).margin(1e-12));
  // A UV sphere with 256 x 128 segments is inscribed in the sphere; its volume falls short by about
  // (2 pi^2 / 3) / N^2 relative for N = 128 rings (4e-4). Bound: 1e-3.
  constexpr double kFacetingError = 1e-3;
  const double r = 0.5;
  const TriangleMesh sphere = uv_sphere(r, 256, 128);
  const MeshReport rep = check(sphere, true);
  CHECK(rep.boundary_edges == 0);
  CHECK(rep.inconsistent_edges == 0);
  CHECK(rep.signed_volume == Approx(4.0 / 3.0 * M_PI * r * r * r).epsilon(kFacetingError));
  for (double h : {0.2, 0.5, 0.8}) {  // cap of height h from the bottom: pi h^2 (3r - h) / 3
    INFO("fill height " << h);
    CHECK(volume_below(sphere, -r + h) == Approx(M_PI * h * h * (3 * r - h) / 3).epsilon(kFacetingError));
  }
  MeshCheckOptions o;
  o.fill_ratio = 0.5;
  o.l0 = 0.01;
  const MeshReport half = check(sphere, true, o);
  CHECK(half.fill_height == Approx(0.0).margin(1e-12));
  CHECK(half.fluid_volume == Approx(2.0 / 3.0 * M_PI * r * r * r).epsilon(kFacetingError));
  // The half sphere's volume in cells of l0^3 = 1e-6 m^3 (the analytic one, not the report's own).
  CHECK(half.particles_estimate == Approx(2.0 / 3.0 * M_PI * r * r * r / 1e-6).epsilon(kFacetingError));
}

TEST_CASE("hard spots: a 30-degree wedge corner and a narrow gap are found at l0", "[mesh_check]") {
  const TriangleMesh wedge = make_prism({Vec2(0, 0), Vec2(1.6, 0), Vec2(0.8, 0.46188)}, 0.0, 0.2);
  MeshCheckOptions o;
  o.l0 = 0.01;
  const MeshReport r = check(wedge, true, o);
  CHECK(r.sharp_concave_edges == 2);  // the two 30-degree floor corners; the 120-degree apex is fine
  const TriangleMesh slab = make_box(Vec3(0, 0, 0), Vec3(1, 1, 0.015));  // 15 mm deep: narrower than re = 21 mm
  CHECK(check(slab, true, o).narrow_gaps > 0);
  CHECK(check(make_box(Vec3(0, 0, 0), Vec3(1, 1, 1)), true, o).narrow_gaps == 0);
}

TEST_CASE("malformed mesh files are clear input errors", "[mesh_check]") {
  const std::string dir = slosh::test::temp_dir();
  { std::ofstream(dir + "/empty.stl"); }
  CHECK_THROWS_AS(load_mesh(dir + "/empty.stl", 1.0), slosh::InputError);
  {
    std::ofstream f(dir + "/truncated.stl", std::ios::binary);
    char header[80] = {};
    f.write(header, 80);
    const unsigned count = 1000;
    f.write(reinterpret_cast<const char*>(&count), 4);
    f.write(header, 60);  // far fewer bytes than 1000 triangles need
  }
  CHECK_THROWS_WITH(load_mesh(dir + "/truncated.stl", 1.0),
                    Catch::Contains("header says 1000 triangles (50084 bytes), but the file has 144 bytes (1 whole triangles and 10 bytes more)"));
  {
    // One whole triangle and 10 bytes of padding after it.
    std::ofstream f(dir + "/padded.stl", std::ios::binary);
    char bytes[80 + 4 + 50 + 10] = {};
    const unsigned count = 1;
    std::memcpy(bytes + 80, &count, 4);
    f.write(bytes, sizeof(bytes));
  }
  CHECK_THROWS_WITH(load_mesh(dir + "/padded.stl", 1.0), Catch::Contains("binary STL with 10 bytes after its last triangle") &&
                                                            Catch::Contains("cut the file to 134 bytes"));
  {
    std::ofstream f(dir + "/none.stl", std::ios::binary);
    char bytes[84] = {};
    f.write(bytes, sizeof(bytes));
  }
  CHECK_THROWS_WITH(load_mesh(dir + "/none.stl", 1.0), Catch::Contains("binary STL with no triangles"));
  { std::ofstream(dir + "/garbage.ply") << "\x01\x02 this is not a mesh \xff\xfe"; }
  CHECK_THROWS_AS(load_mesh(dir + "/garbage.ply", 1.0), slosh::InputError);
  { std::ofstream(dir + "/lines.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"; }
  CHECK_THROWS_AS(load_mesh(dir + "/lines.obj", 1.0), slosh::InputError);
}

TEST_CASE("a fill height is taken as given, below z = 0 too, and one outside the mesh is flagged", "[mesh_check]") {
  // A box from z = -0.8 to 0: a fill height of -0.2 m is a real height (it was the "none" value).
  const TriangleMesh low = make_box(Vec3(0, 0, -0.8), Vec3(0.6, 0.2, 0.0));
  auto has = [](const MeshReport& r, const std::string& text) {
    for (const auto& f : r.findings)
      if (f.what.find(text) != std::string::npos) return true;
    return false;
  };
  MeshCheckOptions o;
  o.fill_height = -0.2;
  const MeshReport r = check(low, true, o);
  CHECK(r.fluid_volume == Approx(0.6 * 0.2 * 0.6).epsilon(1e-12));
  CHECK_FALSE(has(r, "lies"));
  o.fill_height = 0.5;  // above the lid: all of it, with a warning
  const MeshReport above = check(low, true, o);
  CHECK(above.fluid_volume == Approx(0.6 * 0.2 * 0.8).epsilon(1e-12));
  CHECK(has(above, "lies above the mesh"));
  CHECK(above.verdict == Verdict::warnings);
  o.fill_height = -1.0;  // below the floor
  CHECK(has(check(low, true, o), "lies below the mesh"));
  // With a flipped triangle the fill cannot be computed, and the report says so.
  TriangleMesh flipped = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  MeshCheckOptions half;
  half.fill_ratio = 0.5;
  const MeshReport f = check(flipped, true, half);
  CHECK(f.fluid_volume < 0.0);
  CHECK(has(f, "fill not computed"));
}

TEST_CASE("overlapping parts, fills without particles and sub-millimetre models are flagged", "[mesh_check]") {
  auto has = [](const MeshReport& r, const std::string& text) {
    for (const auto& f : r.findings)
      if (f.what.find(text) != std::string::npos) return true;
    return false;
  };
  auto joined = [](TriangleMesh a, const TriangleMesh& b) {
    const int offset = static_cast<int>(a.vertices.size());
    a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (auto t : b.triangles) a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    return a;
  };
  // Two 0.2 m cubes overlapping by 0.1 m on each axis: the summed volume (0.016 m^3) counts the
  // shared 0.001 m^3 twice, and the report says the parts may intersect.
  const TriangleMesh overlap = joined(make_box(Vec3(0, 0, 0), Vec3(0.2, 0.2, 0.2)), make_box(Vec3(0.1, 0.1, 0.1), Vec3(0.3, 0.3, 0.3)));
  const MeshReport o = check(overlap, true);
  CHECK(o.overlapping_parts == 1);
  CHECK(has(o, "overlap in their bounding boxes"));
  // A body inside the tank (nested box) and two parts side by side are not flagged.
  CHECK(check(joined(make_box(Vec3(0, 0, 0), Vec3(1, 1, 1)), make_box(Vec3(0.4, 0.4, 0.4), Vec3(0.6, 0.6, 0.6))), true).overlapping_parts == 0);
  CHECK(check(joined(make_box(Vec3(0, 0, 0), Vec3(1, 1, 1)), make_box(Vec3(2, 0, 0), Vec3(3, 1, 1))), true).overlapping_parts == 0);
  // A fill that holds no particle at l0 is not usable (slosh run refuses it); fewer than one
  // neighbourhood is a warning, as in slosh run.
  const TriangleMesh cube = make_box(Vec3(0, 0, 0), Vec3(0.2, 0.2, 0.2));
  MeshCheckOptions coarse;
  coarse.fill_ratio = 0.5;
  coarse.l0 = 1.0;
  const MeshReport none = check(cube, true, coarse);
  CHECK(none.verdict == Verdict::unusable);
  CHECK(has(none, "no particle to seed"));
  coarse.l0 = 0.05;  // 0.004 m^3 / 1.25e-4 m^3 = 32 particles
  const MeshReport few = check(cube, true, coarse);
  CHECK(few.verdict == Verdict::warnings);
  CHECK(has(few, "fewer than one particle's neighbourhood"));
  coarse.l0 = 0.02;
  CHECK(check(cube, true, coarse).verdict == Verdict::usable);
  coarse.fill_ratio = 0.0;  // at the floor: no fluid
  const MeshReport empty = check(cube, true, coarse);
  CHECK(has(empty, "lies at the bottom of the mesh"));
  CHECK(empty.verdict == Verdict::unusable);
  // A model 0.2 nm across is no tank.
  TriangleMesh tiny = cube;
  for (auto& v : tiny.vertices) v *= 1e-9;
  CHECK(has(check(tiny, true), "smaller than any tank"));
}

TEST_CASE("an open wall's rim is no defect when the mesh is checked as an open wall", "[mesh_check]") {
  // A 0.2 m square plate (a baffle): as a tank it is not watertight, as an open wall it is usable.
  TriangleMesh plate;
  plate.vertices = {Vec3(0, 0, 0), Vec3(0.2, 0, 0), Vec3(0.2, 0, 0.2), Vec3(0, 0, 0.2)};
  plate.triangles = {{0, 1, 2}, {0, 2, 3}};
  const MeshReport tank = check(plate, true);
  CHECK(tank.verdict == Verdict::unusable);
  MeshCheckOptions open;
  open.open_wall = true;
  open.fill_ratio = 0.5;  // an open wall holds no fill: ignored
  const MeshReport wall = check(plate, true, open);
  CHECK(wall.verdict == Verdict::usable);
  CHECK(wall.boundary_edges == 4);
  CHECK(wall.fluid_volume < 0.0);
  bool rim_noted = false;
  for (const auto& f : wall.findings) rim_noted |= f.what.find("open wall: 4 boundary edges") != std::string::npos;
  CHECK(rim_noted);
}
