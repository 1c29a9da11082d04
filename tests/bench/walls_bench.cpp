// The wall pass of the wine glass (scenarios/wine-glass.toml: 18,432 triangles, the fluid on the
// scene's lattice, l0 = 2 mm): engine::update_contacts, the closest-point queries of every particle
// against Embree's BVH (geometry/wall_index.cpp), with and without the far-particle filter. The
// filter skips a particle whose clearance lower bound from its last query (clearance minus the
// distance moved since) exceeds re, so only particles within re of the glass are queried.
#include "bench_main.hpp"
#include "bench_support.hpp"
#include "geometry/mesh.hpp"
#include "geometry/wall_index.hpp"
#include "scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace slosh::bench {
namespace {

// The glass, its model and the fluid in it. The fluid is the scene's lattice (spacing l0, points at
// lo + (i + 1/2) l0 over the glass's bounding box, below the fill height) flood-filled from the
// glass's axis through points outside the solid, less the points within l0/2 of the glass: the
// cavity that seed_fluid's vessel rule finds (6,868 particles against its 7,136, which also keep
// the points within l0/2 whose cell lies mostly in the fluid), without its cost (its rays across
// the whole glass gather every triangle: a minute at l0 = 2 mm). The 3 mm glass wall is thicker
// than l0, so no lattice step crosses it.
struct Glass {
  engine::Model<3> model;
  engine::WallSet<3> walls;
  std::vector<engine::Vec<3>> position;
};

const Glass& wine_glass() {
  static const std::unique_ptr<Glass> glass = [] {
    const scene::Scene sc = scene::load_scene(source_path("scenarios/wine-glass.toml"));
    const scene::WallSpec& spec = sc.walls.at(0);
    auto g = std::make_unique<Glass>();
    geometry::TriangleMesh mesh = geometry::load_mesh(spec.file, spec.scale);
    const geometry::Aabb box = mesh.bounds();
    g->walls.add(spec.name, geometry::make_triangle_index(std::move(mesh)), spec.is_closed);
    const double l0 = sc.model.l0, fill = sc.region.fill_height;
    g->model = engine::compile_model<3>(sc.model, sc.fluid, sc.gravity, fill - box.min.z());
    // The pass measured here is the closest-point query itself: no particle reuses its last answer
    // (a run's reuse is in its summary.json, wall_queries_reused).
    g->model.options.wall_reuse_distance = 0.0;
    const geometry::WallIndex& index = g->walls.index(0);
    Eigen::Vector3i cells;
    for (int a = 0; a < 3; ++a) cells[a] = static_cast<int>(std::floor((box.max[a] - box.min[a]) / l0));
    cells.z() = std::min(cells.z(), static_cast<int>(std::floor((fill - box.min.z()) / l0 - 0.5)) + 1);
    auto point = [&](const Eigen::Vector3i& c) { return engine::Vec<3>(box.min + l0 * (c.cast<double>().array() + 0.5).matrix()); };
    auto flat = [&](const Eigen::Vector3i& c) { return (static_cast<std::size_t>(c.z()) * cells.y() + c.y()) * cells.x() + c.x(); };
    // The start: the first point above the glass's base on the axis column.
    Eigen::Vector3i start(cells.x() / 2, cells.y() / 2, 0);
    while (start.z() < cells.z() && !index.contains(point(start))) ++start.z();
    while (start.z() < cells.z() && index.contains(point(start))) ++start.z();
    if (start.z() >= cells.z()) return g;  // no cavity: the benchmark's volume check reports it
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(cells.prod()), 0);
    std::vector<Eigen::Vector3i> queue{start};
    seen[flat(start)] = 1;
    geometry::WallCandidate near[1];
    for (std::size_t k = 0; k < queue.size(); ++k) {
      const Eigen::Vector3i c = queue[k];
      const engine::Vec<3> p = point(c);
      if (index.query_within(p, 0.5 * l0, near) == 0) g->position.push_back(p);
      for (int a = 0; a < 3; ++a)
        for (int step : {-1, 1}) {
          Eigen::Vector3i q = c;
          q[a] += step;
          if (q[a] < 0 || q[a] >= cells[a] || seen[flat(q)]) continue;
          seen[flat(q)] = 1;
          if (!index.contains(point(q))) queue.push_back(q);
        }
    }
    // seed_fluid's order: by height, then y, then x, so memory order follows the lattice as in a run.
    std::sort(g->position.begin(), g->position.end(), [](const engine::Vec<3>& a, const engine::Vec<3>& b) {
      return std::make_tuple(a.z(), a.y(), a.x()) < std::make_tuple(b.z(), b.y(), b.x());
    });
    return g;
  }();
  return *glass;
}

std::size_t total_contacts(const engine::WallContacts<3>& c) {
  std::size_t total = 0;
  for (std::uint8_t k : c.count) total += k;
  return total;
}

