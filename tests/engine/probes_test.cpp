// Pressure probes on a wall read only the fluid they can see (engine/probes.hpp): fluid round a
// convex edge or behind a wall is left out, the probe's own wall within a quarter spacing is not.
#include "engine/motion.hpp"
#include "engine/probes.hpp"
#include "engine/walls.hpp"
#include "geometry/mesh.hpp"
#include "geometry/primitives.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <optional>

using namespace slosh::engine;
namespace geo = slosh::geometry;

namespace {

constexpr double kL0 = 0.02;  // m, the lattice spacing of the synthetic particles
// Pa: the least-squares fit of a linear field is exact up to the round-off of its moment sums
// (pressures of order 1e4 Pa, a few hundred terms: about 1e-10 Pa); 1e-6 Pa leaves room.
constexpr double kExactFitPa = 1e-6;

// A unit square (2D) or cube (3D) solid at [0, 1]^D.
template <int D>
WallSet<D> unit_block() {
  WallSet<D> walls;
  if constexpr (D == 2) walls.add("block", geo::make_segment_index(geo::make_rectangle(Vec<2>(0, 0), Vec<2>(1, 1))), true);
  else walls.add("block", geo::make_triangle_index(geo::make_box(Vec<3>(0, 0, 0), Vec<3>(1, 1, 1))), true);
  return walls;
}

// Fluid on the block's top (the last axis above 1) carrying a linear field, and fluid banked
// against its face x = 1 below the top at a much higher pressure, as in front of a box hit by a
// dam break. The lattice is offset by half a spacing from both faces.
template <int D>
ParticleSet<D> top_and_face_fluid(double top_value, double face_value) {
  ParticleSet<D> p;
  const int n = 20;  // 0.4 m of fluid on each side
  auto add = [&](const Vec<D>& x, double value) {
    p.resize(p.size() + 1);
    p.position.back() = x;
    p.pressure.back() = value;
  };
  const int side = D == 3 ? 2 * n : 1;
  for (int a = 0; a < 3 * n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < side; ++c) {
        Vec<D> x;
        x[0] = 0.6 + (a + 0.5) * kL0;  // x from 0.6 to 1.8, over the edge at x = 1
        x[D - 1] = 1.0 + (b + 0.5) * kL0;  // above the top
        if constexpr (D == 3) x[1] = 0.1 + (c + 0.5) * kL0;
        add(x, top_value + 2000.0 * (x[0] - 0.95) - 5000.0 * (x[D - 1] - 1.0));
        if (x[0] > 1.0) {
          Vec<D> y = x;
          y[D - 1] = 1.0 - (b + 0.5) * kL0;  // beside the face, below the top
          add(y, face_value);
        }
      }
  return p;
}

template <int D>
Vec<D> on_top(double x, double below = 0.0) {
  Vec<D> v = Vec<D>::Constant(0.5);
  v[0] = x;
  v[D - 1] = 1.0 - below;
  return v;
}

// WallSet::blocked as sample_pressure calls it: with the probe's own face found first.
template <int D>
bool blocked(const WallSet<D>& walls, const Eigen::Vector3d& from, const Eigen::Vector3d& probe, double near_to) {
  const std::optional<slosh::geometry::WallCandidate> own = walls.nearest_face(probe, near_to);
  return walls.blocked(from, probe, near_to, own ? &own->face_normal : nullptr);
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("a probe on a box's top reads the top's fluid, not the face's round the edge", "[probes]", ((int D), D), 2, 3) {
  const WallSet<D> walls = unit_block<D>();
  const ParticleSet<D> fluid = top_and_face_fluid<D>(1000.0, 20000.0);
  const double radius = 2.1 * kL0 * 2.5;  // 0.105 m: past the edge 0.05 m away, to the face's fluid
  const Vec<D> probe = on_top<D>(0.95);
  const double seen = sample_pressure<D>(fluid, probe, radius, &walls, kProbeOwnWallTolerance * kL0);
  const double blind = sample_pressure<D>(fluid, probe, radius);
  // The top's field is linear, so the fit of the fluid it sees is exact at the probe.
  CHECK(seen == Approx(1000.0).epsilon(0).margin(kExactFitPa));
  // Without the test the face's 20 kPa enters the fit (the test would not be needed otherwise).
  CHECK(std::abs(blind - 1000.0) > 100.0);
}

TEMPLATE_TEST_CASE_SIG("a probe within a quarter spacing of a convex edge does not take the side face for its own", "[probes]", ((int D), D), 2, 3) {
  const WallSet<D> walls = unit_block<D>();
  const ParticleSet<D> fluid = top_and_face_fluid<D>(1000.0, 20000.0);
  const double reach = 2.1 * kL0;
  // On the top, 0.24 l0 from the edge with the face x = 1: the face lies within the tolerance, but
  // the probe's nearest face is the top, so the 20 kPa banked against the face stays out.
  const double x = 1.0 - 0.24 * kL0;
  const double seen = sample_pressure<D>(fluid, on_top<D>(x), reach, &walls, kProbeOwnWallTolerance * kL0);
  CHECK(seen == Approx(1000.0 + 2000.0 * (x - 0.95)).epsilon(0).margin(kExactFitPa));
}

TEMPLATE_TEST_CASE_SIG("a probe a little inside its wall still reads; one buried deeper reads nothing", "[probes]", ((int D), D), 2, 3) {
  const WallSet<D> walls = unit_block<D>();
  const ParticleSet<D> fluid = top_and_face_fluid<D>(1000.0, 20000.0);
  const double reach = 2.1 * kL0;  // re, a probe's default radius
  const double tolerance = kProbeOwnWallTolerance * kL0;
  // Up to a quarter spacing inside the top, the probe sees all the top's fluid within its reach
  // (its depth below the crossed face is within the tolerance at any angle), and the fit of that
  // linear field is exact at the probe (the field's value there: 1000 + 2000 (0.7 - 0.95)).
  for (const double depth : {0.2, 0.24}) {
    const double shallow = sample_pressure<D>(fluid, on_top<D>(0.7, depth * kL0), reach, &walls, tolerance);
    const double field = 1000.0 + 2000.0 * (0.7 - 0.95) + 5000.0 * depth * kL0;
    CHECK(shallow == Approx(field).epsilon(0).margin(kExactFitPa));
  }
  // One spacing inside: every particle within reach lies behind the top face, beyond the tolerance.
  const double radius = 3.0 * kL0;  // two rows of the top's fluid within reach of the deep probe
  const double deep = sample_pressure<D>(fluid, on_top<D>(0.7, 1.0 * kL0), radius, &walls, tolerance);
  CHECK(std::isnan(deep));
  CHECK(std::isfinite(sample_pressure<D>(fluid, on_top<D>(0.7, 1.0 * kL0), radius)));  // what the run warns about
}

TEMPLATE_TEST_CASE_SIG("a probe under a few sparse particles reads within their pressures, not the fit's extrapolation",
                       "[probes]", ((int D), D), 2, 3) {
  // A front's first spray on a wall: D + 1 particles about two spacings above the probe, the top
  // one loaded. The plane through them, carried down to the probe, reads -509 kPa (2D; the fit
  // unclamped); the fit may carry the kernel average by at most twice the pressures' spread.
  const WallSet<D> walls = unit_block<D>();
  ParticleSet<D> spray;
  const double loaded = 39000.0;  // Pa
  auto add = [&](double dx, double dy, double height, double value) {
    spray.resize(spray.size() + 1);
    Vec<D> x = on_top<D>(0.5);
    x[0] += dx * kL0;
    if constexpr (D == 3) x[1] += dy * kL0;
    x[D - 1] += height * kL0;
    spray.position.back() = x;
    spray.pressure.back() = value;
  };
  add(-0.6, -0.4, 1.8, 0.0);
  add(0.6, -0.4, 1.9, 0.0);
  if constexpr (D == 3) add(0.0, 0.7, 1.85, 0.0);
  add(0.1, 0.1, 2.0, loaded);
  const double radius = 2.1 * kL0;
  const Vec<D> probe = on_top<D>(0.5);
  double wsum = 0.0, psum = 0.0;
  for (std::size_t j = 0; j < spray.size(); ++j) {
    const double w = kernel_weight((spray.position[j] - probe).norm() / radius, 1.0);
    REQUIRE(w > 0.0);  // every particle within reach
    wsum += w;
    psum += w * spray.pressure[j];
  }
  const double reading = sample_pressure<D>(spray, probe, radius, &walls, kProbeOwnWallTolerance * kL0);
  constexpr double kReachOfSpread = 2.0;  // engine/probes.cpp, kProbeFitReachOfSpread
  CHECK(reading == Approx(psum / wsum - kReachOfSpread * loaded).epsilon(1e-12));
}

TEST_CASE("WallSet::blocked: the end point's depth below its own face decides", "[probes]") {
  const WallSet<2> walls = unit_block<2>();
  const Eigen::Vector3d above(0.5, 1.5, 0.0), beside(1.5, 0.5, 0.0);
  CHECK_FALSE(blocked(walls, above, Eigen::Vector3d(0.5, 1.0, 0.0), 1e-9));     // ends on the top face
  CHECK_FALSE(blocked(walls, above, Eigen::Vector3d(0.5, 0.99, 0.0), 0.011));   // 0.01 inside, tolerance 0.011
  CHECK(blocked(walls, above, Eigen::Vector3d(0.5, 0.99, 0.0), 0.009));         // tolerance 0.009
  CHECK(blocked(walls, beside, Eigen::Vector3d(0.9, 1.0, 0.0), 0.005));         // through the block, 0.1 from the end
  CHECK_FALSE(blocked(walls, Eigen::Vector3d(1.5, 1.5, 0.0), Eigen::Vector3d(1.2, 1.2, 0.0), 0.0));  // nothing between
  // A particle at a grazing angle, 0.4 m along the top: the segment crosses the top 0.4 m from the
  // probe, but the probe is only 0.005 below the face's plane: its own wall.
  CHECK_FALSE(blocked(walls, Eigen::Vector3d(0.1, 1.02, 0.0), Eigen::Vector3d(0.5, 0.995, 0.0), 0.006));
  CHECK(blocked(walls, Eigen::Vector3d(0.1, 1.02, 0.0), Eigen::Vector3d(0.5, 0.995, 0.0), 0.004));
  // Just past the top face's end (outside the block, 0.004 below the top's plane and beside the
  // face x = 1's plane, 0.0057 from the corner): no face within 0.005, so none is its own and the
  // top's fluid is behind the top (the face's plane alone would have let it through).
  CHECK(blocked(walls, Eigen::Vector3d(0.9, 1.05, 0.0), Eigen::Vector3d(1.004, 0.996, 0.0), 0.005));
  // A probe in the corner where the top meets the face x = 1: segments that end there touch.
  // The nearest face is either of the two, and the other one's touch at the end must not block.
  CHECK_FALSE(blocked(walls, Eigen::Vector3d(1.05, 0.95, 0.0), Eigen::Vector3d(1.0, 1.0, 0.0), 0.005));
  CHECK_FALSE(blocked(walls, Eigen::Vector3d(0.95, 1.05, 0.0), Eigen::Vector3d(1.0, 1.0, 0.0), 0.005));
}

TEST_CASE("WallSet::blocked: a moving wall blocks where it stands now, not where it stood", "[probes]") {
  WallSet<2> walls = unit_block<2>();
  MotionSpec slide;
  slide.kind = "constant_velocity";
  slide.axis = Eigen::Vector3d::UnitX();
  slide.speed = 0.5;  // m/s
  slide.where = "test";
  walls.set_motion(0, make_motion(slide));
  walls.set_time(1.0);  // the block now spans x in [0.5, 1.5]
  // x = 1.2 passes through the block where it stands now, x = 0.25 only where it stood.
  CHECK(blocked(walls, Eigen::Vector3d(1.2, -0.2, 0.0), Eigen::Vector3d(1.2, 1.3, 0.0), 0.005));
  CHECK_FALSE(blocked(walls, Eigen::Vector3d(0.25, -0.2, 0.0), Eigen::Vector3d(0.25, 1.3, 0.0), 0.005));
}

// A zero-thickness baffle at x = 0.5 with fluid on both sides at different pressures (a linear
// field on each side, as two columns at different depths): a probe on the baffle sees through its
// own face and mixes the two, and says so; one on either side, beyond the own-face tolerance,
// reads its side alone and says nothing; so does a probe on the baffle with fluid on one side.
TEST_CASE("a probe on a zero-thickness baffle says when it reads both sides", "[probes]") {
  WallSet<2> walls;
  walls.add("tank", geo::make_segment_index(geo::make_rectangle(Vec<2>(0, 0), Vec<2>(1, 1))), true);
  walls.add("baffle", geo::make_segment_index(geo::make_polygon({Vec<2>(0.5, 0.1), Vec<2>(0.5, 1.0)}, false)), false);
  const double near_to = kProbeOwnWallTolerance * kL0, radius = 2.1 * kL0;
  auto left = [](const Vec<2>& x) { return 3000.0 - 9810.0 * x.y(); };   // Pa
  auto right = [](const Vec<2>& x) { return 1000.0 - 9810.0 * x.y() + 500.0 * x.x(); };
  auto block = [&](bool with_right) {
    ParticleSet<2> p;
    for (int a = 0; a < 10; ++a)
      for (int b = 0; b < 10; ++b)
        for (int s = 0; s < (with_right ? 2 : 1); ++s) {
          const Vec<2> x(s == 0 ? 0.5 - (a + 0.5) * kL0 : 0.5 + (a + 0.5) * kL0, 0.3 + b * kL0);
          p.resize(p.size() + 1);
          p.position.back() = x;
          p.pressure.back() = s == 0 ? left(x) : right(x);
        }
    return p;
  };
  const ParticleSet<2> both = block(true), one = block(false);
  const Vec<2> on(0.5, 0.4);
  bool mixed = false;
  const double reading = sample_pressure<2>(both, on, radius, &walls, near_to, &mixed);
  CHECK(mixed);
  // The reading lies between the two sides' fields, away from both: it is of neither side.
  CHECK(std::min(left(on), right(on)) + 100.0 < reading);
  CHECK(reading < std::max(left(on), right(on)) - 100.0);
  // Within the tolerance on either side (0.2 l0 off) the baffle is still the probe's own face: it
  // still mixes, and says so. Beyond it (0.3 l0 off) the probe reads its side's own linear field
  // (it has no own face then, so it cannot be said to mix).
  for (const double sign : {-1.0, 1.0}) {
    bool near_mixed = false;
    sample_pressure<2>(both, Vec<2>(0.5 + sign * 0.2 * kL0, 0.4), radius, &walls, near_to, &near_mixed);
    CHECK(near_mixed);
    const Vec<2> off(0.5 + sign * 0.3 * kL0, 0.4);
    const double side = sample_pressure<2>(both, off, radius, &walls, near_to);
    CHECK(side == Approx(sign < 0 ? left(off) : right(off)).epsilon(0).margin(kExactFitPa));
  }
  bool one_mixed = true;
  CHECK(sample_pressure<2>(one, on, radius, &walls, near_to, &one_mixed) == Approx(left(on)).epsilon(0).margin(kExactFitPa));
  CHECK_FALSE(one_mixed);
  // A probe on the tank's floor (its own face) under water, the fluid within reach all above it.
  ParticleSet<2> pool;
  for (int a = 0; a < 10; ++a)
    for (int b = 0; b < 5; ++b) {
      pool.resize(pool.size() + 1);
      pool.position.back() = Vec<2>(0.1 + (a + 0.5) * kL0, (b + 0.5) * kL0);
      pool.pressure.back() = 1000.0 - 9810.0 * pool.position.back().y();
    }
  bool floor_mixed = true;
  const double floor = sample_pressure<2>(pool, Vec<2>(0.2, 0.0), radius, &walls, near_to, &floor_mixed);
  CHECK(floor == Approx(1000.0).epsilon(0).margin(kExactFitPa));
  CHECK_FALSE(floor_mixed);
}
