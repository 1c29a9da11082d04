#include "core/timer.hpp"
#include "geometry/mesh.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/wall_index.hpp"
#include "geometry/winding_number.hpp"

#include "support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace slosh::geometry;

using slosh::test::uv_sphere;

namespace {

// The tree's dipole approximation against the exact sum (0.016 measured at 16k triangles with the
// default far_ratio 3): far below the 1/2 from the threshold to either plateau, so the
// approximation cannot flip a point that is not within a hair of the surface or a hole.
constexpr double kTreeTolerance = 0.02;


// Drops the triangles whose centroid lies above z_cut: a hole around the top.
TriangleMesh without_top(TriangleMesh m, double z_cut) {
  std::vector<std::array<int, 3>> kept;
  for (const auto& t : m.triangles)
    if ((m.vertices[t[0]].z() + m.vertices[t[1]].z() + m.vertices[t[2]].z()) / 3.0 <= z_cut) kept.push_back(t);
  m.triangles = kept;
  return m;
}

std::vector<Vec3> random_points(int n, double half_width, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half_width, half_width);
  std::vector<Vec3> p(static_cast<std::size_t>(n));
  for (Vec3& x : p) x = Vec3(u(rng), u(rng), u(rng));
  return p;
}

}  // namespace

TEST_CASE("winding number of a closed sphere and box is 1 inside and 0 outside, tree equal to the exact sum", "[geometry]") {
  // 32 x 16 facets: the flat facets lie within r (1 - cos(pi/16)) = 0.02 of the sphere; points in
  // a band of 0.05 around it are left out, so the analytic answer is the tessellated one.
  const TriangleMesh sphere = uv_sphere(1.0, 32, 16);
  const WindingTree tree(sphere);
  int checked = 0;
  for (const Vec3& p : random_points(3000, 1.5, 1)) {
    if (std::abs(p.norm() - 1.0) < 0.05) continue;
    const double expected = p.norm() < 1.0 ? 1.0 : 0.0;
    REQUIRE(winding_number_exact(sphere, p) == Approx(expected).margin(1e-9));
    REQUIRE(tree(p) == Approx(expected).margin(kTreeTolerance));
    REQUIRE(tree.contains(p) == (p.norm() < 1.0));
    ++checked;
  }
  CHECK(checked > 2000);
  const TriangleMesh box = make_box(Vec3(0, 0, 0), Vec3(2, 1, 1));
  const WindingTree box_tree(box);
  for (const Vec3& q : random_points(2000, 1.5, 2)) {
    const Vec3 p = q + Vec3(1.0, 0.5, 0.5);
    const bool inside = (p.array() > Vec3(0, 0, 0).array()).all() && (p.array() < Vec3(2, 1, 1).array()).all();
    REQUIRE(box_tree(p) == Approx(inside ? 1.0 : 0.0).margin(kTreeTolerance));
  }
  // Inside-out orientation reads -1 inside, still inside by |w|.
  TriangleMesh flipped = box;
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  CHECK(WindingTree(flipped)(Vec3(1, 0.5, 0.5)) == Approx(-1.0).margin(kTreeTolerance));
  CHECK(WindingTree(flipped).contains(Vec3(1, 0.5, 0.5)));
}

TEST_CASE("a sphere with a hole at the top: the winding number keeps interior points inside, ray parity loses some", "[geometry]") {
  // 16 x 12 facets without the top ring (16 triangles above latitude 75 degrees): a hole 0.26 in
  // radius. Rays from points under it leave through the hole and see no wall.
  const TriangleMesh open = without_top(uv_sphere(1.0, 16, 12), 0.95);
  REQUIRE(open.triangles.size() == 16 * 12 * 2 - 2 * 16 - 16);
  const auto winding = make_triangle_index(open);  // automatic: the mesh is open, so winding number
  const auto parity = make_triangle_index(open, InsideTest::ray_parity);
  int parity_wrong = 0, interior = 0;
  constexpr double kStep = 0.05;  // m, lattice of test points (through the centre and (0, 0, 0.8))
  for (int i = -17; i <= 17; ++i)
    for (int j = -17; j <= 17; ++j)
      for (int k = -17; k <= 17; ++k) {
        const Vec3 p = kStep * Vec3(i, j, k);
        if (p.norm() > 0.85) continue;  // clear of the facets (0.03 from the sphere at most)
        ++interior;
        INFO("interior point " << p.transpose());
        REQUIRE(winding->contains(p));
        if (!parity->contains(p)) ++parity_wrong;
      }
  CHECK(interior > 20000);
  CHECK(parity_wrong >= 1);  // the case the winding number is for
  // Outside stays outside, above the hole too (there |w| is 0.27 at 1.1 m).
  for (const Vec3& p : random_points(2000, 1.6, 3)) {
    if (p.norm() < 1.1) continue;
    INFO("exterior point " << p.transpose());
    REQUIRE_FALSE(winding->contains(p));
  }
  CHECK_FALSE(winding->contains(Vec3(0, 0, 1.1)));
}