void wall_pass(benchmark::State& state, bool filter, int threads) {
  const Glass& glass = wine_glass();
  const auto& pos = glass.position;
  // The flood fill must have found the 57 mL cavity (l0 = 2 mm: 8 mm^3 a particle), not a
  // pocket or the space around the glass.
  constexpr double kFillVolume = 57e-6, kVolumeTolerance = 0.15;  // m^3, the scene's fill; fraction
  const double volume = static_cast<double>(pos.size()) * std::pow(glass.model.l0, 3);
  if (std::abs(volume / kFillVolume - 1.0) > kVolumeTolerance) {
    fail(state, "the seeded glass holds " + std::to_string(volume * 1e6) + " mL, not about 57 mL");
    return;
  }
  engine::WallContacts<3> contacts;
  contacts.resize(pos.size());
  contacts.invalidate();
  // Without the filter every particle is queried on every pass; with it, a pass at the positions
  // of the last one queries only the particles within re of the glass (a step at rest, the best
  // case of the filter; a moving particle uses up its clearance bound over a few steps).
  auto pass = [&] {
    if (!filter) contacts.invalidate();
    return engine::update_contacts(glass.walls, glass.model, pos, contacts);
  };
  engine::WallQueryStats stats = pass();
  const std::size_t contacts_all = total_contacts(contacts);
  double no_filter = 0.0;
  if (filter) {
    ThreadScope same(threads);
    engine::WallContacts<3> c = contacts;
    no_filter = baseline_seconds("wall_pass/no_filter/" + std::to_string(threads), [&] {
      c.invalidate();
      engine::update_contacts(glass.walls, glass.model, pos, c);
    });
  }
  const double one_thread = one_thread_baseline(threads, std::string("wall_pass/") + (filter ? "filter" : "no_filter") + "/1", pass);
  const double per_call = timed_per_call(state, threads, [&] {
    stats = pass();
    benchmark::DoNotOptimize(contacts.count.data());
  });
  if (total_contacts(contacts) != contacts_all) fail(state, "the filter changed the contacts found");
  if (contacts_all == 0) fail(state, "no particle touches the glass");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * pos.size()));  // particles per second
  state.counters["particles"] = static_cast<double>(pos.size());
  state.counters["triangles"] = static_cast<double>(glass.walls.index(0).primitive_count());
  state.counters["queries_per_pass"] = static_cast<double>(stats.queries);
  state.counters["queries_per_second"] = benchmark::Counter(static_cast<double>(stats.queries * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["omp_threads"] = threads;
  if (no_filter > 0.0) state.counters["speedup_vs_no_filter"] = no_filter / per_call;
  if (one_thread > 0.0) state.counters["speedup_vs_1_thread"] = one_thread / per_call;
}

// G-StoP's build on the glass (engine/walls.cpp, GStoP::build): the stamp of every particle within
// re of the glass and the kernel sums at its mirror points, the wall terms of a run (twice a step).
// The velocities are a smooth rotating field, so that the Shepard velocity sums do real work.
void gstop_build(benchmark::State& state, int threads) {
  const Glass& glass = wine_glass();
  const auto& pos = glass.position;
  if (pos.empty()) {
    fail(state, "no fluid in the glass");
    return;
  }
  engine::WallContacts<3> contacts;
  contacts.resize(pos.size());
  contacts.invalidate();
  engine::update_contacts(glass.walls, glass.model, pos, contacts);
  engine::Vec<3> lo = pos[0], hi = pos[0];
  for (const auto& p : pos) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  engine::CellGrid<3> grid;
  grid.setup(lo, hi, glass.model.list_radius);
  grid.build(pos);
  engine::NeighbourList list;
  engine::build_neighbour_list(grid, pos, glass.model.list_radius, list);
  std::vector<engine::Vec<3>> vel(pos.size());
  constexpr double kSpin = 2.0;  // 1/s: u = kSpin e_z x r, a solid-body rotation about the axis
  for (std::size_t i = 0; i < pos.size(); ++i) vel[i] = kSpin * engine::Vec<3>(-pos[i].y(), pos[i].x(), 0.0);
  const auto model = engine::make_wall_model<3>("gstop");
  engine::VirtualPoints<3> points;
  auto build = [&] { model->build(glass.model, glass.walls, pos, vel, list, contacts, points); };
  build();
  std::size_t virtual_points = 0, near = 0;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    virtual_points += static_cast<std::size_t>(points.count[i]);
    near += contacts.count[i] > 0 ? 1 : 0;
  }
  if (virtual_points == 0) fail(state, "G-StoP placed no virtual point on the glass");
  const double one_thread = one_thread_baseline(threads, "gstop_build/1", build);
  const double per_call = timed_per_call(state, threads, [&] {
    build();
    benchmark::DoNotOptimize(points.weight.data());
  });
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * near));  // near-wall particles per second
  state.counters["particles"] = static_cast<double>(pos.size());
  state.counters["near_wall"] = static_cast<double>(near);
  state.counters["virtual_points"] = static_cast<double>(virtual_points);
  state.counters["omp_threads"] = threads;
  if (one_thread > 0.0) state.counters["speedup_vs_1_thread"] = one_thread / per_call;
}

}  // namespace

void register_wall_benchmarks(const Sizes&) {
  for (int threads : kThreadCounts)
    benchmark::RegisterBenchmark(("wall_terms/wine_glass/gstop/threads:" + std::to_string(threads)).c_str(),
                                 [=](benchmark::State& s) { gstop_build(s, threads); })
        ->UseRealTime()->Unit(benchmark::kMillisecond);
  for (bool filter : {false, true})
    for (int threads : kThreadCounts)
      benchmark::RegisterBenchmark((std::string("wall_pass/wine_glass/") + (filter ? "filter" : "no_filter") + "/threads:" + std::to_string(threads)).c_str(),
                                   [=](benchmark::State& s) { wall_pass(s, filter, threads); })
          ->UseRealTime()->Unit(benchmark::kMillisecond);
}

}  // namespace slosh::bench
