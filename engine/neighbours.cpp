#include "engine/neighbours.hpp"

#include "core/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace slosh::engine {

template <int D>
void CellGrid<D>::setup(const Vec<D>& lo, const Vec<D>& hi, double cell_size) {
  origin = lo;
  cell = cell_size;
  for (int a = 0; a < D; ++a) dims[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / cell)));
}

template <int D>
int CellGrid<D>::cell_of(const Vec<D>& p) const {
  int id = 0, stride = 1;
  for (int a = 0; a < D; ++a) {
    const int c = std::clamp(static_cast<int>(std::floor((p[a] - origin[a]) / cell)), 0, dims[a] - 1);
    id += c * stride;
    stride *= dims[a];
  }
  return id;
}

template <int D>
void CellGrid<D>::build(const std::vector<Vec<D>>& positions) {
  const std::size_t n = positions.size();
  int cells = 1;
  for (int a = 0; a < D; ++a) cells *= dims[a];
  particle_cell.resize(n);
  parallel_for(n, [&](std::size_t i) { particle_cell[i] = cell_of(positions[i]); });
  // Counting sort: stable, so particles in a cell stay in index order.
  cell_start.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start[particle_cell[i] + 1];
  for (int c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
  sorted.resize(n);
  fill.assign(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted[fill[particle_cell[i]]++] = static_cast<int>(i);
}

template <int D>
void build_neighbour_list(const CellGrid<D>& grid, const std::vector<Vec<D>>& positions, double radius,
                          NeighbourList& list) {
  const std::size_t n = positions.size();
  const double r2 = radius * radius;
  list.offsets.resize(n + 1);
  // Every neighbour of i in a fixed order (CellGrid::for_each_near).
  auto visit = [&](std::size_t i, auto&& f) {
    const Vec<D>& p = positions[i];
    grid.for_each_near(p, [&](int j) {
      if (static_cast<std::size_t>(j) != i && (positions[j] - p).squaredNorm() < r2) f(j);
    });
  };
  parallel_for(n, [&](std::size_t i) {
    int k = 0;
    visit(i, [&](int) { ++k; });
    list.offsets[i + 1] = k;
  });
  list.offsets[0] = 0;
  for (std::size_t i = 0; i < n; ++i) list.offsets[i + 1] += list.offsets[i];
  list.index.resize(static_cast<std::size_t>(list.offsets[n]));
  parallel_for(n, [&](std::size_t i) {
    int k = list.offsets[i];
    visit(i, [&](int j) { list.index[static_cast<std::size_t>(k++)] = j; });
  });
}

template struct CellGrid<2>;
template struct CellGrid<3>;
template void build_neighbour_list<2>(const CellGrid<2>&, const std::vector<Vec<2>>&, double, NeighbourList&);
template void build_neighbour_list<3>(const CellGrid<3>&, const std::vector<Vec<3>>&, double, NeighbourList&);

}  // namespace slosh::engine
