#include "engine/probes.hpp"
#include "engine/simulation.hpp"
#include "scene/build.hpp"
#include "scene/scene.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>

using namespace slosh;

namespace {

// A CI-sized 2D tank: 0.3 m wide, water 0.2 m deep, l0 = 0.01 m (600 particles), 1.5 s.
std::string small_tank(const std::string& extra = "") {
  return R"(format = 1
name = "small-tank"
dimension = 2
[simulation]
l0 = 0.01
end_time = 1.5
[fluid]
density = 1000.0
viscosity = 1.0e-6
[fluid.region]
kind = "tank"
fill_height = 0.2
[[walls]]
name = "tank"
shape = "box"
min = [0.0, 0.0]
max = [0.3, 0.4]
)" + extra;
}

struct RunResult {
  double bottom_pressure_mean = 0;  // Pa, over the last 0.5 s
  double max_speed = 0;             // m/s over the run
  std::size_t lost = 0;
  bool finite = true;
  double profile_rms = 0;           // Pa, rms of P - rho g (surface - y) over non-surface particles at the end
  double surface_level = 0;         // m, mean height of the surface particles away from the side walls, at the end
  std::vector<double> final_positions;  // m, x y per particle in seed-id order
  std::vector<double> final_pressures;  // Pa, seed-id order
  std::vector<std::uint32_t> final_memory_order;  // seed ids in the engine's memory order
};

RunResult run_small_tank(const std::string& extra = "", int steps_limit = -1) {
  const scene::Scene sc = scene::load_scene(test::write_temp("small-tank.toml", small_tank(extra)));
  scene::Setup<2> setup = scene::build_setup<2>(sc);
  engine::Simulation<2> sim(std::move(setup.model), std::move(setup.walls), std::move(setup.particles));
  RunResult r;
  double sum = 0;
  int samples = 0;
  while (sim.time() < sc.end_time && (steps_limit < 0 || static_cast<int>(sim.steps()) < steps_limit)) {
    const engine::StepReport rep = sim.step(1e300);
    // A refused step leaves the time where it was: without this the loop would never end.
    REQUIRE_FALSE(rep.collapsed);
    r.lost += rep.lost + rep.nonfinite;
    if (rep.lost + rep.nonfinite) break;
    for (const auto& v : sim.particles().velocity) r.max_speed = std::max(r.max_speed, v.norm());
    if (sim.time() >= sc.end_time - 0.5) {
      sum += engine::sample_pressure<2>(sim.particles(), engine::Vec<2>(0.15, 0.0), sim.model().re);
      ++samples;
    }
  }
  r.bottom_pressure_mean = samples ? sum / samples : 0.0;
  const auto& p = sim.particles();
  double level_sum = 0;
  int level_count = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.is_surface[i] && p.position[i].x() > 0.05 && p.position[i].x() < 0.25 && p.position[i].y() > 0.1) {
      level_sum += p.position[i].y();
      ++level_count;
    }
  r.surface_level = level_count ? level_sum / level_count : 0.0;
  double sq = 0;
  int count = 0;
  r.final_positions.assign(2 * p.size(), 0.0);
  r.final_pressures.assign(p.size(), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    r.finite &= p.position[i].allFinite() && std::isfinite(p.pressure[i]);
    r.final_positions[2 * p.id[i]] = p.position[i].x();  // by seed id: independent of memory order
    r.final_positions[2 * p.id[i] + 1] = p.position[i].y();
    r.final_pressures[p.id[i]] = p.pressure[i];
    r.final_memory_order.push_back(p.id[i]);
    if (p.is_surface[i]) continue;
    const double expected = 1000.0 * 9.81 * (r.surface_level - p.position[i].y());
    sq += (p.pressure[i] - expected) * (p.pressure[i] - expected);
    ++count;
  }
  r.profile_rms = std::sqrt(sq / std::max(count, 1));
  return r;
}

}  // namespace

