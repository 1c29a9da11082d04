#include "engine/neighbours.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdint>
#include <random>
#include <set>
#include <tuple>
#include <utility>

using namespace slosh::engine;

namespace {
// The full 3^D stencil around the cell of p (clamped to the grid), by cell then by index: the
// candidates CellGrid::for_each_near_range must give, less the cells beyond reach. Written out
// here as the plain reference the culled ranges are checked against.
template <int D, class F>
void for_each_in_stencil(const CellGrid<D>& grid, const Vec<D>& p, F&& f) {
  Eigen::Matrix<int, D, 1> c;
  for (int a = 0; a < D; ++a)
    c[a] = std::clamp(static_cast<int>(std::floor((p[a] - grid.origin[a]) / grid.cell)), 0, grid.dims[a] - 1);
  const int zlo = (D == 3) ? std::max(c[D - 1] - 1, 0) : 0;
  const int zhi = (D == 3) ? std::min(c[D - 1] + 1, grid.dims[D - 1] - 1) : 0;
  for (int z = zlo; z <= zhi; ++z)
    for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, grid.dims[1] - 1); ++y)
      for (int x = std::max(c[0] - 1, 0); x <= std::min(c[0] + 1, grid.dims[0] - 1); ++x) {
        const int id = (D == 3) ? x + grid.dims[0] * (y + grid.dims[1] * z) : x + grid.dims[0] * y;
        for (int s = grid.cell_start[id]; s < grid.cell_start[id + 1]; ++s) f(grid.sorted[s]);
      }
}
}  // namespace

TEMPLATE_TEST_CASE_SIG("cell-list neighbour list equals the O(N^2) search", "[neighbours]", ((int D), D), 2, 3) {
  const double l0 = 0.01, radius = 2.6 * l0;
  const auto pts = slosh::test::lattice<D>(D == 2 ? 20 : 9, l0, 0.45, 7);
  const NeighbourList list = slosh::test::neighbours_of<D>(pts, radius);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::set<int> expected, got;
    for (std::size_t j = 0; j < pts.size(); ++j)
      if (j != i && (pts[j] - pts[i]).squaredNorm() < radius * radius) expected.insert(static_cast<int>(j));
    for (int s = list.begin(i); s < list.end(i); ++s) got.insert(list.index[s]);
    REQUIRE(got == expected);
    REQUIRE(static_cast<std::size_t>(list.end(i) - list.begin(i)) == got.size());  // no duplicates
  }
}

TEMPLATE_TEST_CASE_SIG("a pair filter leaves out exactly its pairs and keeps the list's order", "[neighbours]", ((int D), D), 2, 3) {
  // The wall filter (separated_by_wall) runs inside the build; any symmetric predicate must give
  // the unfiltered list with those pairs taken out, the rest in their order.
  const double l0 = 0.01, radius = 2.6 * l0;
  const auto pts = slosh::test::lattice<D>(D == 2 ? 20 : 9, l0, 0.45, 7);
  const NeighbourList all = slosh::test::neighbours_of<D>(pts, radius);
  auto keep = [](std::size_t i, std::size_t j) { return (i + j) % 3 != 0; };
  CellGrid<D> grid;
  Vec<D> lo = pts[0], hi = pts[0];
  for (const auto& p : pts) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  grid.setup(lo - Vec<D>::Constant(radius), hi + Vec<D>::Constant(radius), radius);
  grid.build(pts);
  NeighbourList kept;
  build_neighbour_list(grid, pts, radius, kept, keep);
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::vector<int> expected;
    for (int s = all.begin(i); s < all.end(i); ++s) {
      if (keep(i, static_cast<std::size_t>(all.index[s]))) {
        expected.push_back(all.index[s]);
      } else {
        ++dropped;
      }
    }
    const std::vector<int> got(kept.index.begin() + kept.begin(i), kept.index.begin() + kept.end(i));
    REQUIRE(got == expected);
  }
  REQUIRE(dropped > 0);  // the predicate did take pairs out
}

