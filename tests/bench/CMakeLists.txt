# slosh_bench: the Google Benchmark micro-benchmarks of every step phase (issue #7, "Speed against
# error"). Run build/release/tests/bench/slosh_bench; bench_smoke runs each benchmark once at the
# smallest sizes (SLOSH_BENCH_SMOKE=1) and fails when a benchmark finds a wrong result.
find_package(benchmark REQUIRED)
add_executable(slosh_bench
  bench_main.cpp
  bench_support.cpp
  neighbours_bench.cpp
  operators_bench.cpp
  ppe_bench.cpp
  walls_bench.cpp
  frame_writer_bench.cpp
  step_bench.cpp
)
target_link_libraries(slosh_bench PRIVATE slosh_scene slosh_output slosh_engine benchmark::benchmark)
# tests/ for support.hpp (the jittered lattice shared with the unit tests).
target_include_directories(slosh_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(slosh_bench PRIVATE SLOSH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME bench_smoke COMMAND slosh_bench --benchmark_min_time=0.01)
set_tests_properties(bench_smoke PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive;SLOSH_BENCH_SMOKE=1" TIMEOUT 120)