TEST_CASE("a box with its top face removed: interior points inside, points 0.1 m clear outside", "[geometry]") {
  TriangleMesh open = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  open.triangles.erase(open.triangles.begin() + 2, open.triangles.begin() + 4);  // the z = 1 face
  const WindingTree tree(open);
  const auto parity = make_triangle_index(open, InsideTest::ray_parity);
  int parity_wrong = 0;
  // Below 0.7 of the height the missing face subtends less than half the sphere of directions
  // (w = 5/6 at the centre, 1/2 on the open face itself).
  for (double x = 0.05; x < 1.0; x += 0.1)
    for (double y = 0.05; y < 1.0; y += 0.1)
      for (double z = 0.05; z < 0.71; z += 0.1) {
        INFO("interior point " << x << " " << y << " " << z);
        REQUIRE(tree.contains(Vec3(x, y, z)));
        REQUIRE(tree(Vec3(x, y, z)) == Approx(winding_number_exact(open, Vec3(x, y, z))).margin(kTreeTolerance));
        if (!parity->contains(Vec3(x, y, z))) ++parity_wrong;
      }
  CHECK(parity_wrong >= 1);
  CHECK(tree(Vec3(0.5, 0.5, 0.5)) == Approx(5.0 / 6.0).margin(kTreeTolerance));
  for (const Vec3& q : random_points(2000, 1.0, 4)) {
    const Vec3 p = Vec3(0.5, 0.5, 0.5) + 1.6 * q;
    const bool clear = (p.array() < -0.1).any() || (p.array() > 1.1).any();
    if (!clear) continue;
    INFO("exterior point " << p.transpose());
    REQUIRE_FALSE(tree.contains(p));
  }
}

TEST_CASE("2D winding number: a square reads 1 inside and 0 outside, and survives a gap", "[geometry]") {
  const Polyline2D square = make_rectangle(Vec2(0, 0), Vec2(1, 1));
  CHECK(std::abs(winding_number_2d(square, Vec2(0.3, 0.6))) == Approx(1.0).margin(1e-12));
  CHECK(winding_number_2d(square, Vec2(1.3, 0.6)) == Approx(0.0).margin(1e-12));
  // A square of 40 segments with one missing (a gap of 0.1 m in the top side).
  std::vector<Vec2> ring;
  for (int k = 0; k < 10; ++k) ring.emplace_back(0.1 * k, 0.0);
  for (int k = 0; k < 10; ++k) ring.emplace_back(1.0, 0.1 * k);
  for (int k = 0; k < 10; ++k) ring.emplace_back(1.0 - 0.1 * k, 1.0);
  for (int k = 0; k < 10; ++k) ring.emplace_back(0.0, 1.0 - 0.1 * k);
  Polyline2D gap = make_polygon(ring, true);
  gap.segments.erase(gap.segments.begin() + 25);
  for (double x = 0.05; x < 1.0; x += 0.1)
    for (double y = 0.05; y < 0.9; y += 0.1) {
      INFO("interior point " << x << " " << y);
      REQUIRE(std::abs(winding_number_2d(gap, Vec2(x, y))) >= kWindingInside);
    }
  CHECK(std::abs(winding_number_2d(gap, Vec2(0.45, 1.1))) < kWindingInside);
}

TEST_CASE("check-mesh counts the fill of an open tank with the winding number", "[mesh_check]") {
  TriangleMesh open = make_box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  open.triangles.erase(open.triangles.begin() + 2, open.triangles.begin() + 4);
  MeshCheckOptions o;
  o.fill_ratio = 0.5;
  o.l0 = 0.05;
  const MeshReport r = check_mesh(open, o, false);
  CHECK(r.verdict == Verdict::unusable);  // still not a tank slosh run accepts
  REQUIRE(r.fill_estimated);
  // Lattice cell centres at (i + 1/2)/40: exactly 20 layers below z = 0.5, so the volume is 0.5 to
  // round-off (a layer more or less would be 0.025 off).
  constexpr double kVolumeRoundOff = 1e-12;  // m^3
  CHECK(r.fluid_volume == Approx(0.5).margin(kVolumeRoundOff));
  // 0.5 m^3 at l0 = 0.05 m: 10 layers of 20 x 20 particles.
  CHECK(r.particles_estimate == Approx(10.0 * 20.0 * 20.0).epsilon(0).margin(kVolumeRoundOff / (0.05 * 0.05 * 0.05)));
}

TEST_CASE("winding-number speed: 1e5 points in a 20k-triangle sphere with a hole", "[.][timing]") {
  const TriangleMesh open = without_top(uv_sphere(1.0, 128, 80), 0.999);
  const std::vector<Vec3> points = random_points(100000, 1.2, 5);
  slosh::Stopwatch build;
  const WindingTree tree(open);
  const double build_s = build.seconds();
  slosh::Stopwatch watch;
  int inside = 0;
  for (const Vec3& p : points) inside += tree.contains(p);
  const double tree_s = watch.seconds();
  watch.restart();
  double worst = 0.0;
  for (std::size_t k = 0; k < 200; ++k) worst = std::max(worst, std::abs(tree(points[k]) - winding_number_exact(open, points[k])));
  const double exact_s = watch.seconds() / 200 * points.size();
  WARN(open.triangles.size() << " triangles: tree build " << build_s << " s; 1e5 points " << tree_s << " s; exact sum would take "
                             << exact_s << " s; worst tree error " << worst << "; inside " << inside);
  CHECK(worst < kTreeTolerance);
}