TEMPLATE_TEST_CASE_SIG("culled cell ranges hold every candidate within reach, in the full stencil's order",
                       "[neighbours]", ((int D), D), 2, 3) {
  // build_neighbour_list scans CellGrid::for_each_near_range, which leaves out the cells farther
  // than the radius from the point. Against the full 3^D stencil (for_each_in_stencil), filtered by
  // distance: the same particles in the same order, for points anywhere (inside cells, on cell
  // faces, outside the grid, where particles are clamped into the outer cells).
  const double l0 = 0.01, radius = 2.6 * l0;
  const int side = D == 2 ? 24 : 10;
  // Returns (candidates of the full stencil, candidates in the culled ranges).
  auto compare = [&](const std::vector<Vec<D>>& pts, const CellGrid<D>& grid) {
    std::size_t full_candidates = 0, kept_candidates = 0;
    for (const Vec<D>& q : pts) {
      std::vector<int> expected, got;
      for_each_in_stencil(grid, q, [&](int j) {
        ++full_candidates;
        if ((pts[j] - q).squaredNorm() < radius * radius) expected.push_back(j);
      });
      grid.for_each_near_range(q, radius, [&](int begin, int end) {
        for (int s = begin; s < end; ++s) {
          ++kept_candidates;
          const int j = grid.sorted[s];
          if ((pts[j] - q).squaredNorm() < radius * radius) got.push_back(j);
        }
      });
      REQUIRE(got == expected);
    }
    return std::pair{full_candidates, kept_candidates};
  };
  SECTION("cells one radius wide, points on faces and just outside") {
    std::vector<Vec<D>> pts = slosh::test::lattice<D>(side, l0, 0.45, 11);
    CellGrid<D> grid;
    grid.setup(Vec<D>::Constant(0.0), Vec<D>::Constant(side * l0), radius);
    for (int k = 0; k < 6; ++k) {
      Vec<D> face = Vec<D>::Constant(0.5 * l0);
      face[k % D] = (k % 3) * grid.cell;
      pts.push_back(face);
      Vec<D> out = Vec<D>::Constant(2.0 * l0);
      out[k % D] = k < 3 ? -0.4 * radius : side * l0 + 0.4 * radius;
      pts.push_back(out);
    }
    grid.build(pts);
    const auto [full, kept] = compare(pts, grid);
    // And cells are left out: about a quarter of the candidates in 3D, a ninth in 2D (corner cells
    // beyond reach of part of the centre cell); the bound is well inside both.
    REQUIRE(static_cast<double>(kept) < (D == 2 ? 0.95 : 0.85) * static_cast<double>(full));
  }
  SECTION("cells wider than the radius") {
    std::vector<Vec<D>> pts = slosh::test::lattice<D>(side, l0, 0.45, 12);
    CellGrid<D> grid;
    grid.setup(Vec<D>::Constant(0.0), Vec<D>::Constant(side * l0), 1.7 * radius);
    grid.build(pts);
    compare(pts, grid);
  }
  SECTION("a grid of one or two cells per axis, most points clamped, some several cells out") {
    // The grid covers only the corner of the lattice: 2 cells along x, 1 along the others.
    std::vector<Vec<D>> pts = slosh::test::lattice<D>(D == 2 ? 16 : 8, l0, 0.45, 13);
    for (auto& p : pts) p -= Vec<D>::Constant(3.0 * l0);
    CellGrid<D> grid;
    Vec<D> hi = Vec<D>::Constant(0.9 * radius);
    hi[0] = 1.9 * radius;
    grid.setup(Vec<D>::Constant(0.0), hi, radius);
    REQUIRE(grid.dims[0] == 2);
    for (int a = 1; a < D; ++a) REQUIRE(grid.dims[a] == 1);
    Vec<D> far = Vec<D>::Constant(-3.0 * radius);
    pts.push_back(far);
    far[0] = 5.0 * radius;
    pts.push_back(far);
    grid.build(pts);
    compare(pts, grid);
  }
}

