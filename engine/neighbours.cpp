#include "engine/neighbours.hpp"

#include "core/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace slosh::engine {

template <int D>
void CellGrid<D>::setup(const Vec<D>& lo, const Vec<D>& hi, double cell_size) {
  origin = lo;
  cell = cell_size;
  dims = cells_per_axis(lo, hi, cell).template cast<int>();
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

template struct CellGrid<2>;
template struct CellGrid<3>;

}  // namespace slosh::engine
