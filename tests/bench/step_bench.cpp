// One full Simulation step of a small 2D tank (scenarios/hydrostatic-90-2d.toml at its l0 = 0.01 m:
// 2,400 particles at rest) with the optional physics terms of engine/options.hpp switched off one
// at a time, against all on: "a scene pays only for what it turns on". The ratio counter is the
// variant's step time over the all-on step time, the two tanks stepped in turn.
#include "bench_main.hpp"
#include "bench_support.hpp"
#include "engine/simulation.hpp"
#include "scene/build.hpp"
#include "scene/scene.hpp"

#include <limits>

namespace slosh::bench {
namespace {

struct Variant {
  const char* name;
  bool viscosity, artificial_viscosity, collision;
};
constexpr Variant kVariants[] = {
    {"all_on", true, true, true},
    {"viscosity_off", false, true, true},
    {"artificial_viscosity_off", true, false, true},
    {"collision_off", true, true, false},
    {"all_off", false, false, false},
};

// Steps run before timing: the first step builds the contacts and the PPE matrix pattern from
// nothing, and the warm start of the pressure settles over the next few.
constexpr int kWarmupSteps = 5;

std::unique_ptr<engine::Simulation<2>> make_tank(const Variant& v) {
  static const scene::Scene base = scene::load_scene(source_path("scenarios/hydrostatic-90-2d.toml"));
  scene::Scene sc = base;
  sc.model.viscosity = v.viscosity;
  sc.model.artificial_viscosity = v.artificial_viscosity;
  sc.model.collision = v.collision;
  scene::Setup<2> setup = scene::build_setup<2>(sc);
  auto sim = std::make_unique<engine::Simulation<2>>(std::move(setup.model), std::move(setup.walls), std::move(setup.particles));
  for (int k = 0; k < kWarmupSteps; ++k) sim->step(std::numeric_limits<double>::infinity());
  return sim;
}

void step(benchmark::State& state, const Variant& v, int threads) {
  constexpr double kNoLimit = std::numeric_limits<double>::infinity();  // dt from the model's bounds only
  // The baselines step their own tanks inside the same loop, one step each per timed step, so that
  // each ratio compares steps taken under the same load (the cores are shared; a baseline measured
  // before the loop drifted by up to 2x here).
  const bool is_all_on = std::string(v.name) == kVariants[0].name;
  const bool is_first_count = threads == kThreadCounts[0];
  auto sim = make_tank(v);
  auto all_on = is_all_on ? nullptr : make_tank(kVariants[0]);
  auto one_thread = is_first_count ? nullptr : make_tank(v);
  ThreadScope scope(threads);
  const engine::PhaseTimes before = sim->phase_times();
  long ppe_iterations = 0;
  double variant_s = 0.0, all_on_s = 0.0, one_thread_s = 0.0;
  for (auto _ : state) {
    Stopwatch watch;
    const engine::StepReport r = sim->step(kNoLimit);
    const double seconds = watch.seconds();
    state.SetIterationTime(seconds);
    variant_s += seconds;
    ppe_iterations += r.ppe.iterations;
    if (r.lost + r.nonfinite > 0) {
      fail(state, r.problem);
      break;
    }
    if (all_on) {
      watch.restart();
      all_on->step(kNoLimit);
      all_on_s += watch.seconds();
    }
    if (one_thread) {
      ThreadScope one(kThreadCounts[0]);
      watch.restart();
      one_thread->step(kNoLimit);
      one_thread_s += watch.seconds();
    }
  }
  const double steps = static_cast<double>(state.iterations());
  const engine::PhaseTimes& after = sim->phase_times();
  // The phases the switches gate, per step: each must read zero when its term is off.
  state.counters["explicit_s"] = (after.explicit_terms - before.explicit_terms) / steps;
  state.counters["collision_s"] = (after.collision - before.collision) / steps;
  state.counters["correction_s"] = (after.correction - before.correction) / steps;
  state.counters["ppe_iterations"] = static_cast<double>(ppe_iterations) / steps;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * sim->particles().size()));  // particle-steps per second
  state.counters["particles"] = static_cast<double>(sim->particles().size());
  state.counters["omp_threads"] = threads;
  if (!v.collision && after.collision > 0.0) fail(state, "the collision phase ran with collision switched off");
  if (all_on && all_on_s > 0.0) state.counters["ratio_vs_all_on"] = variant_s / all_on_s;
  if (one_thread && variant_s > 0.0) state.counters["speedup_vs_1_thread"] = one_thread_s / variant_s;
}

}  // namespace

void register_step_benchmarks(const Sizes&) {
  for (const Variant& v : kVariants)
    for (int threads : kThreadCounts)
      benchmark::RegisterBenchmark((std::string("step/2d_tank/") + v.name + "/threads:" + std::to_string(threads)).c_str(),
                                   [=](benchmark::State& s) { step(s, v, threads); })
          ->UseManualTime()->Unit(benchmark::kMillisecond);
}

}  // namespace slosh::bench
