#include "engine/tank_probes.hpp"
#include "scene/build.hpp"
#include "scene/scene.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>

using namespace slosh;
using engine::Vec;

namespace {

// The head of every 2D scene below: l0 = 0.01 m, a short end time (only t = 0 is read).
std::string scene_head(const std::string& name) {
  return "format = 1\nname = \"" + name + "\"\ndimension = 2\n[simulation]\nl0 = 0.01\nend_time = 0.1\n";
}

// A 2D box tank 0.3 m wide with water 0.2 m deep at l0 = 0.01 m, hydrostatic, at t = 0.
std::string tank_scene(const std::string& extra = "") {
  return scene_head("probe-tank") + R"([fluid.region]
kind = "tank"
fill_height = 0.2
[[walls]]
name = "tank"
shape = "box"
min = [0.0, 0.0]
max = [0.3, 0.4]
)" + extra;
}

// A 2D scene's fluid at t = 0 and the quadrature of its first wall, for the load tests below.
struct LoadCase {
  scene::Setup<2> setup;
  engine::WallQuadrature<2> quad;
  engine::CellGrid<2> grid;
  LoadCase(const std::string& file, const std::string& text)
      : setup(scene::build_setup<2>(scene::load_scene(test::write_temp(file, text)))),
        quad(engine::make_wall_quadrature<2>(setup.meshes[0].vertices, setup.meshes[0].faces,
                                             engine::kForceQuadratureSpacing * setup.model.l0)) {}
  void limit() { engine::limit_to_open_side<2>(quad, setup.walls.index(0), setup.model.re); }
  engine::WallLoad load() { return engine::wall_load<2>(setup.particles, setup.model, quad, engine::RigidState{}, Eigen::Vector3d::Zero(), grid); }
};

}  // namespace

TEST_CASE("wave gauge reads a flat surface at the fill height, not at the top particle centres", "[probes]") {
  for (double fill : {0.2, 0.2037}) {
    const scene::Scene sc = scene::load_scene(test::write_temp("gauge.toml", tank_scene()), {fmt::format("fluid.region.fill_height={}", fill)});
    const scene::Setup<2> s = scene::build_setup<2>(sc);
    // The seeded surface lies half a spacing above the top row, wherever fill_height cuts the lattice.
    double top = 0;
    for (const auto& p : s.particles.position) top = std::max(top, p.y());
    const double surface = top + 0.5 * s.model.l0;
    std::vector<double> scratch;
    const double h = engine::wave_elevation<2>(s.particles, s.model, Vec<2>(0.15, 0.05), Vec<2>(0.15, 0.35), scratch);
    INFO("fill " << fill << ": top row " << top << " m, gauge " << 0.05 + h << " m");
    // The half-density level of the kernel sum sits at the lattice's edge to within 0.1 l0 (a
    // square lattice's rows against the smooth kernel; measured 0.2 mm at l0 = 1 cm).
    CHECK(std::abs(0.05 + h - surface) <= 0.1 * s.model.l0);
    // A gauge above the water reads NaN; one entirely under water reads its whole length.
    CHECK(std::isnan(engine::wave_elevation<2>(s.particles, s.model, Vec<2>(0.15, 0.3), Vec<2>(0.15, 0.39), scratch)));
    CHECK(engine::wave_elevation<2>(s.particles, s.model, Vec<2>(0.15, 0.02), Vec<2>(0.15, 0.1), scratch) == Approx(0.08));
  }
}

TEST_CASE("wall quadrature covers each wall's area exactly", "[probes]") {
  // 2D: the 0.3 x 0.4 rectangle's perimeter; 3D: a unit-ish box's surface.
  const std::vector<double> rect = {0, 0, 0, 0.3, 0, 0, 0.3, 0.4, 0, 0, 0.4, 0};
  const std::vector<int> segs = {0, 1, 1, 2, 2, 3, 3, 0};
  double perimeter = 0;
  for (double a : engine::make_wall_quadrature<2>(rect, segs, 0.007).area) perimeter += a;
  CHECK(perimeter == Approx(1.4).epsilon(1e-12));
  const geometry::TriangleMesh box = geometry::make_box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.5, 0.2, 0.35));
  std::vector<double> v;
  std::vector<int> f;
  for (const auto& p : box.vertices) v.insert(v.end(), {p.x(), p.y(), p.z()});
  for (const auto& t : box.triangles) f.insert(f.end(), {t[0], t[1], t[2]});
  const auto q = engine::make_wall_quadrature<3>(v, f, 0.01);
  double area = 0;
  for (double a : q.area) area += a;
  CHECK(area == Approx(2 * (0.5 * 0.2 + 0.5 * 0.35 + 0.2 * 0.35)).epsilon(1e-12));
  for (std::size_t k = 0; k < q.point.size(); ++k)  // every point lies on the box's surface
    CHECK(std::min({q.point[k].x(), 0.5 - q.point[k].x(), q.point[k].y(), 0.2 - q.point[k].y(), q.point[k].z(), 0.35 - q.point[k].z()}) < 1e-12);
}