TEST_CASE("water at rest in a small 2D tank holds hydrostatic pressure, loses nothing", "[slow][hydrostatic]") {
  const RunResult r = run_small_tank();
  CHECK(r.lost == 0);
  CHECK(r.finite);
  // MPS puts P = 0 on the surface particles, half a spacing below the free surface, so the
  // discrete solution is close to rho g (y_s - y) with y_s the surface particles' height (the
  // bracket below says how close). Over this short run the square seed is still rearranging
  // towards the close packing (the reference, ModelOptions::reference_packing), which first
  // expands it by up to n0(square)/n0(close) - 1 = 1.3 %: the column's height (y_s + l0/2) must stay
  // within 2 % of the fill height, and the probe within 2.5 % (the l0/2h offset) + 2 % of rho g h.
  const double theory = 1000.0 * 9.81 * 0.2;
  constexpr double kSurfaceOffset = 0.01 / (2 * 0.2);
  constexpr double kTolerance = 0.01, kVolumeTolerance = 0.02;
  constexpr double kRestSpeedFraction = 0.25;  // of sqrt(2 g l0)
  INFO("surface particles at " << r.surface_level << " m, probe " << r.bottom_pressure_mean << " Pa");
  CHECK(std::abs(r.surface_level + 0.005 - 0.2) / 0.2 <= kVolumeTolerance);
  CHECK(std::abs(r.bottom_pressure_mean - theory) / theory <= kSurfaceOffset + kVolumeTolerance);
  // The free surface lies between the surface particles' centres and half a spacing above them: with
  // the paper's gradient (P_j - P_i) the bottom reads rho g y_s, with the neighbour-minimum reference
  // (the default, ModelOptions::gradient_reference) the near-surface rows carry a little more
  // (this run: 1950.6 Pa, between rho g y_s = 1921.8 and rho g (y_s + l0/2) = 1970.9 Pa).
  const double lowest = 1000.0 * 9.81 * r.surface_level, highest = 1000.0 * 9.81 * (r.surface_level + 0.005);
  CHECK(r.bottom_pressure_mean >= lowest - kTolerance * theory);
  CHECK(r.bottom_pressure_mean <= highest + kTolerance * theory);
  // Every particle's pressure follows the hydrostatic line. Measured: rms 4.3 Pa, 0.11 % of the
  // bottom value; 0.5 % leaves room for a different summation order (thread count) while a PPE cut
  // short or a layer with the wrong free-surface flags (tens of Pa each) fails it.
  constexpr double kProfileRmsFraction = 0.005;  // of rho g h
  INFO("rms deviation from the hydrostatic line " << r.profile_rms << " Pa");
  CHECK(r.profile_rms <= kProfileRmsFraction * theory);
  // At rest means at rest: speeds stay far below the free-fall speed over a spacing, sqrt(2 g l0) =
  // 0.44 m/s. The square seed is not an equilibrium of the neighbour-minimum gradient, which moves it
  // toward an even spacing: 0.064 m/s at most over this run (0.021 in frames 0.02 s apart with the
  // paper's P_j - P_i, which instead pairs particles up later: over [3, 5] s 0.096 against
  // 0.135 m/s, rms 0.015 against 0.017 m/s; docs/decisions.md, "Pairing and the gradient's
  // reference pressure").
  CHECK(r.max_speed < kRestSpeedFraction * std::sqrt(2.0 * 9.81 * 0.01));
}

TEST_CASE("a run repeated with the same thread count is bit-for-bit identical", "[slow][determinism]") {
  const RunResult a = run_small_tank("", 200), b = run_small_tank("", 200);
  REQUIRE(a.final_positions.size() == b.final_positions.size());
  CHECK(a.final_positions == b.final_positions);
}

