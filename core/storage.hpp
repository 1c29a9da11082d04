#pragma once
// Sizing of the large arrays a step rewrites whole: the neighbour list, the PPE matrix, the
// multigrid levels' rows.
//
// Why: such an array's length changes a little from step to step (a few more pairs, a few more
// non-zeros). std::vector::resize then allocates a block of twice the old length and copies into it
// while the old block is held, and that moment sets the run's peak memory. Measured with heaptrack
// on the 3D tank (48,000 particles, l0 = 0.01 m): the PPE matrix alone stood at twice its size at
// the peak.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace slosh {

// Room kept when such an array has to grow: its length drifts by a fraction of a percent per step,
// so 5 % spare makes growing rare, for 5 % of the array's size.
inline constexpr double kGrowthHeadroom = 0.05;

inline std::size_t with_headroom(std::size_t n) {
  return n + static_cast<std::size_t>(kGrowthHeadroom * static_cast<double>(n));
}

// Resizes v to n elements whose values the caller is about to overwrite. When v must grow, its old
// storage is freed before the new is allocated, so the two never coexist.
template <class T>
void resize_for_overwrite(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) {
    std::vector<T>().swap(v);
    v.reserve(with_headroom(n));
  }
  v.resize(n);
}

// field[i] = old field[order[i]] for every i (order a permutation of [0, n)), in place: each cycle
// of the permutation is followed once, so the only scratch is one byte per element (done) instead of
// a copy of the field. Serial and cache-unfriendly; for a large field permuted rarely (the wall
// contacts at the Morton sort, every 20 steps) memory matters more.
template <class T, class Index>
void permute_in_place(std::vector<T>& field, const std::vector<Index>& order, std::vector<std::uint8_t>& done) {
  const std::size_t n = field.size();
  done.assign(n, 0);
  for (std::size_t start = 0; start < n; ++start) {
    if (done[start]) continue;
    T carried = std::move(field[start]);
    std::size_t i = start;
    for (;;) {
      done[i] = 1;
      const std::size_t from = static_cast<std::size_t>(order[i]);
      if (from == start) {
        field[i] = std::move(carried);
        break;
      }
      field[i] = std::move(field[from]);
      i = from;
    }
  }
}

}  // namespace slosh
