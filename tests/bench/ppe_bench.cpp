// The pressure Poisson equation of the water block (eq. 12): its assembly, and its solve by every
// solver + preconditioner pairing of engine/options.hpp, through engine::PressureSolver as a step
// calls it. Each solve starts from the hydrostatic pressure, the guess the first step of a run
// gets (fluid.initial_pressure = "hydrostatic"); the counters give its iterations and residual.
#include "bench_main.hpp"
#include "bench_support.hpp"
#include "engine/ppe.hpp"

#include <cmath>

namespace slosh::bench {
namespace {

using engine::PpeSolver;
using engine::Preconditioner;

// The pairings the engine dispatches on (engine/ppe.cpp). A new preconditioner or solver is one
// line here, e.g. {"cg+amg", PpeSolver::cg, Preconditioner::amg}. (cg with incomplete_lu and
// bicgstab with incomplete_cholesky fall back to Jacobi in the engine, so they are not listed.)
struct PpeCase {
  const char* name;
  PpeSolver solver;
  Preconditioner preconditioner;
};
constexpr PpeCase kPpeCases[] = {
    {"cg+amg", PpeSolver::cg, Preconditioner::amg},
    {"cg+jacobi", PpeSolver::cg, Preconditioner::jacobi},
    {"cg+incomplete_cholesky", PpeSolver::cg, Preconditioner::incomplete_cholesky},
    {"bicgstab+jacobi", PpeSolver::bicgstab, Preconditioner::jacobi},
    {"bicgstab+incomplete_lu", PpeSolver::bicgstab, Preconditioner::incomplete_lu},
    {"bicgstab+amg", PpeSolver::bicgstab, Preconditioner::amg},
};

// With a relative tolerance above 1 the hydrostatic guess is already accepted (its residual is
// below |b|), so a call of the solver is the assembly alone plus a preconditioner setup.
constexpr double kAssemblyOnlyTolerance = 10.0;

template <int D>
engine::PpeResult solve_once(const WaterBlock<D>& b, const engine::Model<D>& model, engine::PressureSolver<D>& solver,
                             std::vector<double>& pressure) {
  std::copy(b.pressure.begin(), b.pressure.end(), pressure.begin());
  return solver.solve(model, b.dt, b.position, b.list, b.virtual_points, b.is_surface, b.number_density, b.divergence,
                      nullptr, nullptr, pressure);
}

template <int D>
void ppe_assembly(benchmark::State& state, std::size_t particles, int threads) {
  const WaterBlock<D>& b = water_block<D>(particles, Stage::operators);
  engine::Model<D> model = b.model;
  model.options.solver = PpeSolver::cg;
  model.options.preconditioner = Preconditioner::jacobi;
  model.options.ppe_tolerance = kAssemblyOnlyTolerance;
  engine::PressureSolver<D> solver;
  std::vector<double> pressure(b.pressure.size());
  solve_once(b, model, solver, pressure);  // sizes the matrix once
  double one_thread = 0.0;
  if (threads != kThreadCounts[0]) {
    const std::string key = "ppe_assembly/" + std::to_string(D) + "d/" + std::to_string(particles);
    if (remembered_seconds(key) < 0.0) {
      ThreadScope one(kThreadCounts[0]);
      double sum = 0.0;
      int calls = 0;
      Stopwatch watch;
      do {
        sum += solve_once(b, model, solver, pressure).assembly_seconds;
        ++calls;
      } while (!is_smoke() && watch.seconds() < kBaselineSeconds);
      remember_seconds(key, sum / calls);
    }
    one_thread = remembered_seconds(key);
  }
  ThreadScope scope(threads);
  engine::PpeResult r;
  double total = 0.0;
  for (auto _ : state) {
    r = solve_once(b, model, solver, pressure);
    state.SetIterationTime(r.assembly_seconds);
    total += r.assembly_seconds;
  }
  if (r.unknowns == 0 || solver.matrix().nonZeros() == 0) fail(state, "the PPE has no unknowns");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.unknowns));
  state.counters["unknowns"] = static_cast<double>(r.unknowns);
  state.counters["nonzeros_per_row"] = static_cast<double>(solver.matrix().nonZeros()) / static_cast<double>(r.unknowns);
  state.counters["omp_threads"] = threads;
  if (one_thread > 0.0) state.counters["speedup_vs_1_thread"] = one_thread / (total / static_cast<double>(state.iterations()));
}

