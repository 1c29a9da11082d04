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
  // Visit the 3^D cells around i's cell; call f(j) for every neighbour in a fixed order.
  auto visit = [&](std::size_t i, auto&& f) {
    const Vec<D>& p = positions[i];
    Eigen::Matrix<int, D, 1> c;
    for (int a = 0; a < D; ++a)
      c[a] = std::clamp(static_cast<int>(std::floor((p[a] - grid.origin[a]) / grid.cell)), 0, grid.dims[a] - 1);
    const int zlo = (D == 3) ? std::max(c[D - 1] - 1, 0) : 0;
    const int zhi = (D == 3) ? std::min(c[D - 1] + 1, grid.dims[D - 1] - 1) : 0;
    for (int z = zlo; z <= zhi; ++z)
      for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, grid.dims[1] - 1); ++y)
        for (int x = std::max(c[0] - 1, 0); x <= std::min(c[0] + 1, grid.dims[0] - 1); ++x) {
          const int id = (D == 3) ? x + grid.dims[0] * (y + grid.dims[1] * z) : x + grid.dims[0] * y;
          for (int s = grid.cell_start[id]; s < grid.cell_start[id + 1]; ++s) {
            const int j = grid.sorted[s];
            if (static_cast<std::size_t>(j) == i) continue;
            if ((positions[j] - p).squaredNorm() < r2) f(j);
          }
        }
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
