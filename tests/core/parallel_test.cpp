#include "core/parallel.hpp"
#include "core/storage.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <random>
#include <cmath>
#include <cstdint>
#include <vector>

using slosh::test::Threads;

TEST_CASE("parallel_for visits every index once, whatever the hand-out", "[parallel]") {
  for (int threads : {1, 2}) {
    Threads scope(threads);
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{63}, std::size_t{100'003}}) {
      std::vector<int> visits(n, 0);
      slosh::parallel_for(n, [&](std::size_t i) { visits[i] += 1; });
      for (std::size_t i = 0; i < n; ++i) REQUIRE(visits[i] == 1);
    }
  }
}

TEST_CASE("parallel_reduce sums in fixed block order: exact, and bit-for-bit repeatable", "[parallel]") {
  for (int threads : {1, 2}) {
    Threads scope(threads);
    for (std::size_t n : {std::size_t{0}, std::size_t{5}, std::size_t{1000}, std::size_t{100'003}}) {
      // Integers: the blocks must cover [0, n) exactly once.
      const std::uint64_t total = slosh::parallel_reduce(n, std::uint64_t{0}, [](std::size_t i) { return std::uint64_t{i}; },
                                                         [](std::uint64_t a, std::uint64_t b) { return a + b; });
      REQUIRE(total == static_cast<std::uint64_t>(n) * (n > 0 ? n - 1 : 0) / 2);
      // Floating point: the same bits as a serial sum in the same blocks, whichever thread ran each
      // (repeated: a combine in the order blocks finish would differ now and then).
      auto term = [](std::size_t i) { return 1.0 / (1.0 + static_cast<double>(i)); };
      const double parallel = slosh::parallel_reduce(n, 0.0, term, [](double a, double b) { return a + b; });
      for (int again = 0; again < 20; ++again)
        REQUIRE(slosh::parallel_reduce(n, 0.0, term, [](double a, double b) { return a + b; }) == parallel);
      const std::size_t blocks = slosh::balanced_blocks(n);
      double serial = 0.0;
      for (std::size_t b = 0; b < blocks; ++b) {
        const slosh::BlockRange r = slosh::block_range(n, blocks, b);
        double part = 0.0;
        for (std::size_t i = r.begin; i < r.end; ++i) part += term(i);
        serial += part;
      }
      REQUIRE(parallel == serial);
    }
  }
}

TEST_CASE("balanced_blocks stays within the partial sums' array at any thread count", "[parallel]") {
  for (int threads : {1, 2, 31, 33, 64, 200}) {
    Threads scope(threads);
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{255}, std::size_t{257}, std::size_t{300},
                          std::size_t{600}, std::size_t{1'000'000}}) {
      const std::size_t blocks = slosh::balanced_blocks(n);
      REQUIRE(blocks >= 1);
      REQUIRE(blocks <= slosh::kMaxBlocks);
      REQUIRE(blocks <= std::max<std::size_t>(n, 1));
    }
    const std::uint64_t total = slosh::parallel_reduce(300, std::uint64_t{0}, [](std::size_t i) { return std::uint64_t{i}; },
                                                       [](std::uint64_t a, std::uint64_t b) { return a + b; });
    REQUIRE(total == 300u * 299u / 2u);
  }
}