TEMPLATE_TEST_CASE_SIG("a rebuild in one scan gives the list a fresh build gives", "[neighbours]", ((int D), D), 2, 3) {
  // A list rebuilt into the same NeighbourList writes each block's pairs into room sized from the
  // last build and moves the blocks together; a block that outgrows its room falls back to a fill
  // pass. Each rebuild must equal a fresh two-pass build: offsets and order, with a pair filter, at
  // 1, 2 and 3 threads (3: blocks that do not divide the particles evenly).
  const double l0 = 0.01, radius = 2.6 * l0;
  const int cells = D == 2 ? 40 : 12;
  const auto start = slosh::test::lattice<D>(cells, l0, 0.3, 5);
  auto keep = [](std::size_t i, std::size_t j) { return (i + j) % 5 != 0; };
  auto fresh = [&](const std::vector<Vec<D>>& pts, const CellGrid<D>& grid) {
    NeighbourList list;
    REQUIRE_FALSE(build_neighbour_list(grid, pts, radius, list, keep));  // a first build counts first
    return list;
  };
  for (int threads : {1, 2, 3}) {
    slosh::test::Threads guard(threads);
    CellGrid<D> grid;
    grid.setup(Vec<D>::Constant(-0.2 * cells * l0), Vec<D>::Constant(1.2 * cells * l0), radius);
    NeighbourList list;
    std::vector<Vec<D>> pts = start;
    grid.build(pts);
    build_neighbour_list(grid, pts, radius, list, keep);
    // (shift, scale about the centre, one scan expected): a drift within the room, a compression
    // that adds pairs beyond it (about 1.2^D as many), an expansion that takes them away.
    const std::array<std::tuple<double, double, bool>, 3> moves{{{0.05, 1.0, true}, {0.0, 1.0 / 1.2, false}, {0.0, 1.2, true}}};
    for (const auto& [shift, scale, one_scan] : moves) {
      const Vec<D> centre = Vec<D>::Constant(0.5 * cells * l0);
      std::mt19937 rng(static_cast<unsigned>(threads * 17 + static_cast<int>(scale * 100)));
      std::uniform_real_distribution<double> jitter(-shift * l0, shift * l0);
      for (auto& p : pts) {
        p = centre + scale * (p - centre);
        for (int a = 0; a < D; ++a) p[a] += jitter(rng);
      }
      grid.build(pts);
      const bool scanned_once = build_neighbour_list(grid, pts, radius, list, keep);
      CHECK(scanned_once == one_scan);
      const NeighbourList expected = fresh(pts, grid);
      REQUIRE(list.offsets == expected.offsets);
      REQUIRE(list.index == expected.index);
    }
    // A renumbering (the Morton sort's; here: particles nearest the centre first, so the first
    // blocks hold only interior particles, with more pairs than any block had): told of it, the
    // list sizes its blocks for the new numbering and still builds in one scan; not told, the
    // blocks outgrow their room (with one block, at one thread, the numbering cannot matter).
    const Vec<D> centre = Vec<D>::Constant(0.5 * cells * l0);
    std::vector<std::uint32_t> order(pts.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return (pts[a] - centre).squaredNorm() < (pts[b] - centre).squaredNorm();
    });
    std::vector<Vec<D>> renumbered(pts.size());
    for (std::size_t i = 0; i < order.size(); ++i) renumbered[i] = pts[order[i]];
    grid.build(renumbered);
    NeighbourList untold = list;
    list.renumbered(order);
    CHECK(build_neighbour_list(grid, renumbered, radius, list, keep));
    const NeighbourList expected = fresh(renumbered, grid);
    REQUIRE(list.offsets == expected.offsets);
    REQUIRE(list.index == expected.index);
    CHECK(build_neighbour_list(grid, renumbered, radius, untold, keep) == (threads == 1));
    REQUIRE(untold.index == expected.index);
  }
  // The same list kept across a change of thread count (other blocks) and of particle count: each
  // falls back to a counted build, and equals a fresh one.
  CellGrid<D> grid;
  grid.setup(Vec<D>::Constant(-0.2 * cells * l0), Vec<D>::Constant(1.2 * cells * l0), radius);
  std::vector<Vec<D>> pts = start;
  grid.build(pts);
  NeighbourList list;
  {
    slosh::test::Threads guard(2);
    build_neighbour_list(grid, pts, radius, list, keep);
  }
  {
    slosh::test::Threads guard(3);
    CHECK_FALSE(build_neighbour_list(grid, pts, radius, list, keep));
    REQUIRE(list.index == fresh(pts, grid).index);
    pts.resize(pts.size() - 7);
    grid.build(pts);
    CHECK_FALSE(build_neighbour_list(grid, pts, radius, list, keep));
    const NeighbourList expected = fresh(pts, grid);
    REQUIRE(list.offsets == expected.offsets);
    REQUIRE(list.index == expected.index);
    pts.clear();
    grid.build(pts);
    build_neighbour_list(grid, pts, radius, list, keep);
    REQUIRE(list.offsets.size() == 1);
    REQUIRE(list.index.empty());
  }
}
