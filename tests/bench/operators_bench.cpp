// One operator pass over the neighbour list and the wall's virtual points: number density
// (eq. 5), the corrected pressure gradient (eq. 4) and the standard Laplacian of the pressure
// (eq. 8), each on the hydrostatic water block.
#include "bench_main.hpp"
#include "bench_support.hpp"
#include "engine/operators.hpp"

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
  // Each result is a physical statement about the hydrostatic column: the interior number density
  // is n0 within the jitter, and the gradient's vertical part is -rho g on average.
  bool finite = true;
  for (std::size_t i = 0; i < b.position.size(); ++i)
    finite = finite && std::isfinite(scalar[i]) && vector[i].allFinite();
  if (!finite) fail(state, std::string(operator_name(op)) + " produced a non-finite value");
  if (op == Operator::gradient) {
    double sum = 0.0;
    std::size_t interior = 0;
    for (std::size_t i = 0; i < b.position.size(); ++i)
      if (!b.is_surface[i]) { sum += vector[i][D - 1]; ++interior; }
    const double ratio = -sum / static_cast<double>(interior) / (m.fluid.density * 9.81);
    state.counters["dPdz_over_rho_g"] = ratio;
    constexpr double kGradientTolerance = 0.1;  // the jittered lattice's scatter is a few per cent
    if (std::abs(ratio - 1.0) > kGradientTolerance) fail(state, "mean vertical pressure gradient is not rho g: ratio " + std::to_string(ratio));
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