TEST_CASE("sorting particles along the space-filling curve leaves the physics unchanged", "[slow][reorder]") {
  // The PPE solved far below round-off of the state (1e-13 relative residual) so that the only
  // difference left between the runs is the order of floating-point sums.
  const std::string tight = "[model]\nppe_tolerance = 1e-13\nppe_max_iterations = 5000\n";
  const RunResult plain = run_small_tank(tight + "reorder_interval = 0\n", 150);
  const RunResult sorted = run_small_tank(tight + "reorder_interval = 7\n", 150);
  REQUIRE(plain.final_positions.size() == sorted.final_positions.size());
  double dx = 0, dp = 0, pmax = 0;
  for (std::size_t k = 0; k < plain.final_positions.size(); ++k)
    dx = std::max(dx, std::abs(plain.final_positions[k] - sorted.final_positions[k]));
  for (std::size_t k = 0; k < plain.final_pressures.size(); ++k) {
    dp = std::max(dp, std::abs(plain.final_pressures[k] - sorted.final_pressures[k]));
    pmax = std::max(pmax, std::abs(plain.final_pressures[k]));
  }
  // Round-off: 1e-16 relative per operation, grown by 150 steps of a nearly linear flow, stays many
  // orders below l0 = 0.01 m; a wrong permutation (a field left unsorted) moves particles by l0.
  constexpr double kPositionRoundOff = 1e-12;  // m
  constexpr double kPressureRoundOff = 1e-8;   // relative to the largest pressure
  INFO("largest position difference " << dx << " m, pressure " << dp << " Pa of " << pmax);
  CHECK(dx <= kPositionRoundOff);
  CHECK(dp <= kPressureRoundOff * pmax);
  // The sort really changed the memory order (otherwise this test could not fail).
  CHECK(plain.final_memory_order != sorted.final_memory_order);
}

TEST_CASE("physics terms switched off still give a stable tank at rest", "[slow][hydrostatic]") {
  const RunResult r = run_small_tank("[model]\nviscosity = false\nartificial_viscosity = false\n", 400);
  CHECK(r.lost == 0);
  CHECK(r.finite);
  // With or without the viscous terms the square seed settles at the same few cm/s (measured
  // 0.035 m/s over these 400 steps; the full run above, with them, the same); 0.05 m/s holds it
  // there, where a tank the terms were holding still would run away.
  constexpr double kSettlingSpeed = 0.05;  // m/s
  CHECK(r.max_speed < kSettlingSpeed);
}

// The square seed is denser than the 2D close-packed reference (1.3 %). Held at the reference from
// the first step, the PPE's density term (rho/dt^2) squeezes it in that step: the small tank's
// largest pressure after step 1 is 2.97 rho g h. With model.reference_ramp_time the source's target
// moves from the seed's density to the reference's, and the first step stays at 1.75 rho g h (what
// remains is the start from rest of the wall terms, with the lattice reference as well).
TEST_CASE("the reference ramp keeps the first step from squeezing the square seed", "[hydrostatic]") {
  constexpr double kFirstStepPeak = 2.0;  // rho g h: 1.14x the ramped start, 0.67x the squeezed one
  const double rho_g_h = 1000.0 * 9.81 * 0.2;
  auto first_step_peak = [&](const std::string& ramp) {
    const RunResult r = run_small_tank("[model]\nreference_ramp_time = " + ramp + "\n", 1);
    double peak = 0.0;
    for (double p : r.final_pressures) peak = std::max(peak, p);
    return peak / rho_g_h;
  };
  const double ramped = first_step_peak("0.5"), squeezed = first_step_peak("0.0");
  INFO("largest pressure after step 1: " << ramped << " rho g h with the ramp, " << squeezed << " without");
  CHECK(ramped < kFirstStepPeak);
  CHECK(squeezed > kFirstStepPeak);  // the case the ramp is for: the default start does squeeze
}

