#pragma once
// Cell-linked list and the per-step neighbour list shared by every operator.
// The list holds every pair closer than list_radius = re + skin when it was built; operators take
// distances at the current positions and cut at re, which is exact while no particle has moved
// more than skin/2 since the build (Verlet's argument). The simulation checks that bound.
#include "core/parallel.hpp"
#include "core/storage.hpp"
#include "engine/types.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace slosh::engine {

// A cell is left out of a search only when it lies farther than radius + this * (radius + the
// coordinates' magnitude) from the point: floor() of a rounded quotient can bin a particle a few
// ulps (of its coordinates, not of the radius) outside its cell's computed bounds.
inline constexpr double kCellCullSlack = 1e-9;

template <int D>
struct CellGrid {
  Vec<D> origin;                   // m, lower corner
  double cell = 0;                 // m, cell edge (>= list radius)
  Eigen::Matrix<int, D, 1> dims;   // cells per axis
  std::vector<int> cell_start;     // CSR offsets into sorted, one per cell + 1
  std::vector<int> sorted;         // particle indices ordered by cell
  std::vector<int> particle_cell;  // cell of each particle
  std::vector<int> fill;           // scratch for the counting sort

  // Cells along each axis of a grid over [lo, hi] with cells of edge cell_size (at least one), as
  // doubles, so that a caller can check their product before setup() takes them as ints.
  static Vec<D> cells_per_axis(const Vec<D>& lo, const Vec<D>& hi, double cell_size) {
    Vec<D> c;
    for (int a = 0; a < D; ++a) c[a] = std::max(1.0, std::ceil((hi[a] - lo[a]) / cell_size));
    return c;
  }
  void setup(const Vec<D>& lo, const Vec<D>& hi, double cell_size);
  int cell_of(const Vec<D>& p) const;
  void build(const std::vector<Vec<D>>& positions);

  // The candidates of a search within radius of p, as ranges [begin, end) of `sorted`: the 3^D
  // cells around the cell of p (clamped to the grid), in a fixed order (by cell, then by index),
  // leaving out the cells that lie farther than radius from p (to kCellCullSlack): f(begin, end),
  // adjacent cells of a row merged into one range. With cells one list radius wide, a 3D stencil's 8 corner cells are out of reach of
  // about half the points of the centre cell and its 12 edge cells of a fifth: about a quarter of
  // the candidates, none of which can be a neighbour. A cell's distance from p is measured to the
  // face it shares with p's own cell, so the grid's outer cells (which also hold the particles
  // clamped into them) are judged correctly.
  template <class F>
  void for_each_near_range(const Vec<D>& p, double radius, F&& f) const {
    Eigen::Matrix<int, D, 1> c;
    // gap[a][o]: squared distance along axis a from p to the cells at offset o - 1.
    std::array<std::array<double, 3>, D> gap;
    for (int a = 0; a < D; ++a) {
      c[a] = std::clamp(static_cast<int>(std::floor((p[a] - origin[a]) / cell)), 0, dims[a] - 1);
      const double lo = origin[a] + c[a] * cell;
      const double below = std::max(0.0, p[a] - lo), above = std::max(0.0, lo + cell - p[a]);
      gap[a] = {below * below, 0.0, above * above};
    }
    const double reach = radius + kCellCullSlack * (radius + p.cwiseAbs().maxCoeff() + origin.cwiseAbs().maxCoeff());
    const double reach2 = reach * reach;
    const int zlo = (D == 3) ? std::max(c[D - 1] - 1, 0) : 0;
    const int zhi = (D == 3) ? std::min(c[D - 1] + 1, dims[D - 1] - 1) : 0;
    for (int z = zlo; z <= zhi; ++z) {
      const double gz = (D == 3) ? gap[D - 1][z - c[D - 1] + 1] : 0.0;
      for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, dims[1] - 1); ++y) {
        const double gyz = gz + gap[1][y - c[1] + 1];
        if (gyz > reach2) continue;
        int begin = -1, end = -1;
        for (int x = std::max(c[0] - 1, 0); x <= std::min(c[0] + 1, dims[0] - 1); ++x) {
          if (gyz + gap[0][x - c[0] + 1] > reach2) {
            if (begin < end) f(begin, end);
            begin = end = -1;
            continue;
          }
          const int id = (D == 3) ? x + dims[0] * (y + dims[1] * z) : x + dims[0] * y;
          if (begin < 0) begin = cell_start[id];
          end = cell_start[id + 1];
        }
        if (begin < end) f(begin, end);
      }
    }
  }
};

struct NeighbourList {
  std::vector<int> offsets;  // N + 1
  std::vector<int> index;    // neighbours of i are index[offsets[i] .. offsets[i+1])
  int begin(std::size_t i) const { return offsets[i]; }
  int end(std::size_t i) const { return offsets[i + 1]; }

  // Scratch of build_neighbour_list, kept between builds: the pairs each block of particles had
  // at the last build (for `built_particles` particles), which size the blocks' room in the next.
  std::vector<std::size_t> block_pairs;
  std::size_t built_particles = 0;

  // The particles were renumbered (new i is old order[i]; the Morton sort): the next build's
  // blocks hold other particles, so their room is taken from these particles' pairs in this list.
  // Without it, a flowing tank's first build after each sort overflowed (the wine glass: 49
  // second scans in 1,057 steps, a sort every 20).
  template <class Index>
  void renumbered(const std::vector<Index>& order) {
    const std::size_t n = order.size();
    if (built_particles != n || offsets.size() != n + 1) return;
    for (std::size_t b = 0; b < block_pairs.size(); ++b) {
      const BlockRange r = block_range(n, block_pairs.size(), b);
      std::size_t pairs = 0;
      for (std::size_t i = r.begin; i < r.end; ++i) {
        const std::size_t old = static_cast<std::size_t>(order[i]);
        pairs += static_cast<std::size_t>(offsets[old + 1] - offsets[old]);
      }
      block_pairs[b] = pairs;
    }
  }
};

