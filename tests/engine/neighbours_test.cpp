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
