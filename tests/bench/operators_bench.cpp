// One operator pass over the neighbour list and the wall's virtual points: number density
// (eq. 5), the corrected pressure gradient (eq. 4) and the standard Laplacian of the pressure
// (eq. 8), each on the hydrostatic water block.
#include "bench_main.hpp"
#include "bench_support.hpp"
#include "engine/operators.hpp"

#include <algorithm>
#include <cmath>

namespace slosh::bench {
namespace {

using engine::Vec;

enum class Operator { number_density, gradient, laplacian };

const char* operator_name(Operator op) {
  switch (op) {
    case Operator::number_density: return "number_density";
    case Operator::gradient: return "pressure_gradient";
    case Operator::laplacian: return "pressure_laplacian";
  }
  return "";
}

template <int D>
void operator_pass(benchmark::State& state, Operator op, std::size_t particles, int threads) {
  const WaterBlock<D>& b = water_block<D>(particles, Stage::operators);
  const engine::Model<D>& m = b.model;
  const auto* walls = &b.virtual_points;
  std::vector<double> scalar(b.position.size());
  std::vector<int> count(b.position.size());
  std::vector<Vec<D>> vector(b.position.size(), Vec<D>::Zero());
  const std::vector<Vec<D>>* no_L = nullptr;  // the standard Laplacian: no L_i, C_i correction
  const std::vector<engine::Mat<D>>* no_C = nullptr;
  auto pass = [&] {
    switch (op) {
      case Operator::number_density: engine::number_density(m, b.position, b.list, walls, scalar, count); break;
      case Operator::gradient: engine::gradient(m, b.position, b.list, walls, b.correction, b.pressure, vector); break;
      case Operator::laplacian: engine::laplacian(m, b.position, b.list, walls, no_L, no_C, b.pressure, scalar); break;
    }
  };
  const double one_thread =
      one_thread_baseline(threads, std::string(operator_name(op)) + "/" + std::to_string(D) + "d/" + std::to_string(particles), pass);
  const double per_call = timed_per_call(state, threads, [&] {
    pass();
    benchmark::DoNotOptimize(scalar.data());
    benchmark::DoNotOptimize(vector.data());
  });
  // Each result is finite, and the gradient is a physical statement about the hydrostatic column:
  // its value is (0, -rho g) at every particle.
  bool finite = true;
  for (std::size_t i = 0; i < b.position.size(); ++i)
    finite = finite && std::isfinite(scalar[i]) && vector[i].allFinite();
  if (!finite) fail(state, std::string(operator_name(op)) + " produced a non-finite value");
  if (op == Operator::gradient) {
    // The corrected gradient (eq. 4 with C_i of eq. 6-7, the inverse moment matrix) is exact for a linear field on
    // any particle arrangement, the jittered block's and its virtual points' included (their
    // pressures carry rho g . offset): what is left is the round-off of sums of a few dozen terms.
    const double rho_g = m.fluid.density * 9.81;
    double worst = 0.0;
    for (std::size_t i = 0; i < b.position.size(); ++i) {
      Vec<D> expected = Vec<D>::Zero();
      expected[D - 1] = -rho_g;
      worst = std::max(worst, (vector[i] - expected).norm() / rho_g);
    }
    state.counters["gradient_error_over_rho_g"] = worst;
    constexpr double kLinearFieldRoundOff = 1e-11;  // relative; measured 4.5e-14 (2D, 100k particles)
    if (!(worst <= kLinearFieldRoundOff))
      fail(state, "the gradient of the hydrostatic field is off by " + std::to_string(worst) + " rho g at some particle (" +
                      std::to_string(b.gradient_fallbacks) + " particles' moment matrices fell back, where it is not exact)");
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * b.position.size()));
  state.counters["particles"] = static_cast<double>(b.position.size());
  state.counters["omp_threads"] = threads;
  if (one_thread > 0.0) state.counters["speedup_vs_1_thread"] = one_thread / per_call;
}

}  // namespace

void register_operator_benchmarks(const Sizes& sizes) {
  for (Operator op : {Operator::number_density, Operator::gradient, Operator::laplacian}) {
    for (std::size_t n : sizes.operators_3d)
      for (int threads : kThreadCounts)
        benchmark::RegisterBenchmark(("operator/" + std::string(operator_name(op)) + "/3d/n:" + size_name(n) + "/threads:" + std::to_string(threads)).c_str(),
                                     [=](benchmark::State& s) { operator_pass<3>(s, op, n, threads); })
            ->UseRealTime()->Unit(benchmark::kMillisecond);
    for (std::size_t n : sizes.operators_2d)
      for (int threads : kThreadCounts)
        benchmark::RegisterBenchmark(("operator/" + std::string(operator_name(op)) + "/2d/n:" + size_name(n) + "/threads:" + std::to_string(threads)).c_str(),
                                     [=](benchmark::State& s) { operator_pass<2>(s, op, n, threads); })
            ->UseRealTime()->Unit(benchmark::kMillisecond);
  }
}

}  // namespace slosh::bench