TEMPLATE_TEST_CASE_SIG("the pressure load on a tank holding hydrostatic water is its weight", "[probes]", ((int D), D), 2, 3) {
  // At t = 0 the pressure is exactly rho g (h - z): the Neumann extrapolation to the walls is exact,
  // the floor carries rho g h over its area, the side walls' loads cancel, and the total is the
  // weight of the seeded water, N rho l0^d g (per metre of depth in 2D).
  const std::string text = D == 2 ? tank_scene()
                                   : std::string(R"(format = 1
name = "probe-tank-3d"
dimension = 3
[simulation]
l0 = 0.02
end_time = 0.1
[fluid.region]
kind = "tank"
fill_height = 0.2
[[walls]]
name = "tank"
shape = "box"
min = [0.0, 0.0, 0.0]
max = [0.3, 0.2, 0.4]
)");
  const scene::Scene sc = scene::load_scene(test::write_temp("load.toml", text));
  scene::Setup<D> s = scene::build_setup<D>(sc);
  const scene::WallMesh& m = s.meshes[0];
  auto quad = engine::make_wall_quadrature<D>(m.vertices, m.faces, engine::kForceQuadratureSpacing * s.model.l0);
  engine::CellGrid<D> grid;
  const double weight = s.particles.size() * 1000.0 * std::pow(s.model.l0, D) * 9.81;
  for (bool limited : {false, true}) {
    // The limit to each side's open fluid (the run's setting) reads the same inside a box tank.
    if (limited) engine::limit_to_open_side<D>(quad, s.walls.index(0), s.model.re);
    const engine::WallLoad load = engine::wall_load<D>(s.particles, s.model, quad, engine::RigidState{}, Eigen::Vector3d::Zero(), grid);
    INFO("limited " << limited << ": load " << load.force.transpose() << ", weight " << weight);
    CHECK(load.force[D - 1] == Approx(-weight).epsilon(1e-9));
    for (int a = 0; a < D - 1; ++a) CHECK(std::abs(load.force[a]) < 1e-9 * weight);
  }
}

TEST_CASE("in a tank with acute corners the limit to the open side reads every wet point", "[probes]") {
  // A triangular 2D tank with 30-degree floor corners: along a floor point's inward normal the
  // other wall of the tank lies closer than re near each corner, yet the fluid beside that line
  // is in front of it. A tank with one convex interior has no surface to read through, so the
  // limited load must equal the unlimited one, point for point.
  const std::string text = scene_head("wedge") + R"([fluid.region]
kind = "tank"
fill_height = 0.15
[[walls]]
name = "tank"
shape = "polygon"
vertices = [[0.0, 0.0], [0.6, 0.0], [0.3, 0.1732]]
)";
  LoadCase c("wedge.toml", text);
  REQUIRE(c.setup.particles.size() > 100);
  const engine::WallLoad plain = c.load();
  c.limit();
  std::size_t stopped = 0;  // points whose inward normal meets the other wall within re
  for (const auto& b : c.quad.backstop) stopped += (b[0].normal.squaredNorm() > 0.0 || b[1].normal.squaredNorm() > 0.0) ? 1 : 0;
  CHECK(stopped > 0);
  const engine::WallLoad limited = c.load();
  INFO("plain " << plain.force.transpose() << ", limited " << limited.force.transpose() << ", " << stopped << " points with a backstop");
  CHECK(limited.force == plain.force);
  CHECK(limited.wetted_area == plain.wetted_area);
}