TEST_CASE("A team's loops, sums and broadcasts agree on every thread, sum after sum", "[parallel]") {
  // The CG solve runs as one team: every thread must visit its rows once, and every thread must get
  // the same bits from each reduction (they all branch on them), also when reductions and
  // broadcasts follow one another at once (the two alternating partial arrays), with more or fewer
  // blocks than threads, and when a loop is too small to split.
  constexpr std::size_t kMinParallel = 4096;
  constexpr int kRounds = 200;
  auto term = [](std::size_t i, int k) { return 1.0 / (1.0 + static_cast<double>(i + static_cast<std::size_t>(k))); };
  for (int threads : {1, 2, 3}) {
    Threads scope(threads);
    // One block per thread (CG's sums), one more than threads, and a single block.
    const std::size_t block_counts[] = {static_cast<std::size_t>(threads), static_cast<std::size_t>(threads) + 1, 1};
    for (std::size_t n : {std::size_t{0}, std::size_t{100}, std::size_t{100'003}}) {
      INFO("threads " << threads << ", n " << n);
      std::vector<int> visits(n, 0);
      std::vector<std::vector<double>> sums(static_cast<std::size_t>(threads)), casts(static_cast<std::size_t>(threads));
      std::size_t members = 0;
      slosh::with_team(static_cast<std::size_t>(threads), [&](slosh::Team& team) {
        if (team.lead()) members = team.size();
        team.rows(n, kMinParallel, [&](std::size_t i) { visits[i] += 1; });
        for (int k = 0; k < kRounds; ++k) {
          const std::size_t blocks = block_counts[static_cast<std::size_t>(k) % 3];
          const double total = team.sum(n, blocks, kMinParallel, [&](std::size_t, std::size_t begin, std::size_t end) {
            double part = 0.0;
            for (std::size_t i = begin; i < end; ++i) part += term(i, k);
            return part;
          });
          sums[team.id()].push_back(total);
          // Every other round a broadcast of a value that changes each round, right after the sum.
          if (k % 2 == 0) casts[team.id()].push_back(team.broadcast([&] { return total + static_cast<double>(k); }));
        }
      });
      REQUIRE(members == static_cast<std::size_t>(threads));
      for (std::size_t i = 0; i < n; ++i) REQUIRE(visits[i] == 1);
      for (int k = 0; k < kRounds; ++k) {
        const std::size_t blocks = block_counts[static_cast<std::size_t>(k) % 3];
        double serial = 0.0;  // the same blocks, summed in block order
        for (std::size_t b = 0; b < blocks; ++b) {
          const slosh::BlockRange r = slosh::block_range(n, blocks, b);
          double part = 0.0;
          for (std::size_t i = r.begin; i < r.end; ++i) part += term(i, k);
          serial += part;
        }
        for (int t = 0; t < threads; ++t) {
          REQUIRE(sums[static_cast<std::size_t>(t)][static_cast<std::size_t>(k)] == serial);
          if (k % 2 == 0) REQUIRE(casts[static_cast<std::size_t>(t)][static_cast<std::size_t>(k / 2)] == serial + static_cast<double>(k));
        }
      }
    }
  }
}

TEST_CASE("resize_for_overwrite grows with headroom, then not again within it", "[parallel]") {
  std::vector<double> v(1000, 1.0);
  v.shrink_to_fit();
  slosh::resize_for_overwrite(v, 2000);
  REQUIRE(v.size() == 2000);
  REQUIRE(v.capacity() >= slosh::with_headroom(2000));
  const std::size_t room = v.capacity();
  slosh::resize_for_overwrite(v, slosh::with_headroom(2000));  // a drift within the headroom
  REQUIRE(v.size() == slosh::with_headroom(2000));
  REQUIRE(v.capacity() == room);
  slosh::resize_for_overwrite(v, 10);  // shrinking keeps the storage
  REQUIRE(v.size() == 10);
  REQUIRE(v.capacity() == room);
}

TEST_CASE("permute_in_place gives the same field as a gather through a copy", "[parallel]") {
  // The wall contacts are sorted with their particles in place; any permutation (cycles of every
  // length, fixed points) must give field[i] = old[order[i]].
  std::mt19937 rng(7);
  for (int kind = 0; kind < 3; ++kind)  // identity, reversal (2-cycles), a random shuffle
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{17}, std::size_t{10'000}}) {
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    if (kind == 1) std::reverse(order.begin(), order.end());
    if (kind == 2) std::shuffle(order.begin(), order.end(), rng);
    std::vector<std::array<double, 3>> field(n), expected(n);
    for (std::size_t i = 0; i < n; ++i) field[i] = {double(i), -double(i), 0.5 * double(i)};
    for (std::size_t i = 0; i < n; ++i) expected[i] = field[order[i]];
    std::vector<std::uint8_t> done;
    slosh::permute_in_place(field, order, done);
    REQUIRE(field == expected);
  }
}

TEST_CASE("A team's barrier lets no thread past before all arrive, spinning or asleep", "[parallel]") {
  // Team::sync is the project's own barrier (a short adaptive spin, then a futex). Each round every
  // thread adds to a shared counter, meets the barrier, and reads the counter: it must hold every
  // thread's additions of that round and no later one's, which a thread let through early or a
  // missed wake-up (a hang) would break. With more threads than this machine's two cores, most
  // waits outlast the spin and go through the futex; with two, most are caught by the spin.
  constexpr int kRounds = 20'000;
  for (int threads : {2, 3, 5}) {
    INFO("threads " << threads);
    Threads scope(threads);
    std::atomic<long long> count{0};
    std::atomic<int> wrong{0};
    std::size_t members = 0;
    slosh::with_team(static_cast<std::size_t>(threads), [&](slosh::Team& team) {
      if (team.lead()) members = team.size();
      const long long size = static_cast<long long>(team.size());
      for (int k = 0; k < kRounds; ++k) {
        count.fetch_add(1, std::memory_order_relaxed);
        team.sync();
        if (count.load(std::memory_order_relaxed) != size * (k + 1)) wrong.fetch_add(1);
        team.sync();  // nobody adds for the next round before every thread has read this one
      }
    });
    REQUIRE(members == static_cast<std::size_t>(threads));
    CHECK(wrong.load() == 0);
    CHECK(count.load() == static_cast<long long>(threads) * kRounds);
  }
}
