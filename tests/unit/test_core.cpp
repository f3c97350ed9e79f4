// Core pure logic: status names, the Gauss-Legendre rule, integer time, counter-based random.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>

#include "fjr/core/random.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/core/time_grid.hpp"

namespace fjr {
namespace {

TEST(CoreStatus, ToStringNamesEveryStatus) {
  EXPECT_STREQ(to_string(Status::ok), "ok");
  EXPECT_STREQ(to_string(Status::diverged), "diverged");
  EXPECT_STREQ(to_string(Status::timeout), "timeout");
  EXPECT_STREQ(to_string(Status::peer_lost), "peer_lost");
  EXPECT_STREQ(to_string(Status::rejected), "rejected");
  EXPECT_STREQ(to_string(Status::invalid_input), "invalid_input");
}

// sum_j w_j c_j^d, the rule applied to t^d on [0,1].
double quadrature_of_monomial(const GaussLegendre& gl, int d) {
  double sum = 0.0;
  for (int j = 0; j < gl.n; ++j) sum += gl.w[j] * std::pow(gl.c[j], d);
  return sum;
}

double factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}

TEST(GaussLegendre, WeightsSumToOneAndNodesAscendInsideUnitInterval) {
  for (int n = 1; n <= kMaxNodes; ++n) {
    const GaussLegendre gl = GaussLegendre::make(n);
    ASSERT_EQ(gl.n, n);
    double sum = 0.0;
    for (int j = 0; j < n; ++j) {
      sum += gl.w[j];
      EXPECT_GT(gl.w[j], 0.0);
      EXPECT_GT(gl.c[j], 0.0);
      EXPECT_LT(gl.c[j], 1.0);
      if (j > 0) {
        EXPECT_LT(gl.c[j - 1], gl.c[j]);
      }
      EXPECT_EQ(gl.c[j] + gl.c[n - 1 - j], 1.0) << "symmetric about 1/2";
    }
    EXPECT_NEAR(sum, 1.0, 1e-15) << "n = " << n;
    for (int j = n; j < kMaxNodes; ++j) EXPECT_EQ(gl.w[j], 0.0);
  }
}

TEST(GaussLegendre, KnownTwoNodeRule) {
  // c = 1/2 -+ 1/(2 sqrt 3), w = 1/2, to a few ulps.
  const GaussLegendre gl = GaussLegendre::make(2);
  EXPECT_NEAR(gl.c[0], 0.5 - 0.5 / std::sqrt(3.0), 4e-16);
  EXPECT_NEAR(gl.c[1], 0.5 + 0.5 / std::sqrt(3.0), 4e-16);
  EXPECT_NEAR(gl.w[0], 0.5, 4e-16);
  EXPECT_NEAR(gl.w[1], 0.5, 4e-16);
}

TEST(GaussLegendre, IntegratesDegreeTwoNMinusOneExactly) {
  // int_0^1 t^d dt = 1/(d+1) for every d <= 2n-1, to rounding.
  for (int n = 1; n <= kMaxNodes; ++n) {
    const GaussLegendre gl = GaussLegendre::make(n);
    for (int d = 0; d <= 2 * n - 1; ++d) {
      EXPECT_NEAR(quadrature_of_monomial(gl, d), 1.0 / (d + 1), 1e-15) << "n=" << n << " d=" << d;
    }
  }
}

TEST(GaussLegendre, FailsForDegreeTwoNWithTheTheoreticalError) {
  // For f = t^(2n) on [0,1]: int f - Q f = (n!)^4 / ((2n+1) ((2n)!)^3) f^(2n)
  //                                      = (n!)^4 / ((2n+1) ((2n)!)^2) > 0.
  for (int n = 1; n <= kMaxNodes; ++n) {
    const GaussLegendre gl = GaussLegendre::make(n);
    const double error = 1.0 / (2 * n + 1) - quadrature_of_monomial(gl, 2 * n);
    const double nf = factorial(n);
    const double expected = nf * nf * nf * nf / ((2 * n + 1) * factorial(2 * n) * factorial(2 * n));
    EXPECT_GT(error, 1e-11) << "n = " << n;
    EXPECT_NEAR(error / expected, 1.0, 1e-4) << "n = " << n;
  }
}

TEST(GaussLegendre, RejectsNodeCountsOutsideOneToEight) {
  EXPECT_THROW(GaussLegendre::make(0), std::invalid_argument);
  EXPECT_THROW(GaussLegendre::make(kMaxNodes + 1), std::invalid_argument);
  EXPECT_THROW(GaussLegendre::make(-3), std::invalid_argument);
  EXPECT_THROW(TimeGrid(1'000'000, 9), std::invalid_argument);
}

TEST(TimeGrid, StepTimesComeFromIntegerProducts) {
  const TimeGrid grid(1'000'000, 2);
  EXPECT_EQ(grid.h_ns(), 1'000'000);
  EXPECT_EQ(grid.h(), 1e-3);
  EXPECT_EQ(grid.t(0), 0.0);
  EXPECT_EQ(grid.t(7000), 7.0);
  EXPECT_EQ(grid.t(1000), 1.0);
}

TEST(TimeGrid, NodeTimesLieInsideTheirStep) {
  const TimeGrid grid(2'500'000, 4);
  EXPECT_EQ(grid.rule().n, 4);
  for (std::int64_t k : {0, 1, 999, 123456}) {
    for (int j = 0; j < 4; ++j) {
      EXPECT_GT(grid.node_t(k, j), grid.t(k));
      EXPECT_LT(grid.node_t(k, j), grid.t(k + 1));
      EXPECT_EQ(grid.node_t(k, j), grid.t(k) + grid.rule().c[j] * grid.h());
    }
  }
}

TEST(Random, SameKeyGivesSameBits) {
  EXPECT_EQ(random_bits(42, 3, 1, 77, 0), random_bits(42, 3, 1, 77, 0));
  EXPECT_EQ(random_uniform(42, 3, 1, 77, 1), random_uniform(42, 3, 1, 77, 1));
  EXPECT_EQ(random_normal(42, 3, 2, 77), random_normal(42, 3, 2, 77));
}

TEST(Random, EachKeyWordChangesTheBits) {
  const std::uint64_t base = random_bits(42, 3, 1, 77, 0);
  EXPECT_NE(random_bits(43, 3, 1, 77, 0), base);  // seed
  EXPECT_NE(random_bits(42, 4, 1, 77, 0), base);  // member
  EXPECT_NE(random_bits(42, 3, 2, 77, 0), base);  // channel
  EXPECT_NE(random_bits(42, 3, 1, 78, 0), base);  // interval
  EXPECT_NE(random_bits(42, 3, 1, 77, 1), base);  // lane
  // Swapping two key words is a different key too (distinct constants per position).
  EXPECT_NE(random_bits(1, 2, 3, 4, 0), random_bits(2, 1, 3, 4, 0));
  EXPECT_NE(random_bits(0, 0, 0, 1, 0), random_bits(0, 0, 1, 0, 0));
}

TEST(Random, NoCollisionsOverManyNeighbouringKeys) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 0; seed < 8; ++seed)
    for (std::uint32_t member = 0; member < 8; ++member)
      for (std::uint32_t channel = 0; channel < 4; ++channel)
        for (std::uint64_t interval = 0; interval < 64; ++interval)
          for (std::uint32_t lane = 0; lane < 2; ++lane)
            seen.insert(random_bits(seed, member, channel, interval, lane));
  EXPECT_EQ(seen.size(), 8u * 8u * 4u * 64u * 2u);
}