TEST_CASE("a solid wall thinner than re carries the load of the fluid on its wet side only", "[probes]") {
  // A U-shaped solid vessel whose walls (15 mm) are thinner than re (21 mm at l0 = 1 cm), holding
  // hydrostatic water in its cavity. Every outer face lies within re of the water through the
  // solid; read from there, the water would push on the dry faces too and the vessel would carry
  // about twice the weight (the wine glass did: 1.20 N for 0.59 N of wine).
  const std::string text = scene_head("thin-vessel") + R"([fluid.region]
kind = "vessel"
wall = "cup"
fill_height = 0.165
[[walls]]
name = "cup"
shape = "polygon"
vertices = [[0.0, 0.0], [0.3, 0.0], [0.3, 0.3], [0.285, 0.3], [0.285, 0.015], [0.015, 0.015], [0.015, 0.3], [0.0, 0.3]]
[[walls]]
name = "room"
shape = "box"
min = [-0.1, -0.1]
max = [0.4, 0.5]
)";
  // (The closed "room" after the cup would be a solid body by the tank rule, but a vessel region
  // seeds the cup's cavity alone: it never asks which closed wall is the tank.)
  LoadCase c("thin.toml", text);
  REQUIRE(c.setup.particles.size() > 100);
  // The initial pressure is rho g (H - y), H the seeded surface, so the wet faces carry rho g (H -
  // floor) over the cavity's 0.27 m floor, and the walls' sideways loads cancel. (Not the particles'
  // weight: the cavity does not start on the seeding lattice, which holds 3 % more particles.)
  const double floor = 0.015, width = 0.27;
  const double wet_load = 1000.0 * 9.81 * (c.setup.free_surface_level - floor) * width;
  // Without the limit: the case does put the dry faces within re of the water.
  const engine::WallLoad through = c.load();
  INFO("read through the solid: " << through.force.transpose() << ", wet faces " << wet_load);
  CHECK(-through.force.y() > 1.5 * wet_load);
  c.limit();
  const engine::WallLoad load = c.load();
  INFO("wet side only: " << load.force.transpose());
  CHECK(load.force.y() == Approx(-wet_load).epsilon(1e-9));
  CHECK(std::abs(load.force.x()) < 1e-9 * wet_load);
}

TEST_CASE("the floor under an obstacle is covered: tank and obstacle together carry the water's weight", "[probes]") {
  // A 0.1 x 0.1 m block standing on the 0.3 m floor, water 0.2 m deep at l0 = 1 cm, hydrostatic at
  // t = 0. Its footprint holds no water; read without the cover, the floor there read the water
  // beside the block (the loads summed to 8 % over the weight at l0 = 2 cm).
  LoadCase tank("covered.toml", tank_scene("[[walls]]\nname = \"block\"\nshape = \"box\"\nmin = [0.1, 0.0]\nmax = [0.2, 0.1]\n"));
  tank.limit();
  engine::WallQuadrature<2> block = engine::make_wall_quadrature<2>(tank.setup.meshes[1].vertices, tank.setup.meshes[1].faces,
                                                                    engine::kForceQuadratureSpacing * tank.setup.model.l0);
  engine::limit_to_open_side<2>(block, tank.setup.walls.index(1), tank.setup.model.re);
  auto loads = [&] {
    const double t = tank.load().force.y();
    const double b = engine::wall_load<2>(tank.setup.particles, tank.setup.model, block, engine::RigidState{}, Eigen::Vector3d::Zero(), tank.grid).force.y();
    return std::array<double, 2>{t, b};
  };
  const double rho_g = 1000.0 * 9.81, H = tank.setup.free_surface_level;
  const double floor_open = rho_g * H * 0.2, block_top = rho_g * (H - 0.1) * 0.1;  // the uncovered floor; the block's top
  const auto before = loads();
  INFO("without the cover: tank " << before[0] << ", block " << before[1] << " N/m");
  CHECK(-(before[0] + before[1]) > 1.03 * (floor_open + block_top));
  engine::mark_covered_sides<2>(tank.quad, tank.setup.walls, engine::RigidState{}, engine::kCoveredSideOffset * tank.setup.model.l0);
  engine::mark_covered_sides<2>(block, tank.setup.walls, engine::RigidState{}, engine::kCoveredSideOffset * tank.setup.model.l0);
  const auto after = loads();
  INFO("covered: tank " << after[0] << ", block " << after[1] << " N/m; expected " << floor_open << " and " << block_top);
  CHECK(after[0] == Approx(-floor_open).epsilon(1e-9));
  CHECK(after[1] == Approx(-block_top).epsilon(1e-9));
}
