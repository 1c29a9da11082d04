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