TEST(Random, UniformIsCentredTopBitsStrictlyInsideUnitInterval) {
  // u = ((bits >> 12) + 1/2) 2^-52 exactly, so u 2^52 - 1/2 recovers the top 52 bits.
  for (std::uint64_t i = 0; i < 100000; ++i) {
    const double u = random_uniform(7, 1, 2, i, 0);
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double top = u * 4503599627370496.0 - 0.5;
    ASSERT_EQ(static_cast<std::uint64_t>(top), random_bits(7, 1, 2, i, 0) >> 12);
  }
}

TEST(Random, NormalsHaveZeroMeanUnitVarianceAndAreFinite) {
  // n = 200000: standard errors 1/sqrt(n) ~ 0.0022 (mean), sqrt(2/n) ~ 0.0032 (variance).
  constexpr int kDraws = 200000;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double z = random_normal(2024, 5, static_cast<std::uint32_t>(NoiseChannel::motor_torque),
                                   static_cast<std::uint64_t>(i));
    ASSERT_TRUE(std::isfinite(z)) << "draw " << i;
    sum += z;
    sum_sq += z * z;
  }
  const double mean = sum / kDraws;
  const double var = sum_sq / kDraws - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(var, 1.0, 0.02);
}

}  // namespace
}  // namespace fjr
