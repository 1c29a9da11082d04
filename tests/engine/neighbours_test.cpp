#include "engine/neighbours.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

using namespace slosh::engine;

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
  // than the radius from the point. Against the full 3^D stencil (for_each_near), filtered by
  // distance: the same particles in the same order, for points anywhere (inside cells, on cell
  // faces, outside the grid, where particles are clamped into the outer cells).
  const double l0 = 0.01, radius = 2.6 * l0;
  std::vector<Vec<D>> pts = slosh::test::lattice<D>(D == 2 ? 24 : 10, l0, 0.45, 11);
  CellGrid<D> grid;
  grid.setup(Vec<D>::Constant(0.0), Vec<D>::Constant((D == 2 ? 24 : 10) * l0), radius);
  // Points on cell faces and beyond the grid's bounds on either side.
  for (int k = 0; k < 6; ++k) {
    Vec<D> face = Vec<D>::Constant(0.5 * l0);
    face[k % D] = (k % 3) * grid.cell;
    pts.push_back(face);
    Vec<D> out = Vec<D>::Constant(2.0 * l0);
    out[k % D] = k < 3 ? -0.4 * radius : (D == 2 ? 24 : 10) * l0 + 0.4 * radius;
    pts.push_back(out);
  }
  grid.build(pts);
  std::size_t full_candidates = 0, kept_candidates = 0;
  for (const Vec<D>& q : pts) {
    std::vector<int> expected, got;
    grid.for_each_near(q, [&](int j) {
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
  // And cells are left out: about a quarter of the candidates in 3D, a ninth in 2D (corner cells
  // beyond reach of part of the centre cell); the bound is well inside both.
  REQUIRE(static_cast<double>(kept_candidates) < (D == 2 ? 0.95 : 0.85) * static_cast<double>(full_candidates));
}
