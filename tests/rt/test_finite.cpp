// rt::all_finite (one branch-free pass, Σ (x − x)) against std::isfinite entry by entry, in both
// scalars it serves: double (hosts, the learner) and float (the Cortex-M7 firmware's executor).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "lsps/rt/finite.hpp"
#include "lsps/rt/rng.hpp"

namespace {

template <class Scalar>
class Finite : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(Finite, Scalars);

// Every size from 0 to 40 (the vector loop's remainders), a non-finite value (NaN, +inf, −inf) at
// every position, and the finite extremes (largest, smallest subnormal, −0), whose x − x is still 0.
TYPED_TEST(Finite, AllFiniteAgreesWithIsfiniteAtEveryPositionAndSize) {
  using S = TypeParam;
  using Row = Eigen::Matrix<S, 1, Eigen::Dynamic>;
  using L = std::numeric_limits<S>;
  const S kBad[] = {L::quiet_NaN(), L::infinity(), -L::infinity()};
  const S kEdge[] = {L::max(), -L::max(), L::denorm_min(), S(-0.0)};
  const auto reference = [](const Row& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i)
      if (!std::isfinite(m.data()[i])) return false;
    return true;
  };
  lsps::rt::Rng rng(7);
  for (int n = 0; n <= 40; ++n) {
    Row m(n);
    for (int i = 0; i < n; ++i) m(i) = static_cast<S>(1e3 * rng.normal());
    if (n > 0) m(n - 1) = kEdge[n % 4];
    ASSERT_TRUE(reference(m));
    EXPECT_TRUE(lsps::rt::all_finite(m)) << "n = " << n;
    for (int at = 0; at < n; ++at)
      for (S bad : kBad) {
        Row b = m;
        b(at) = bad;
        ASSERT_FALSE(reference(b));
        EXPECT_FALSE(lsps::rt::all_finite(b)) << "n = " << n << ", at " << at << ", value " << bad;
      }
  }
}

// Matrices (column-major, every entry reached), fixed-capacity ones as the executor holds them,
// and blocks of a larger matrix (the entries outside the block are not read).
TYPED_TEST(Finite, AllFiniteReadsEveryEntryOfMatricesAndBlocksOnly) {
  using S = TypeParam;
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Capped = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
  Mat m = Mat::Constant(7, 9, S(2));
  EXPECT_TRUE(lsps::rt::all_finite(m));
  m(6, 3) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_FALSE(lsps::rt::all_finite(m));
  EXPECT_TRUE(lsps::rt::all_finite(m.leftCols(3)));
  EXPECT_TRUE(lsps::rt::all_finite(m.topRows(6)));
  EXPECT_FALSE(lsps::rt::all_finite(m.block(6, 3, 1, 1)));
  Capped c = Capped::Constant(5, 3, S(-1));
  EXPECT_TRUE(lsps::rt::all_finite(c));
  c(4, 2) = -std::numeric_limits<S>::infinity();
  EXPECT_FALSE(lsps::rt::all_finite(c));
}

}  // namespace
