#pragma once
// What every micro-benchmark shares (issue #7, "Speed against error"): the deterministic inputs
// (a block of water particles on a jittered lattice standing in a box tank, built with the
// project's geometry primitives), the thread-count scope of the one- and two-thread variants, the
// in-run baseline behind every ratio counter, and the failure channel that makes the smoke test
// fail when a benchmark's result is wrong.
#include "core/timer.hpp"
#include "engine/model.hpp"
#include "engine/neighbours.hpp"
#include "engine/walls.hpp"

#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace slosh::bench {

// SLOSH_BENCH_SMOKE=1: the smallest sizes only and one call per baseline, so that every benchmark
// builds and runs once in well under a minute (the ctest entry `bench_smoke`).
bool is_smoke();

// Source tree, for the scenarios and assets the wall pass and the step read.
std::string source_path(const std::string& relative);

// Thread counts of the one- and multi-thread variants; the ratio counter of each variant past the
// first is its speed-up over the first, measured just before it.
inline constexpr int kThreadCounts[] = {1, 2};

// Sets the OpenMP thread count for the scope of one benchmark and restores the previous one.
class ThreadScope {
 public:
  explicit ThreadScope(int threads);
  ~ThreadScope();
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_;
};

// A broken invariant (a list that differs from the brute-force one, a solve that failed, a lost
// particle): the benchmark stops with the message and slosh_bench exits with status 1.
void fail(benchmark::State& state, const std::string& message);
bool any_failed();

// Mean wall time (s) of one call of f, over at least kBaselineSeconds (one call in smoke mode):
// the denominator or numerator of a ratio counter, measured in the same process right before the
// benchmark's own loop, so that both sides of the ratio see the same machine load.
inline constexpr double kBaselineSeconds = 0.2;  // s: a few dozen calls of the small cases, one of the 1M ones
template <class F>
double seconds_per_call(F&& f) {
  const double budget = is_smoke() ? 0.0 : kBaselineSeconds;
  Stopwatch watch;
  long calls = 0;
  do {
    f();
    ++calls;
  } while (watch.seconds() < budget);
  return watch.seconds() / static_cast<double>(calls);
}

// seconds_per_call, measured once per key and remembered: Google Benchmark calls a benchmark
// function once per trial of its iteration count, and the baseline need not be repeated.
double remembered_seconds(const std::string& key);  // < 0: not measured yet
void remember_seconds(const std::string& key, double seconds);
template <class F>
double baseline_seconds(const std::string& key, F&& f) {
  double s = remembered_seconds(key);
  if (s < 0.0) {
    s = seconds_per_call(f);
    remember_seconds(key, s);
  }
  return s;
}

// The 1-thread baseline of a thread-count variant past the first (0 for the first, which has no
// ratio counter), measured once per key at kThreadCounts[0] threads.
template <class F>
double one_thread_baseline(int threads, const std::string& key, F&& f) {
  if (threads == kThreadCounts[0]) return 0.0;
  ThreadScope one(kThreadCounts[0]);
  return baseline_seconds(key, f);
}

// The benchmark's own loop: f once per iteration at `threads` threads; returns the mean wall time
// (s) of a call, the other side of the ratio counters.
template <class F>
double timed_per_call(benchmark::State& state, int threads, F&& f) {
  ThreadScope scope(threads);
  Stopwatch watch;
  for (auto _ : state) f();
  return watch.seconds() / static_cast<double>(state.iterations());
}

// Particle counts by their short names (10k, 100k, 1M) for the benchmark names.
std::string size_name(std::size_t particles);

// How much of the water block to prepare.
enum class Stage { positions, neighbours, operators };

// A water column on a jittered simple-cubic lattice, cells^D particles with cells = round(N^(1/D)),
// filling the lower half of a box tank of the block's width (so the column has a floor, side walls
// and a free surface), at rest under gravity with the hydrostatic pressure. Up to Stage::operators
// it also carries everything a PPE assembly reads: the neighbour list, wall contacts and G-StoP
// virtual points, number density, free surface, correction matrices, and the divergence of the
// velocity after one explicit stage from rest (u* = g dt, zero at the walls).
template <int D>
struct WaterBlock {
  engine::Model<D> model;
  engine::WallSet<D> walls;
  double dt = 0;                            // s, the model's dt_max
  std::vector<engine::Vec<D>> position;     // m, N x D
  std::vector<engine::Vec<D>> velocity;     // m/s, N x D, u* = g dt
  std::vector<double> pressure;             // Pa, N, hydrostatic
  engine::CellGrid<D> grid;                 // over the tank widened by the simulation's margin
  engine::NeighbourList list;               // radius model.list_radius
  engine::WallContacts<D> contacts;
  engine::VirtualPoints<D> virtual_points;  // G-StoP, layered stamp
  std::vector<double> number_density;
  std::vector<int> neighbour_count;
  std::vector<std::uint8_t> is_surface;
  std::vector<engine::Mat<D>> correction;   // C_i (eq. 6-7)
  std::vector<double> divergence;           // 1/s (eq. 24-25)
  std::size_t surface_particles = 0;
  std::size_t gradient_fallbacks = 0;       // particles whose C_i fell back (ill-conditioned moments)
};

// The block of about `particles` particles, prepared up to `stage`. One block per dimension is
// kept (a 1M block with its neighbour list holds about 0.4 GB); asking for another releases it.
template <int D>
const WaterBlock<D>& water_block(std::size_t particles, Stage stage);

}  // namespace slosh::bench
