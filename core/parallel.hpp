#pragma once
// The one parallel seam (STYLE.md, point 8). Loops are in gather form: iteration i writes only i.
// Reductions combine the partials of fixed blocks in block order, whichever thread ran each block,
// so a run with a fixed thread count is bit-for-bit repeatable.
#include <linux/futex.h>
#include <omp.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cstddef>

namespace slosh {

inline int thread_count() { return omp_get_max_threads(); }
// The calling thread's number inside a parallel loop, in [0, thread_count()).
inline int thread_index() { return omp_get_thread_num(); }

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

// body(b, begin, end) for b in [0, blocks), the blocks of block_range dealt out one at a time as
// threads become free (for work whose cost varies from block to block and whose result does not
// depend on which thread ran a block).
template <class F>
void parallel_dealt_blocks(std::size_t n, std::size_t blocks, F&& body) {
  const long long count = static_cast<long long>(blocks);
#pragma omp parallel for schedule(dynamic, 1)
  for (long long b = 0; b < count; ++b) {
    const BlockRange r = block_range(n, blocks, static_cast<std::size_t>(b));
    body(static_cast<std::size_t>(b), r.begin, r.end);
  }
}

// A team: the threads of one parallel region that stays open across many loops (the PPE's
// conjugate gradient and its V-cycles). Each loop of an iterative solve is short (a sweep over 40k
// rows takes about 0.5 ms on one core), and opening and closing a region for each one costs about
// twice a barrier: measured on this project's 2-vCPU machine with passive waiting, 14 us for an
// empty region against 7 us for a barrier. So the solve opens one region and its loops end in a
// barrier instead. Each thread holds its own Team (its id) and runs the same code, so every thread
// meets every barrier; the scalars a loop reduces are summed by every thread from the same
// partials in block order, so all threads hold the same bits and take the same branches.
//
// A Team of size 1 runs everything on the calling thread and never waits: the same code serves a
// solve too small for a second thread.
//
// The team's barrier (TeamBarrier) spins before it sleeps, where OpenMP's with passive waiting
// sleeps at once: a CG iteration meets about 14 barriers, and waking a sleeping vCPU of this VM
// costs more than most waits (35,000 sleeps in 150 steps of the 2.5 mm tank, about 10 % of the
// step). A fixed spin (as OpenMP's active waiting spins) lost 11-15 % with a busy core beside the
// run (docs/bench/team-barrier-2026-12-22.txt); so each thread adapts its spin: doubled after a
// wait the spin covered, halved after a wait longer than kBarrierSpinMost (the host or another
// program held a core: spinning through such waits takes a core the other thread could use), and
// kept after a shorter one the spin missed. (The wait is timed from arrival to waking, so the
// wake's own latency counts: a wait just under the most can read as longer and halve the spin.)
// With the other core busy most waits are long, the spin shrinks and the barrier sleeps as
// OpenMP's does. Session 20: halving after every miss, with a spin of at most 37 us, let the spin
// collapse on a quiet host. The V-cycle's serial coarse levels keep the other thread 16-64 us;
// those waits missed, each sleep's slow wake made the next waits long, and a thread slept hundreds
// to 23,000 times in 150 steps of the 2.5 mm tank, where the rule above (tried in a development
// build) slept 15-190 times (docs/bench/two-threads-2026-12-22-s20.txt).
// The futex is given the atomic's address as a plain 32-bit word.
static_assert(sizeof(std::atomic<unsigned>) == sizeof(unsigned) && std::atomic<unsigned>::is_always_lock_free);
struct TeamBarrier {
  alignas(64) std::atomic<unsigned> arrived{0};
  alignas(64) std::atomic<unsigned> generation{0};  // the futex word: a new value releases the team
  std::atomic<int> sleepers{0};
};
// The spin's bounds, in time. Most: the 2.5 mm tank's waits at two threads, measured with a pure
// spin (150 steps, about 25,700 barriers a thread), fall 99.8 % under 64 us and all but 5-8 a
// thread under 256 us (the longest are the host taking a vCPU away, which no spin covers); 150 us
// covers the serial coarse levels with room. Least: a shrunken spin still catches the waits under
// a microsecond (about half of all), and so can grow again. The clock is the vDSO's
// steady_clock (nanoseconds); a clock that ticked coarsely would make the spin last a tick.
inline constexpr std::chrono::nanoseconds kBarrierSpinMost{150'000};
inline constexpr std::chrono::nanoseconds kBarrierSpinLeast{1'000};
// Pause instructions between two looks at the clock (about 18 ns each on this machine's EPYC).
inline constexpr int kBarrierPausesPerLook = 32;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

class Team {
 public:
  // partials: two arrays of kMaxBlocks shared by the team (a reduction writes one while a slow
  // thread may still be reading the other, from the reduction before).
  // barrier: shared by the team; may be null for a team of one.
  Team(std::size_t id, std::size_t size, std::array<std::array<double, kMaxBlocks>, 2>* partials,
       TeamBarrier* barrier = nullptr)
      : id_(id), size_(size), partials_(partials), barrier_(barrier) {
    assert(size_ <= 1 || barrier_ != nullptr);
  }
  std::size_t id() const { return id_; }
  std::size_t size() const { return size_; }
  bool lead() const { return id_ == 0; }
  // Every thread of the team waits here until all have arrived; what each wrote before is then
  // visible to all (each arrival releases, the last to arrive acquires them all and publishes the
  // new generation with release, the others read it with acquire).
  void sync() const {
    if (size_ <= 1) return;
    TeamBarrier& b = *barrier_;
    const unsigned generation = b.generation.load(std::memory_order_acquire);
    if (b.arrived.fetch_add(1, std::memory_order_acq_rel) + 1 == size_) {
      b.arrived.store(0, std::memory_order_relaxed);  // before the release below: no thread is past it yet
      b.generation.store(generation + 1, std::memory_order_seq_cst);
      if (b.sleepers.load(std::memory_order_seq_cst) > 0)
        syscall(SYS_futex, reinterpret_cast<unsigned*>(&b.generation), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
      return;
    }
    if (b.generation.load(std::memory_order_acquire) != generation) return;  // released already: no clock
    using Clock = std::chrono::steady_clock;
    static thread_local std::chrono::nanoseconds budget = kBarrierSpinMost;  // this thread's, kept from solve to solve
    const Clock::time_point start = Clock::now(), deadline = start + budget;
    do {
      for (int s = 0; s < kBarrierPausesPerLook; ++s) {
        if (b.generation.load(std::memory_order_acquire) != generation) {
          budget = std::min(kBarrierSpinMost, 2 * budget);
          return;
        }
        cpu_relax();
      }
    } while (Clock::now() < deadline);
    // Sleep on the futex. sleepers is raised before generation is read again, and the releaser
    // stores generation before it reads sleepers (both sequentially consistent), so either the
    // releaser sees a sleeper and wakes it, or the sleeper sees the new generation; FUTEX_WAIT
    // itself returns at once if the word has changed.
    b.sleepers.fetch_add(1, std::memory_order_seq_cst);
    while (b.generation.load(std::memory_order_seq_cst) == generation)
      syscall(SYS_futex, reinterpret_cast<unsigned*>(&b.generation), FUTEX_WAIT_PRIVATE, generation, nullptr, nullptr, 0);
    b.sleepers.fetch_sub(1, std::memory_order_relaxed);  // read late, it costs only a needless wake
    if (Clock::now() - start > kBarrierSpinMost) budget = std::max(kBarrierSpinLeast, budget / 2);
  }

  // body(i) for i in [0, n), gather form, contiguous shares; serial on the lead below min_parallel.
  template <class F>
  void rows(std::size_t n, std::size_t min_parallel, F&& body) const {
    if (size_ > 1 && n >= min_parallel) {
      const BlockRange r = block_range(n, size_, id_);
      for (std::size_t i = r.begin; i < r.end; ++i) body(i);
    } else if (lead()) {
      for (std::size_t i = 0; i < n; ++i) body(i);
    }
    sync();
  }
  // body(b, begin, end) for the `blocks` static blocks of [0, n): block b on thread b mod size, as
  // parallel_blocks deals them; serial on the lead below min_parallel or with one block.
  template <class F>
  void blocks(std::size_t n, std::size_t blocks, std::size_t min_parallel, F&& body) const {
    const bool parallel = size_ > 1 && n >= min_parallel && blocks > 1;
    if (parallel || lead()) {
      for (std::size_t b = parallel ? id_ : 0; b < blocks; b += parallel ? size_ : 1) {
        const BlockRange r = block_range(n, blocks, b);
        body(b, r.begin, r.end);
      }
    }
    sync();
  }
  // The sum over blocks of block_sum(b, begin, end), in block order, on every thread.
  template <class F>
  double sum(std::size_t n, std::size_t blocks, std::size_t min_parallel, F&& block_sum) {
    assert(blocks <= kMaxBlocks);
    std::array<double, kMaxBlocks>& partial = (*partials_)[turn_];
    turn_ ^= 1;
    this->blocks(n, blocks, min_parallel, [&](std::size_t b, std::size_t begin, std::size_t end) { partial[b] = block_sum(b, begin, end); });
    double total = 0.0;
    for (std::size_t b = 0; b < blocks; ++b) total += partial[b];
    return total;
  }
  // value() on the lead, handed to every thread.
  template <class F>
  double broadcast(F&& value) {
    std::array<double, kMaxBlocks>& slot = (*partials_)[turn_];
    turn_ ^= 1;
    if (lead()) slot[0] = value();
    sync();
    return slot[0];
  }

 private:
  std::size_t id_, size_;
  std::array<std::array<double, kMaxBlocks>, 2>* partials_;
  TeamBarrier* barrier_;
  int turn_ = 0;  // which of the two arrays the next reduction writes (the same on every thread)
};

// body(team) on every thread of a team of `threads` (at most thread_count()); threads <= 1: on the
// calling thread alone, without opening a region.
template <class F>
void with_team(std::size_t threads, F&& body) {
  std::array<std::array<double, kMaxBlocks>, 2> partials;
  if (threads <= 1) {
    Team team(0, 1, &partials);
    body(team);
    return;
  }
  TeamBarrier barrier;
#pragma omp parallel num_threads(static_cast<int>(threads))
  {
    Team team(static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()), &partials, &barrier);
    body(team);
  }
}

// map(i) -> T, combine(T, T) -> T. Deterministic for a fixed thread count: partial results of
// balanced_blocks(n) fixed blocks, dealt out one at a time, combined in block order.
template <class T, class Map, class Combine>
T parallel_reduce(std::size_t n, T identity, Map&& map, Combine&& combine) {
  const std::size_t blocks = balanced_blocks(n);
  std::array<T, kMaxBlocks> partial;
  partial.fill(identity);
  parallel_dealt_blocks(n, blocks, [&](std::size_t b, std::size_t begin, std::size_t end) {
    T local = identity;
    for (std::size_t i = begin; i < end; ++i) local = combine(local, map(i));
    partial[b] = local;
  });
  T total = identity;
  for (std::size_t b = 0; b < blocks; ++b) total = combine(total, partial[b]);
  return total;
}

}  // namespace slosh
