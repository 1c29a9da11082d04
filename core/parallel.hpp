#pragma once
// The one parallel seam (STYLE.md, point 8). Loops are in gather form: iteration i writes only i.
// Reductions use a static schedule and combine per-thread partials in thread order, so a run with
// a fixed thread count is bit-for-bit repeatable.
#include <omp.h>

#include <cstddef>
#include <vector>

namespace slosh {

inline int thread_count() { return omp_get_max_threads(); }

template <class F>
void parallel_for(std::size_t n, F&& body) {
  const long long count = static_cast<long long>(n);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < count; ++i) body(static_cast<std::size_t>(i));
}

// map(i) -> T, combine(T, T) -> T. Deterministic for a fixed thread count.
template <class T, class Map, class Combine>
T parallel_reduce(std::size_t n, T identity, Map&& map, Combine&& combine) {
  const int threads = omp_get_max_threads();
  std::vector<T> partial(static_cast<std::size_t>(threads), identity);
  const long long count = static_cast<long long>(n);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    T local = identity;
#pragma omp for schedule(static)
    for (long long i = 0; i < count; ++i) local = combine(local, map(static_cast<std::size_t>(i)));
    partial[static_cast<std::size_t>(t)] = local;
  }
  T total = identity;
  for (const T& p : partial) total = combine(total, p);
  return total;
}

// Contiguous block b of `blocks` over [0, n): the static partition that block-wise loops (hybrid
// Gauss-Seidel, partial sums) use, so that the work each block does depends only on the count.
struct BlockRange {
  std::size_t begin, end;
};
inline BlockRange block_range(std::size_t n, std::size_t blocks, std::size_t b) {
  return {n * b / blocks, n * (b + 1) / blocks};
}

// body(b, begin, end) for b in [0, blocks), one block per thread when blocks == thread_count().
template <class F>
void parallel_blocks(std::size_t n, std::size_t blocks, F&& body) {
  const long long count = static_cast<long long>(blocks);
#pragma omp parallel for schedule(static, 1)
  for (long long b = 0; b < count; ++b) {
    const BlockRange r = block_range(n, blocks, static_cast<std::size_t>(b));
    body(static_cast<std::size_t>(b), r.begin, r.end);
  }
}

}  // namespace slosh
