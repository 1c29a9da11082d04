// The pressure Poisson equation of the water block (eq. 12): its assembly, and its solve by every
// solver + preconditioner pairing of engine/options.hpp, through engine::PressureSolver as a step
// calls it. Each solve starts from the hydrostatic pressure, the guess the first step of a run
// gets (fluid.initial_pressure = "hydrostatic"); the counters give its iterations and residual.
#include "bench_main.hpp"
#include "bench_support.hpp"
#include "core/parallel.hpp"
#include "engine/operators.hpp"
#include "engine/ppe.hpp"

#include <cmath>
#include <functional>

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

// The block's model set to assemble the PPE and stop (CG with Jacobi, accepting the guess).
template <int D>
engine::Model<D> assembly_only(engine::Model<D> model) {
  model.options.solver = PpeSolver::cg;
  model.options.preconditioner = Preconditioner::jacobi;
  model.options.ppe_tolerance = kAssemblyOnlyTolerance;
  return model;
}

template <int D>
void ppe_assembly(benchmark::State& state, std::size_t particles, int threads) {
  const WaterBlock<D>& b = water_block<D>(particles, Stage::operators);
  const engine::Model<D> model = assembly_only(b.model);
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

// The PPE operator applied once, y = A x, as the solver's CG and V-cycle apply it on the fine level
// (stored: compressed rows, an 8-byte value and a 4-byte column an entry), against the same product
// formed from the particles without a stored matrix (matrix_free: the standard Laplacian over the
// neighbour list, each weight from its distance, as a matrix-free PPE would form it at every pass).
// The matrix is 12 bytes an entry, 33 entries a row in 3D: the figure that decides whether
// dropping it for memory (issue #7's 1 KB a particle) is affordable in time. Both give the same
// product (checked to kOperatorAgreement), so the ratio compares equal work.
constexpr double kOperatorAgreement = 1e-12;  // of max |A x|: the two sum the same terms in another order

template <int D>
void ppe_operator(benchmark::State& state, bool matrix_free, std::size_t particles, int threads) {
  const WaterBlock<D>& b = water_block<D>(particles, Stage::operators);
  const engine::Model<D> model = assembly_only(b.model);
  engine::PressureSolver<D> solver;
  std::vector<double> pressure(b.pressure.size());
  solve_once(b, model, solver, pressure);  // assembles the system
  const auto& A = solver.matrix();
  const std::vector<int>& particle_of = solver.unknown_particles();
  const std::size_t m = particle_of.size();
  if (m == 0) {
    fail(state, "the PPE has no unknowns");
    return;
  }
  // x: the hydrostatic pressure on the unknowns (0 elsewhere, as the surface's P = 0).
  Eigen::VectorXd x(static_cast<Eigen::Index>(m)), y(static_cast<Eigen::Index>(m));
  std::vector<double> phi(b.position.size(), 0.0), lap;
  for (std::size_t r = 0; r < m; ++r) {
    x[static_cast<Eigen::Index>(r)] = b.pressure[static_cast<std::size_t>(particle_of[r])];
    phi[static_cast<std::size_t>(particle_of[r])] = x[static_cast<Eigen::Index>(r)];
  }
  auto stored = [&] {
    const int* start = A.outerIndexPtr();
    const int* col = A.innerIndexPtr();
    const double* val = A.valuePtr();
    parallel_rows(m, [&](std::size_t r) {
      double s = 0.0;
      for (int k = start[r]; k < start[r + 1]; ++k) s += val[k] * x[col[k]];
      y[static_cast<Eigen::Index>(r)] = s;
    });
  };
  // -lap(phi)_i = sum_j a_ij (phi_i - phi_j) over the fluid neighbours within re: row i of A x for
  // G-StoP, whose virtual points take P_i + offset and so add nothing to A (engine/ppe.cpp).
  const engine::VirtualPoints<D>* no_walls = nullptr;
  const std::vector<engine::Vec<D>>* no_L = nullptr;
  const std::vector<engine::Mat<D>>* no_C = nullptr;
  auto unassembled = [&] { engine::laplacian(model, b.position, b.list, no_walls, no_L, no_C, phi, lap); };
  const std::string tag = std::to_string(D) + "d/" + std::to_string(particles);
  const std::string name = matrix_free ? "matrix_free" : "stored";
  const double one_thread = one_thread_baseline(threads, "ppe_operator/" + name + "/" + tag, matrix_free ? std::function<void()>(unassembled) : std::function<void()>(stored));
  double stored_seconds = 0.0;
  if (matrix_free) {
    ThreadScope scope(threads);
    stored_seconds = baseline_seconds("ppe_operator/stored/" + tag + "/" + std::to_string(threads), stored);
  }
  const double per_call = timed_per_call(state, threads, [&] {
    if (matrix_free) unassembled(); else stored();
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(lap.data());
  });
  stored();
  unassembled();
  const double scale = y.cwiseAbs().maxCoeff();
  double worst = 0.0;
  for (std::size_t r = 0; r < m; ++r)
    worst = std::max(worst, std::abs(-lap[static_cast<std::size_t>(particle_of[r])] - y[static_cast<Eigen::Index>(r)]));
  if (!(worst <= kOperatorAgreement * scale))
    fail(state, "the matrix-free product differs from A x by " + std::to_string(worst / scale) + " of max |A x|");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * m));
  state.counters["unknowns"] = static_cast<double>(m);
  state.counters["nonzeros_per_row"] = static_cast<double>(A.nonZeros()) / static_cast<double>(m);
  // What the stored form keeps a row: values and columns, and the row offset.
  state.counters["stored_bytes_per_row"] =
      static_cast<double>(A.nonZeros()) * (sizeof(double) + sizeof(int)) / static_cast<double>(m) + sizeof(int);
  state.counters["omp_threads"] = threads;
  if (matrix_free && stored_seconds > 0.0) state.counters["over_stored"] = per_call / stored_seconds;
  if (one_thread > 0.0) state.counters["speedup_vs_1_thread"] = one_thread / per_call;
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
  auto add_operator = [](int dimension, bool matrix_free, std::size_t n, int threads) {
    const std::string name = "ppe_operator/" + std::string(matrix_free ? "matrix_free" : "stored") + "/" +
                             std::to_string(dimension) + "d/n:" + size_name(n) + "/threads:" + std::to_string(threads);
    benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& s) {
      if (dimension == 3) ppe_operator<3>(s, matrix_free, n, threads);
      else ppe_operator<2>(s, matrix_free, n, threads);
    })->UseRealTime()->Unit(benchmark::kMillisecond);
  };
  for (bool matrix_free : {false, true})
    for (int threads : kThreadCounts) {
      for (std::size_t n : sizes.operators_3d) add_operator(3, matrix_free, n, threads);
      for (std::size_t n : sizes.operators_2d) add_operator(2, matrix_free, n, threads);
    }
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
