#include "engine/model.hpp"

#include <catch2/catch.hpp>

using slosh::engine::kernel_weight;

TEST_CASE("kernel is one at the origin, zero at and beyond re", "[kernel]") {
  const double re = 0.021;
  CHECK(kernel_weight(0.0, re) == 1.0);
  CHECK(kernel_weight(re, re) == 0.0);
  CHECK(kernel_weight(1.5 * re, re) == 0.0);
  CHECK(kernel_weight(0.5 * re, re) == Approx(std::pow(1.0 - 0.25, 3)).epsilon(1e-15));
}

TEST_CASE("kernel from the squared distance equals the kernel to round-off, zero at and beyond re", "[kernel]") {
  const double re = 0.021, re2 = re * re;
  // Round-off: both forms evaluate (1 - s^2)^3 with s^2 rounded differently, a few ulps of 1.
  constexpr double kRoundOff = 1e-14;
  for (int k = 0; k <= 2000; ++k) {
    const double r = re * k / 1000.0;  // 0 to 2 re
    const double w = slosh::engine::kernel_weight_squared(r * r, re2);
    REQUIRE(w == Approx(kernel_weight(r, re)).margin(kRoundOff));
    if (r >= re) REQUIRE(w == 0.0);
  }
}

TEST_CASE("kernel decreases monotonically inside its support", "[kernel]") {
  const double re = 1.0;
  double previous = kernel_weight(0.0, re);
  for (int k = 1; k <= 1000; ++k) {
    const double w = kernel_weight(k * 1e-3, re);
    REQUIRE(w <= previous);
    previous = w;
  }
}

TEST_CASE("kernel meets zero smoothly at re: value, slope and curvature vanish", "[kernel]") {
  // w = (1 - s^2)^3 with s = r/re has a triple root at s = 1, so w, w' and w'' are 0 there.
  const double re = 1.0, h = 1e-4;
  const double w1 = kernel_weight(re - h, re), w2 = kernel_weight(re - 2 * h, re);
  const double slope = (w1 - 0.0) / h;                      // one-sided difference at re
  const double curvature = (w2 - 2 * w1 + 0.0) / (h * h);
  CHECK(std::abs(slope) < 1e-6);      // O(h^2) for a triple root: (2h)^3/h ~ 8e-8
  CHECK(std::abs(curvature) < 1e-2);  // O(h): about 48 h
}

TEST_CASE("lattice constants match a hand count in 2D at re = 2.1 l0", "[kernel]") {
  double n0, count0, lambda;
  slosh::engine::lattice_constants<2>(1.0, 2.1, n0, count0, lambda);
  // Neighbours within 2.1: 4 at distance 1, 4 at sqrt 2, 4 at 2 (12 in all).
  const double w1 = kernel_weight(1.0, 2.1), w2 = kernel_weight(std::sqrt(2.0), 2.1), w3 = kernel_weight(2.0, 2.1);
  CHECK(count0 == 12);
  CHECK(n0 == Approx(4 * (w1 + w2 + w3)).epsilon(1e-14));
  CHECK(lambda == Approx((w1 + 2 * w2 + 4 * w3) / (w1 + w2 + w3)).epsilon(1e-14));  // sum r^2 w / sum w
}

TEST_CASE("close-packed constants match a hand count of the hexagonal lattice in 2D", "[kernel]") {
  // Hexagonal lattice with one particle per unit area: spacing a = sqrt(2/sqrt(3)) = 1.0746.
  // Within re = 2.1: 6 at a and 6 at sqrt(3) a = 1.861 (2a = 2.149 lies outside).
  double n0, count0, lambda;
  slosh::engine::close_packed_constants<2>(1.0, 2.1, n0, count0, lambda);
  const double a = std::sqrt(2.0 / std::sqrt(3.0));
  const double w1 = kernel_weight(a, 2.1), w2 = kernel_weight(std::sqrt(3.0) * a, 2.1);
  CHECK(count0 == 12);
  CHECK(n0 == Approx(6 * (w1 + w2)).epsilon(1e-14));
  CHECK(lambda == Approx((a * a * w1 + 3 * a * a * w2) / (w1 + w2)).epsilon(1e-14));
  // The close packing holds fewer neighbours' weight than the square lattice at equal volume: the
  // square lattice's n0 would compress it (the reason for ModelOptions::reference_packing).
  double sq_n0, sq_count, sq_lambda;
  slosh::engine::lattice_constants<2>(1.0, 2.1, sq_n0, sq_count, sq_lambda);
  CHECK(n0 < sq_n0);
}

TEST_CASE("close-packed constants in 3D count the fcc shells with one particle per unit volume", "[kernel]") {
  // fcc with nearest distance 2^(1/6) = 1.1225: shells of 12 at d, 6 at sqrt(2) d = 1.587 and 24 at
  // sqrt(3) d = 1.944 lie within 2.1; the next (12 at 2d = 2.245) does not.
  double n0, count0, lambda;
  slosh::engine::close_packed_constants<3>(1.0, 2.1, n0, count0, lambda);
  const double d = std::pow(2.0, 1.0 / 6.0);
  CHECK(count0 == 42);
  CHECK(n0 == Approx(12 * kernel_weight(d, 2.1) + 6 * kernel_weight(std::sqrt(2.0) * d, 2.1) + 24 * kernel_weight(std::sqrt(3.0) * d, 2.1)).epsilon(1e-13));
}
