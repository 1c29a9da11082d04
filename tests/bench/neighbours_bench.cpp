// Cell-list build (counting sort of the particles into cells of edge list_radius) and the
// neighbour list over it, against the O(N^2) search at the smallest size.
#include "bench_main.hpp"
#include "bench_support.hpp"

namespace slosh::bench {
namespace {

using engine::CellGrid;
using engine::NeighbourList;
using engine::Vec;

// The brute-force oracle of tests/engine/neighbours_test.cpp, writing the same list (offsets and
// indices; neighbours in index order). index must hold the full list's capacity already.
template <int D>
void brute_force_neighbours(const std::vector<Vec<D>>& pos, double radius, NeighbourList& list) {
  const std::size_t n = pos.size();
  const double r2 = radius * radius;
  list.offsets.resize(n + 1);
  list.offsets[0] = 0;
  list.index.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec<D> p = pos[i];
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && (pos[j] - p).squaredNorm() < r2) list.index.push_back(static_cast<int>(j));
    list.offsets[i + 1] = static_cast<int>(list.index.size());
  }
}

template <int D>
void cell_grid_build(benchmark::State& state, std::size_t particles, int threads) {
  const WaterBlock<D>& b = water_block<D>(particles, Stage::positions);
  CellGrid<D> grid = b.grid;  // set up; rebuilt below
  auto build = [&] {
    grid.build(b.position);
    benchmark::DoNotOptimize(grid.sorted.data());
  };
  const double one_thread = one_thread_baseline(threads, "cell_grid_build/" + std::to_string(D) + "d/" + std::to_string(particles), build);
  const double per_call = timed_per_call(state, threads, build);
  if (grid.sorted != b.grid.sorted) fail(state, "the rebuilt cell list differs from the fixture's");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * b.position.size()));
  state.counters["particles"] = static_cast<double>(b.position.size());
  state.counters["omp_threads"] = threads;
  if (one_thread > 0.0) state.counters["speedup_vs_1_thread"] = one_thread / per_call;
}

template <int D>
void neighbour_list(benchmark::State& state, std::size_t particles, int threads, bool with_brute_force) {
  const WaterBlock<D>& b = water_block<D>(particles, Stage::positions);
  const double radius = b.model.list_radius;
  NeighbourList list;
  auto build = [&] { engine::build_neighbour_list(b.grid, b.position, radius, list); };
  build();  // sizes the list once, outside the timed loop
  double brute = 0.0, cell_total = 0.0;
  const double one_thread = one_thread_baseline(threads, "neighbour_list/" + std::to_string(D) + "d/" + std::to_string(particles), build);
  const std::string key = "brute_force/" + std::to_string(D) + "d/" + std::to_string(particles);
  if (with_brute_force && remembered_seconds(key) < 0.0) {
    // Both sides single-threaded: the brute force is serial. The cell side includes the grid build.
    ThreadScope one(1);
    NeighbourList oracle;
    oracle.index.reserve(list.index.size());
    remember_seconds(key, seconds_per_call([&] { brute_force_neighbours<D>(b.position, radius, oracle); }));
    CellGrid<D> grid = b.grid;
    remember_seconds(key + "/cells", seconds_per_call([&] {
      grid.build(b.position);
      build();
    }));
    if (oracle.index.size() != list.index.size()) {
      fail(state, "cell list and brute force disagree on the pair count");
      return;
    }
    for (std::size_t i = 0; i < b.position.size(); ++i)
      if (oracle.end(i) - oracle.begin(i) != list.end(i) - list.begin(i)) {
        fail(state, "cell list and brute force disagree on the neighbours of particle " + std::to_string(i));
        return;
      }
  }
  if (with_brute_force) {
    brute = remembered_seconds(key);
    cell_total = remembered_seconds(key + "/cells");
  }
  const double per_call = timed_per_call(state, threads, [&] {
    build();
    benchmark::DoNotOptimize(list.index.data());
  });
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * b.position.size()));
  state.counters["particles"] = static_cast<double>(b.position.size());
  state.counters["pairs_per_particle"] = static_cast<double>(list.index.size()) / static_cast<double>(b.position.size());
  state.counters["omp_threads"] = threads;
  if (one_thread > 0.0) state.counters["speedup_vs_1_thread"] = one_thread / per_call;
  if (brute > 0.0) {
    state.counters["brute_force_s"] = brute;
    state.counters["brute_force_ratio"] = brute / cell_total;  // O(N^2) time over cell list + grid build
  }
}

}  // namespace

void register_neighbour_benchmarks(const Sizes& sizes) {
  auto add = [](const std::string& name, auto&& fn) {
    benchmark::RegisterBenchmark(name.c_str(), fn)->UseRealTime()->Unit(benchmark::kMillisecond);
  };
  // Sizes outer, threads inner: the block of one size is built once (bench_support.hpp).
  for (std::size_t n : sizes.neighbours_3d)
    for (int threads : kThreadCounts) {
      const std::string t = "/threads:" + std::to_string(threads);
      const bool brute = threads == kThreadCounts[0] && n == sizes.brute_force;
      add("cell_grid_build/3d/n:" + size_name(n) + t, [=](benchmark::State& s) { cell_grid_build<3>(s, n, threads); });
      add("neighbour_list/3d/n:" + size_name(n) + t, [=](benchmark::State& s) { neighbour_list<3>(s, n, threads, brute); });
    }
  for (std::size_t n : sizes.neighbours_2d)
    for (int threads : kThreadCounts) {
      const std::string t = "/threads:" + std::to_string(threads);
      const bool brute = threads == kThreadCounts[0] && n == sizes.brute_force;
      add("cell_grid_build/2d/n:" + size_name(n) + t, [=](benchmark::State& s) { cell_grid_build<2>(s, n, threads); });
      add("neighbour_list/2d/n:" + size_name(n) + t, [=](benchmark::State& s) { neighbour_list<2>(s, n, threads, brute); });
    }
}

}  // namespace slosh::bench