template <int D>
void ppe_solve(benchmark::State& state, const PpeCase& c, std::size_t particles, int threads) {
  const WaterBlock<D>& b = water_block<D>(particles, Stage::operators);
  engine::Model<D> model = b.model;
  model.options.solver = c.solver;
  model.options.preconditioner = c.preconditioner;
  engine::PressureSolver<D> solver;
  std::vector<double> pressure(b.pressure.size());
  double one_thread = 0.0;
  if (threads != kThreadCounts[0]) {
    const std::string key = std::string("ppe_solve/") + c.name + "/" + std::to_string(D) + "d/" + std::to_string(particles);
    if (remembered_seconds(key) < 0.0) {
      ThreadScope one(kThreadCounts[0]);
      remember_seconds(key, solve_once(b, model, solver, pressure).solve_seconds);  // one solve: the slow ones take seconds
    }
    one_thread = remembered_seconds(key);
  }
  ThreadScope scope(threads);
  engine::PpeResult r;
  double total = 0.0, setup = 0.0;
  for (auto _ : state) {
    r = solve_once(b, model, solver, pressure);
    state.SetIterationTime(r.solve_seconds);
    total += r.solve_seconds;
    setup += r.setup_seconds;
  }
  if (!r.converged || !std::isfinite(r.residual))
    fail(state, std::string(c.name) + " did not converge: " + std::to_string(r.iterations) + " iterations, residual " +
                    std::to_string(r.residual));
  if (r.retried) fail(state, std::string(c.name) + " needed the engine's retry with another preconditioner");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r.unknowns));
  state.counters["unknowns"] = static_cast<double>(r.unknowns);
  state.counters["ppe_iterations"] = r.iterations;
  state.counters["residual"] = r.residual;
  // The Krylov iterations alone: the preconditioner's setup (kept between calls here, as in a run's
  // reuse window) is reported beside them.
  state.counters["s_per_iteration"] = (total - setup) / static_cast<double>(state.iterations()) / std::max(r.iterations, 1);
  state.counters["setup_seconds"] = setup / static_cast<double>(state.iterations());
  state.counters["omp_threads"] = threads;
  if (one_thread > 0.0) state.counters["speedup_vs_1_thread"] = one_thread / (total / static_cast<double>(state.iterations()));
}

}  // namespace

void register_ppe_benchmarks(const Sizes& sizes) {
  auto add = [](const std::string& name, auto&& fn) {
    benchmark::RegisterBenchmark(name.c_str(), fn)->UseManualTime()->Unit(benchmark::kMillisecond);
  };
  for (std::size_t n : sizes.ppe_2d)
    for (int threads : kThreadCounts)
      add("ppe_assembly/2d/n:" + size_name(n) + "/threads:" + std::to_string(threads),
          [=](benchmark::State& s) { ppe_assembly<2>(s, n, threads); });
  for (std::size_t n : sizes.ppe_3d)
    for (int threads : kThreadCounts)
      add("ppe_assembly/3d/n:" + size_name(n) + "/threads:" + std::to_string(threads),
          [=](benchmark::State& s) { ppe_assembly<3>(s, n, threads); });
  for (const PpeCase& c : kPpeCases) {
    for (std::size_t n : sizes.ppe_2d)
      for (int threads : kThreadCounts)
        add(std::string("ppe_solve/") + c.name + "/2d/n:" + size_name(n) + "/threads:" + std::to_string(threads),
            [=](benchmark::State& s) { ppe_solve<2>(s, c, n, threads); });
    for (std::size_t n : sizes.ppe_3d)
      for (int threads : kThreadCounts)
        add(std::string("ppe_solve/") + c.name + "/3d/n:" + size_name(n) + "/threads:" + std::to_string(threads),
            [=](benchmark::State& s) { ppe_solve<3>(s, c, n, threads); });
  }
}

}  // namespace slosh::bench