TEST_CASE("a time step that collapses stops the run instead of crawling on", "[engine]") {
  // One particle at 10^6 m/s asks for dt = C l0 / 10^6 = 2e-9 s, 5e-6 of C l0 / sqrt(2 g H): a blown-up state
  // (a tank filled to its lid, fluid seeded in a solid), not a flow. The step is refused with the
  // reason and the state is left as it was, for the runner to write out.
  const scene::Scene sc = scene::load_scene(test::write_temp("collapse.toml", small_tank()));
  scene::Setup<2> setup = scene::build_setup<2>(sc);
  setup.particles.velocity[7] = engine::Vec<2>(1e6, 0.0);
  const engine::Vec<2> before = setup.particles.position[7];
  engine::Simulation<2> sim(std::move(setup.model), std::move(setup.walls), std::move(setup.particles));
  const engine::StepReport rep = sim.step(1e300);
  CHECK(rep.collapsed);
  CHECK_THAT(rep.problem, Catch::Contains("the time step fell to") && Catch::Contains("1e+06 m/s"));
  CHECK(sim.steps() == 0);
  CHECK(sim.time() == 0.0);
  CHECK(sim.particles().position[7] == before);
  // At half that speed (a step twice the bound) the step is taken.
  scene::Setup<2> fast = scene::build_setup<2>(sc);
  const double v = 0.5 * fast.model.options.courant * fast.model.l0 / (engine::kCollapsedDtRatio * fast.model.dt_gravity_wave);
  fast.particles.velocity[7] = engine::Vec<2>(v, 0.0);
  engine::Simulation<2> ok(std::move(fast.model), std::move(fast.walls), std::move(fast.particles));
  CHECK_FALSE(ok.step(1e300).collapsed);
  CHECK(ok.steps() == 1);
  // A scene's own dt_max (here 10^6 s, "no cap") does not move the bound: a splash at 10 m/s
  // (dt = 2e-4 s, 2e-10 of that dt_max) is a flow, and its step is taken.
  const scene::Scene uncapped = scene::load_scene(test::write_temp("uncapped.toml", small_tank()), {"simulation.dt_max=1e6"});
  scene::Setup<2> splash = scene::build_setup<2>(uncapped);
  splash.particles.velocity[7] = engine::Vec<2>(10.0, 0.0);
  engine::Simulation<2> wave(std::move(splash.model), std::move(splash.walls), std::move(splash.particles));
  CHECK_FALSE(wave.step(1e300).collapsed);
  CHECK(wave.steps() == 1);
}

TEST_CASE("a scene's dt_max only lowers the step, and a step never outlasts the output intervals", "[engine]") {
  // Above the gravity-wave step the tank at rest loses its pressures (engine/model.cpp): a larger
  // dt_max is held to that step, with a warning naming where it was given.
  const scene::Scene big = scene::load_scene(test::write_temp("bigstep.toml", small_tank()), {"simulation.dt_max=10"});
  scene::Setup<2> setup = scene::build_setup<2>(big);
  CHECK(setup.model.dt_max == setup.model.dt_gravity_wave);
  REQUIRE(setup.warnings.size() == 1);
  CHECK_THAT(setup.warnings[0], Catch::StartsWith("--set simulation.dt_max") && Catch::Contains("above the stable step"));
  // Below it, the scene's value is the cap, with no word.
  const double lower = 0.5 * setup.model.dt_gravity_wave;
  const scene::Scene small = scene::load_scene(test::write_temp("smallstep.toml", small_tank()), {fmt::format("simulation.dt_max={}", lower)});
  scene::Setup<2> capped = scene::build_setup<2>(small);
  CHECK(capped.model.dt_max == lower);
  CHECK(capped.warnings.empty());
  // The caller's limit (the runner passes its probe and frame intervals) bounds the step and says so.
  engine::Simulation<2> sim(std::move(capped.model), std::move(capped.walls), std::move(capped.particles));
  const double interval = 0.25 * lower;
  const engine::StepReport r = sim.step(interval);
  CHECK(r.dt == interval);
  CHECK(r.bound == engine::DtBound::output);
  CHECK(sim.step(1e300).bound == engine::DtBound::maximum);
  // A cap below kShortestStepOfCrossing of the crossing time l0 / sqrt(2 g H) (dt_max or an output
  // interval) is refused, naming its key; at the fraction itself it is taken. The bound does not
  // move with model.courant, whose own step C l0 / sqrt(2 g H) is held to it too.
  const double crossing = setup.model.dt_gravity_wave / big.model.courant;
  const double shortest = scene::kShortestStepOfCrossing * crossing;
  for (const char* key : {"simulation.dt_max", "output.probe_interval", "output.frame_interval"}) {
    const scene::Scene at = scene::load_scene(test::write_temp("cap.toml", small_tank()), {fmt::format("{}={:.17g}", key, shortest * (1 + 1e-12))});
    CHECK_NOTHROW(scene::build_setup<2>(at));
    const scene::Scene below = scene::load_scene(test::write_temp("cap.toml", small_tank()), {fmt::format("{}={:.17g}", key, 0.9 * shortest)});
    CHECK_THROWS_WITH(scene::build_setup<2>(below), Catch::StartsWith(fmt::format("--set {}: {} = ", key, key)) &&
                                                        Catch::Contains("of the time l0 / sqrt(2 g H)"));
    // A Courant number of 1 does not raise the bound: the same cap is still taken.
    const scene::Scene wide = scene::load_scene(test::write_temp("cap.toml", small_tank()),
                                                {fmt::format("{}={:.17g}", key, shortest * (1 + 1e-12)), "model.courant=1"});
    CHECK_NOTHROW(scene::build_setup<2>(wide));
  }
  // A small Courant number is a short step too: C = 0.01 made this kind of tank blow up.
  const scene::Scene slow = scene::load_scene(test::write_temp("cap.toml", small_tank()), {"model.courant=0.01"});
  CHECK_THROWS_WITH(scene::build_setup<2>(slow), Catch::StartsWith("--set model.courant: model.courant = 0.01 caps the time step"));
  const scene::Scene fine = scene::load_scene(test::write_temp("cap.toml", small_tank()), {"model.courant=0.05"});
  CHECK_NOTHROW(scene::build_setup<2>(fine));
}

