#pragma once
// The one parallel seam (STYLE.md, point 8). Loops are in gather form: iteration i writes only i.
// Reductions combine the partials of fixed blocks in block order, whichever thread ran each block,
// so a run with a fixed thread count is bit-for-bit repeatable.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cstddef>

namespace slosh {

inline int thread_count() { return omp_get_max_threads(); }

// Work is handed out as threads become free, not split evenly in advance: the cores of a shared or
// virtual machine (or a hybrid CPU) do not run at one speed, and an even split waits for the slowest.
// Measured on the 2-vCPU machine this project is built on: one vCPU ran the 40k-row PPE solve 35 %
// slower than the other (2.65 against 3.6 ms per CG iteration, each pinned alone), so an even split
// of every loop gave two threads only 1.25x of the fast vCPU alone.
//
// Loops of independent iterations: guided chunks (large first, shrinking towards the end, so few
// hand-outs), at least this many iterations each.
inline constexpr long long kMinChunk = 64;
// Block-wise loops and reductions: this many blocks per thread, dealt out one at a time. The blocks
// depend only on n and the thread count, never on which thread ran which, so sums combined in block
// order stay bit-for-bit repeatable. 8 per thread: with one core at 0.73 of the other, 16 blocks over
// two threads leave at worst 1 block (6 %) of imbalance against 27 % for an even split.
inline constexpr std::size_t kBlocksPerThread = 8;
inline constexpr std::size_t kMaxBlocks = 256;  // a fixed-size partial-sum array (no allocation)

template <class F>
void parallel_for(std::size_t n, F&& body) {
  const long long count = static_cast<long long>(n);
#pragma omp parallel for schedule(guided, kMinChunk)
  for (long long i = 0; i < count; ++i) body(static_cast<std::size_t>(i));
}

// The number of blocks a balanced block-wise loop over n items uses: at least one item each, at
// least one block, at most kMaxBlocks (the partial sums' fixed array).
inline std::size_t balanced_blocks(std::size_t n) {
  const std::size_t threads = static_cast<std::size_t>(thread_count() > 0 ? thread_count() : 1);
  const std::size_t wanted = threads == 1 ? 1 : threads * kBlocksPerThread;
  return std::min({wanted, std::max<std::size_t>(n, 1), kMaxBlocks});
}

// Contiguous block b of `blocks` over [0, n): the static partition that block-wise loops (hybrid
// Gauss-Seidel, partial sums) use, so that the work each block does depends only on the count.
struct BlockRange {
  std::size_t begin, end;
};
inline BlockRange block_range(std::size_t n, std::size_t blocks, std::size_t b) {
  return {n * b / blocks, n * (b + 1) / blocks};
}

// Loops run many times over the same rows (the Krylov solve and its multigrid sweeps): a static
// split, so that each thread works on the same rows every time and finds them in the cache of the
// core that used them last. Dealing those rows out afresh each pass made the 40k-row PPE solve
// slower, not faster, on the machine described above.
template <class F>
void parallel_rows(std::size_t n, F&& body) {
  const long long count = static_cast<long long>(n);
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < count; ++i) body(static_cast<std::size_t>(i));
}

// body(b, begin, end) for b in [0, blocks): block b on thread b mod threads (the static split above).
template <class F>
void parallel_blocks(std::size_t n, std::size_t blocks, F&& body) {
  const long long count = static_cast<long long>(blocks);
#pragma omp parallel for schedule(static, 1)
  for (long long b = 0; b < count; ++b) {
    const BlockRange r = block_range(n, blocks, static_cast<std::size_t>(b));
    body(static_cast<std::size_t>(b), r.begin, r.end);
  }
}

// map(i) -> T, combine(T, T) -> T. Deterministic for a fixed thread count: partial results of
// balanced_blocks(n) fixed blocks, dealt out one at a time, combined in block order.
template <class T, class Map, class Combine>
T parallel_reduce(std::size_t n, T identity, Map&& map, Combine&& combine) {
  const std::size_t blocks = balanced_blocks(n);
  std::array<T, kMaxBlocks> partial;
  partial.fill(identity);
  const long long count = static_cast<long long>(blocks);
#pragma omp parallel for schedule(dynamic, 1)
  for (long long b = 0; b < count; ++b) {
    const BlockRange r = block_range(n, blocks, static_cast<std::size_t>(b));
    T local = identity;
    for (std::size_t i = r.begin; i < r.end; ++i) local = combine(local, map(i));
    partial[static_cast<std::size_t>(b)] = local;
  }
  T total = identity;
  for (std::size_t b = 0; b < blocks; ++b) total = combine(total, partial[b]);
  return total;
}

}  // namespace slosh
