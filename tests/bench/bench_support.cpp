#include "bench_support.hpp"

#include "engine/operators.hpp"
#include "geometry/mesh.hpp"
#include "geometry/wall_index.hpp"
#include "support.hpp"

#include <omp.h>

#include <atomic>
#include <cmath>
#include <cstdlib>

namespace slosh::bench {
namespace {

constexpr double kSpacing = 0.01;  // m, l0 of every water block (the scenarios' default)
// Lattice jitter, a fraction of l0 along each axis: breaks the lattice's symmetry so that n_i
// differs from n0 (the PPE's number-density source is not zero) while every particle keeps its
// lattice neighbours and stays more than 0.4 l0 from the walls.
constexpr double kJitter = 0.1;
constexpr unsigned kSeed = 20261216;  // fixed: every run times the same cloud
// The domain margin of engine::Simulation (engine/simulation.cpp): the grid covers the tank
// widened by this many re, as in a run.
constexpr double kDomainMarginRe = 4.0;
// The tank is this many times as tall as the column, so the free surface is well below the lid.
constexpr double kTankHeightRatio = 2.0;

std::atomic<bool> g_failed{false};

template <int D>
int cells_per_axis(std::size_t particles) {
  return std::max(2, static_cast<int>(std::lround(std::pow(static_cast<double>(particles), 1.0 / D))));
}

template <int D>
std::unique_ptr<WaterBlock<D>> make_block(std::size_t particles, Stage stage) {
  using engine::Vec;
  auto b = std::make_unique<WaterBlock<D>>();
  const int cells = cells_per_axis<D>(particles);
  const double width = cells * kSpacing, depth = cells * kSpacing;
  Vec<D> gravity = Vec<D>::Zero();
  gravity[D - 1] = -9.81;
  engine::ModelOptions options;
  options.l0 = kSpacing;
  b->model = engine::compile_model<D>(options, engine::FluidOptions{}, gravity, depth);
  b->dt = b->model.dt_max;
  Vec<D> tank_max = Vec<D>::Constant(width);
  tank_max[D - 1] = kTankHeightRatio * depth;
  if constexpr (D == 2)
    b->walls.add("tank", geometry::make_segment_index(geometry::make_rectangle(Vec<2>::Zero(), tank_max)), true);
  else
    b->walls.add("tank", geometry::make_triangle_index(geometry::make_box(Vec<3>::Zero(), tank_max)), true);

  b->position = test::lattice<D>(cells, kSpacing, kJitter, kSeed);
  const std::size_t n = b->position.size();
  const double rho_g = b->model.fluid.density * 9.81;
  b->pressure.resize(n);
  for (std::size_t i = 0; i < n; ++i) b->pressure[i] = rho_g * (depth - b->position[i][D - 1]);
  b->velocity.assign(n, b->dt * gravity);

  const Vec<D> margin = Vec<D>::Constant(kDomainMarginRe * b->model.re);
  b->grid.setup(-margin, tank_max + margin, b->model.list_radius);
  b->grid.build(b->position);
  if (stage == Stage::positions) return b;

  engine::build_neighbour_list(b->grid, b->position, b->model.list_radius, b->list);
  if (stage == Stage::neighbours) return b;

  const engine::Model<D>& m = b->model;
  b->contacts.resize(n);
  b->contacts.invalidate();
  engine::update_contacts(b->walls, m, b->position, b->contacts);
  const auto wall_model = engine::make_wall_model<D>(m.options.wall_model);
  wall_model->build(m, b->walls, b->position, b->velocity, b->list, b->contacts, b->virtual_points);
  engine::number_density(m, b->position, b->list, &b->virtual_points, b->number_density, b->neighbour_count);
  b->surface_particles = engine::free_surface(m, b->position, b->list, &b->virtual_points, &b->contacts, b->number_density,
                                              b->neighbour_count, b->is_surface);
  b->gradient_fallbacks = engine::correction_matrices(m, b->position, b->list, &b->virtual_points, b->correction);
  engine::divergence(m, m.options.divergence, b->position, b->list, &b->virtual_points, b->correction, b->velocity,
                     b->divergence);
  return b;
}

template <int D>
struct BlockCache {
  std::unique_ptr<WaterBlock<D>> block;
  std::size_t particles = 0;
  Stage stage = Stage::positions;
};

}  // namespace

bool is_smoke() {
  const char* v = std::getenv("SLOSH_BENCH_SMOKE");
  return v != nullptr && std::string(v) == "1";
}

std::string source_path(const std::string& relative) { return std::string(SLOSH_SOURCE_DIR) + "/" + relative; }

ThreadScope::ThreadScope(int threads) : previous_(omp_get_max_threads()) { omp_set_num_threads(threads); }
ThreadScope::~ThreadScope() { omp_set_num_threads(previous_); }

void fail(benchmark::State& state, const std::string& message) {
  g_failed = true;
  state.SkipWithError(message.c_str());
}

bool any_failed() { return g_failed; }

namespace {
std::map<std::string, double>& baselines() {
  static std::map<std::string, double> seconds;
  return seconds;
}
}  // namespace

double remembered_seconds(const std::string& key) {
  const auto it = baselines().find(key);
  return it == baselines().end() ? -1.0 : it->second;
}
void remember_seconds(const std::string& key, double seconds) { baselines()[key] = seconds; }

std::string size_name(std::size_t particles) {
  if (particles >= 1000000 && particles % 1000000 == 0) return std::to_string(particles / 1000000) + "M";
  if (particles >= 1000 && particles % 1000 == 0) return std::to_string(particles / 1000) + "k";
  return std::to_string(particles);
}

template <int D>
const WaterBlock<D>& water_block(std::size_t particles, Stage stage) {
  static BlockCache<D> cache;
  if (!cache.block || cache.particles != particles || static_cast<int>(cache.stage) < static_cast<int>(stage)) {
    cache.block.reset();  // release the old block before building the new one
    cache.block = make_block<D>(particles, stage);
    cache.particles = particles;
    cache.stage = stage;
  }
  return *cache.block;
}

template const WaterBlock<2>& water_block<2>(std::size_t, Stage);
template const WaterBlock<3>& water_block<3>(std::size_t, Stage);

}  // namespace slosh::bench
