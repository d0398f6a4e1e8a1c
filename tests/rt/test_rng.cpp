#include <gtest/gtest.h>

#include <cmath>

#include "lsps/rt/rng.hpp"

using lsps::rt::Rng;

TEST(Rng, SameSeedSameStreamDifferentSeedDifferentStream) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    (void)c;
  }
  Rng d(42), e(43);
  int equal = 0;
  for (int i = 0; i < 1000; ++i) equal += d.next_u64() == e.next_u64();
  EXPECT_EQ(equal, 0);
}

TEST(Rng, MatchesPublishedSplitmixVectorAndXoshiroRecurrence) {
  // Reference splitmix64, checked against its published test vector (seed 1234567).
  auto splitmix = [](std::uint64_t& x) {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  std::uint64_t x = 1234567;
  EXPECT_EQ(splitmix(x), 6457827717110365317ULL);
  EXPECT_EQ(splitmix(x), 3203168211198807973ULL);
  // Reference xoshiro256** seeded by four splitmix outputs: our Rng must give the same stream.
  std::uint64_t seed = 99, s[4];
  for (auto& v : s) v = splitmix(seed);
  auto rotl = [](std::uint64_t v, int k) { return (v << k) | (v >> (64 - k)); };
  Rng rng(99);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t expected = rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0]; s[3] ^= s[1]; s[1] ^= s[2]; s[0] ^= s[3]; s[2] ^= t; s[3] = rotl(s[3], 45);
    ASSERT_EQ(rng.next_u64(), expected) << "draw " << i;
  }
}

TEST(Rng, NormalHasZeroMeanUnitVarianceAndGaussianTails) {
  Rng rng(7);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond_2sigma = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    beyond_2sigma += std::abs(x) > 2.0;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // 5 standard errors: SE(mean)=1/sqrt(n), SE(var)=sqrt(2/n), SE(E x^4)=sqrt(96/n).
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sum4 / n, 3.0, 5.0 * std::sqrt(96.0 / n));
  // P(|x| > 2) = 0.0455 for a standard normal.
  const double p = 0.0455002638;
  EXPECT_NEAR(static_cast<double>(beyond_2sigma) / n, p, 5.0 * std::sqrt(p * (1 - p) / n));
}

TEST(Rng, UniformIsInOpenUnitInterval) {
  Rng rng(1);
  double lo = 1, hi = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = rng.uniform01();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1 - 1e-3);
}