TEST_CASE("a wall's sinusoid caps the step at its period over kStepsPerMotionPeriod, and one too fast is refused", "[engine]") {
  // A shaker at 1 ms ran to its end at steps of a few ms (exit 0) on a motion it never followed.
  auto shaken = [](double period) {
    return small_tank(fmt::format("[[walls.motion]]\nkind = \"sinusoidal_translation\"\ndirection = [1.0, 0.0]\n"
                                  "amplitude = 0.001\nperiod = {:.17g}\n", period));
  };
  const scene::Setup<2> rest = scene::build_setup<2>(scene::load_scene(test::write_temp("shake.toml", small_tank())));
  const double crossing = rest.model.dt_gravity_wave / rest.model.options.courant;
  const double shortest = scene::kShortestStepOfCrossing * crossing;
  // A slow sinusoid leaves the step alone; a faster one caps it, exactly at period / 20.
  const double slow = 2.0 * scene::kStepsPerMotionPeriod * rest.model.dt_max;
  CHECK(scene::build_setup<2>(scene::load_scene(test::write_temp("shake.toml", shaken(slow)))).model.dt_max == rest.model.dt_max);
  const double fast = 0.5 * scene::kStepsPerMotionPeriod * rest.model.dt_max;
  CHECK(scene::build_setup<2>(scene::load_scene(test::write_temp("shake.toml", shaken(fast)))).model.dt_max ==
        fast / scene::kStepsPerMotionPeriod);
  // A sinusoid that never moves the tank caps nothing: no amplitude, or a start after end_time.
  const std::string still = small_tank("[[walls.motion]]\nkind = \"sinusoidal_translation\"\ndirection = [1.0, 0.0]\n"
                                       "amplitude = 0.0\nperiod = 1e-3\n");
  CHECK(scene::build_setup<2>(scene::load_scene(test::write_temp("shake.toml", still))).model.dt_max == rest.model.dt_max);
  const scene::Scene late = scene::load_scene(test::write_temp("shake.toml", shaken(1e-3)), {"walls.0.motion.0.start=2.0"});
  CHECK(scene::build_setup<2>(late).model.dt_max == rest.model.dt_max);
  // The cap's floor is the shortest step: at it the scene is taken, below it refused, naming the motion.
  CHECK_NOTHROW(scene::build_setup<2>(scene::load_scene(test::write_temp("shake.toml", shaken(scene::kStepsPerMotionPeriod * shortest * (1 + 1e-12))))));
  const scene::Scene too_fast = scene::load_scene(test::write_temp("shake.toml", shaken(0.9 * scene::kStepsPerMotionPeriod * shortest)));
  // The refusal names the period key's line (22), not the [[walls.motion]] table's (18).
  CHECK_THROWS_WITH(scene::build_setup<2>(too_fast), Catch::Contains("shake.toml:22: motion 'sinusoidal_translation': its period / 20 steps") &&
                                                         Catch::Contains("Give a period of at least"));
}

