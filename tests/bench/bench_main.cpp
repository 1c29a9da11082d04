// slosh_bench: the micro-benchmarks of issue #7 ("Speed against error"). Every phase of a step on
// fixed inputs built in code; figures as Google Benchmark counters (items_per_second, PPE
// iterations and residual, ratios against a baseline measured in the same run). Any Google
// Benchmark flag works (--benchmark_filter=ppe_solve, --benchmark_out=FILE.json, ...).
// SLOSH_BENCH_SMOKE=1 runs the smallest sizes only (the ctest entry bench_smoke).
// Exits 1 when a benchmark found a wrong result (bench_support.hpp, fail()).
#include "bench_main.hpp"
#include "bench_support.hpp"

#include <cstdio>

namespace slosh::bench {

Sizes full_sizes() {
  Sizes s;
  s.neighbours_3d = {10'000, 100'000, 1'000'000};
  s.neighbours_2d = {10'000, 100'000, 1'000'000};
  s.brute_force = 10'000;  // 0.1 s per O(N^2) search in 3D; 100k would take 10 s
  s.operators_3d = {100'000};
  s.operators_2d = {100'000};
  s.ppe_2d = {10'000, 40'000, 100'000};
  s.ppe_3d = {10'000};  // 3D 100k: an incomplete LU of 4 M nonzeros, tens of seconds per call
  s.frame_particles = 100'000;
  return s;
}

Sizes smoke_sizes() {
  Sizes s;
  s.neighbours_3d = {10'000};
  s.neighbours_2d = {10'000};
  s.brute_force = 10'000;
  s.operators_3d = {10'000};
  s.operators_2d = {10'000};
  s.ppe_2d = {2'500};
  s.ppe_3d = {1'000};
  s.frame_particles = 10'000;
  return s;
}

}  // namespace slosh::bench

int main(int argc, char** argv) {
  using namespace slosh::bench;
  const Sizes sizes = is_smoke() ? smoke_sizes() : full_sizes();
  register_neighbour_benchmarks(sizes);
  register_operator_benchmarks(sizes);
  register_ppe_benchmarks(sizes);
  register_wall_benchmarks(sizes);
  register_frame_writer_benchmarks(sizes);
  register_step_benchmarks(sizes);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  const std::size_t ran = benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (ran == 0) {
    std::fprintf(stderr, "slosh_bench: no benchmark matched the filter\n");
    return 2;
  }
  if (any_failed()) {
    std::fprintf(stderr, "slosh_bench: a benchmark found a wrong result (see the error above)\n");
    return 1;
  }
  return 0;
}