// Room a block of particles gets beyond its pairs of the last build, as a fraction and in entries:
// between two builds a step apart a block's pair count moves by well under a percent in the tanks
// measured, so overflowing is rare; a block that does overflow costs the build a second scan
// (below), never a wrong list. (The list's storage keeps with_headroom's 5 % on top of the room
// when it grows, so that a slow drift of the room does not reallocate every step.)
inline constexpr double kBlockSpareFraction = 0.01;
inline constexpr std::size_t kBlockSpareEntries = 256;

// Builds the list of all j != i with |r_j - r_i| < radius and keep(i, j), in a fixed order (by
// cell, then by index), so that sums over neighbours are repeatable. keep filters pairs while the
// list is built, so that no second copy of the list is needed: the simulation drops the pairs a
// wall separates this way (walls.hpp, separated_by_wall). keep must be symmetric for the list to
// stay so, and pure (it may be asked twice per pair).
//
// One scan, in fixed blocks of particles: each block writes its pairs into room of the list's own
// storage sized from its pairs at the last build, and the blocks' runs are then moved together (in
// block order, each to an earlier or the same place, so nothing unread is overwritten). A first
// build, a change of particle or block count, or a block that outgrew its room falls back to a
// count pass and a fill pass with exact offsets (the overflowing scan already counted, so only the
// fill pass is repeated). Either way the list is the same. Returns true when the one scan sufficed.
template <int D, class Keep>
bool build_neighbour_list(const CellGrid<D>& grid, const std::vector<Vec<D>>& positions, double radius,
                          NeighbourList& list, Keep&& keep) {
  const std::size_t n = positions.size();
  const double r2 = radius * radius;
  list.offsets.resize(n + 1);
  list.offsets[0] = 0;
  // Every neighbour of i in a fixed order (CellGrid::for_each_near_range).
  auto visit = [&](std::size_t i, auto&& f) {
    const Vec<D> p = positions[i];
    const Vec<D>* const pos = positions.data();
    const int* const sorted = grid.sorted.data();
    grid.for_each_near_range(p, radius, [&](int begin, int end) {
      for (int s = begin; s < end; ++s) {
        const int j = sorted[s];
        if ((pos[j] - p).squaredNorm() < r2 && static_cast<std::size_t>(j) != i && keep(i, static_cast<std::size_t>(j))) f(j);
      }
    });
  };
  const std::size_t blocks = balanced_blocks(n);
  bool counted = false;  // offsets[i + 1] holds i's pair count (not yet summed)
  if (list.built_particles == n && list.block_pairs.size() == blocks && n > 0) {
    std::array<std::size_t, kMaxBlocks + 1> room_start;
    std::array<std::size_t, kMaxBlocks> used;
    std::size_t room = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
      room_start[b] = room;
      room += list.block_pairs[b] + static_cast<std::size_t>(kBlockSpareFraction * static_cast<double>(list.block_pairs[b])) +
              kBlockSpareEntries;
    }
    room_start[blocks] = room;
    resize_for_overwrite(list.index, room);
    int* const out = list.index.data();
    parallel_dealt_blocks(n, blocks, [&](std::size_t b, std::size_t first, std::size_t last) {
      std::size_t at = room_start[b];
      const std::size_t stop = room_start[b + 1];
      for (std::size_t i = first; i < last; ++i) {
        int k = 0;
        visit(i, [&](int j) {
          if (at < stop) out[at] = j;
          ++at;
          ++k;
        });
        list.offsets[i + 1] = k;
      }
      used[b] = at - room_start[b];
    });
    bool fits = true;
    for (std::size_t b = 0; b < blocks; ++b) fits = fits && room_start[b] + used[b] <= room_start[b + 1];
    if (fits) {
      std::size_t to = 0;
      for (std::size_t b = 0; b < blocks; ++b) {
        // to <= room_start[b]: std::copy may move a run to an earlier place, not onto itself.
        if (to != room_start[b]) std::copy(out + room_start[b], out + room_start[b] + used[b], out + to);
        to += used[b];
        list.block_pairs[b] = used[b];
      }
      for (std::size_t i = 0; i < n; ++i) list.offsets[i + 1] += list.offsets[i];
      list.index.resize(to);
      return true;
    }
    counted = true;
  }
  if (!counted)
    parallel_for(n, [&](std::size_t i) {
      int k = 0;
      visit(i, [&](int) { ++k; });
      list.offsets[i + 1] = k;
    });
  for (std::size_t i = 0; i < n; ++i) list.offsets[i + 1] += list.offsets[i];
  resize_for_overwrite(list.index, static_cast<std::size_t>(list.offsets[n]));
  parallel_for(n, [&](std::size_t i) {
    int k = list.offsets[i];
    visit(i, [&](int j) { list.index[static_cast<std::size_t>(k++)] = j; });
  });
  list.block_pairs.resize(blocks);
  for (std::size_t b = 0; b < blocks; ++b) {
    const BlockRange r = block_range(n, blocks, b);
    list.block_pairs[b] = static_cast<std::size_t>(list.offsets[r.end] - list.offsets[r.begin]);
  }
  list.built_particles = n;
  return false;
}

// Every pair within radius.
template <int D>
bool build_neighbour_list(const CellGrid<D>& grid, const std::vector<Vec<D>>& positions, double radius,
                          NeighbourList& list) {
  return build_neighbour_list(grid, positions, radius, list, [](std::size_t, std::size_t) { return true; });
}

}  // namespace slosh::engine