TEST_CASE("a wall that jumps to speed moves at most kWallStepReach l0 a step, and the tank keeps its fluid", "[engine]") {
  // The tank at rest until 0.0105 s, then at 20 m/s at once (no ramp): the fluid's Courant bound
  // does not see the wall, which moved 2.9 l0 in its first step at l0 = 0.02 m and lost a particle.
  constexpr double kSpeed = 20.0, kStart = 0.0105;  // m/s, s: the jump falls inside a step
  const scene::Scene sc = scene::load_scene(test::write_temp("jump.toml", small_tank(fmt::format(
      "[[walls.motion]]\nkind = \"constant_velocity\"\ndirection = [1.0, 0.0]\nspeed = {}\nstart = {}\n", kSpeed, kStart))),
      {"simulation.end_time=0.04"});
  scene::Setup<2> setup = scene::build_setup<2>(sc);
  // A translation moves every point alike: the largest move over an interval is the speed times
  // the part of it after the start.
  CHECK(setup.walls.largest_move(0.0, kStart) == 0.0);
  CHECK(setup.walls.largest_move(0.02, 0.03) == Approx(kSpeed * 0.01).epsilon(1e-12));
  const geometry::Aabb swept = setup.swept;  // the neighbour grid covers the tank's path, as the runner's does
  engine::Simulation<2> sim(std::move(setup.model), std::move(setup.walls), std::move(setup.particles), &swept);
  const double reach = engine::kWallStepReach * sim.model().l0;
  // The case needs the bound: at the step of a tank at rest the wall would move 2 l0 (without the
  // bound the step over the start moved it 1.2 l0; checked). Once the fluid at the wall has the
  // wall's speed, its own Courant bound holds the wall too.
  REQUIRE(kSpeed * sim.model().dt_max > 2.0 * reach);
  while (sim.time() < 0.04) {
    const double t = sim.time();
    const engine::StepReport r = sim.step(1e300);
    REQUIRE_FALSE(r.collapsed);
    INFO("step at t = " << t << " s, dt = " << r.dt << " s: " << r.problem);
    REQUIRE(r.lost + r.nonfinite == 0);
    const double moved = kSpeed * std::max(0.0, t + r.dt - std::max(t, kStart));
    CHECK(moved <= reach * (1.0 + 1e-9));
  }
}

TEST_CASE("the initial state carries its free surface, as the first step finds it", "[engine]") {
  // The run's first frame is the state at t = 0: its surface flags must be set before any step
  // (they were all 0), and be those the first step computes from the same lattice.
  const scene::Scene sc = scene::load_scene(test::write_temp("initial-surface.toml", small_tank()));
  scene::Setup<2> setup = scene::build_setup<2>(sc);
  engine::Simulation<2> sim(std::move(setup.model), std::move(setup.walls), std::move(setup.particles));
  const auto& p = sim.particles();
  double top = -1e300;
  for (const auto& x : p.position) top = std::max(top, x.y());
  const double l0 = sim.model().l0;
  std::size_t flagged = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    flagged += p.is_surface[i];
    if (p.position[i].y() > top - 0.5 * l0) CHECK(p.is_surface[i] == 1);    // the top row
    if (p.position[i].y() < top - 3.0 * l0) CHECK(p.is_surface[i] == 0);    // the bulk, walls included
  }
  CHECK(sim.step(1e300).surface_particles == flagged);
}
