#include "core/parallel.hpp"
#include "core/storage.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace {

// Sets the OpenMP thread count for one scope.
struct Threads {
  int saved = slosh::thread_count();
  explicit Threads(int n) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(saved); }
};

}  // namespace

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
      // Floating point: the same bits as a serial sum in the same blocks, whichever thread ran each.
      auto term = [](std::size_t i) { return 1.0 / (1.0 + static_cast<double>(i)); };
      const double parallel = slosh::parallel_reduce(n, 0.0, term, [](double a, double b) { return a + b; });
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

TEST_CASE("resize_for_overwrite grows with headroom, then not again within it", "[parallel]") {
  std::vector<double> v(1000, 1.0);
  v.shrink_to_fit();
  slosh::resize_for_overwrite(v, 2000);
  REQUIRE(v.size() == 2000);
  REQUIRE(v.capacity() >= slosh::with_headroom(2000));
  const double* storage = v.data();
  slosh::resize_for_overwrite(v, slosh::with_headroom(2000));  // a drift within the headroom
  REQUIRE(v.data() == storage);
  slosh::resize_for_overwrite(v, 10);  // shrinking keeps the storage
  REQUIRE(v.size() == 10);
  REQUIRE(v.data() == storage);
}
