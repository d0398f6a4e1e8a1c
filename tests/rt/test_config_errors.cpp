// Invalid sizes are configuration errors at set-up, reported by status, never a failure in the tick.
#include <gtest/gtest.h>

#include "lsps/rt/policy_params.hpp"
#include "lsps_test/capacities.hpp"

using lsps::rt::Status;
using Cap = lsps_test::SmallCap;

TEST(ConfigErrors, PolicySizesAreCheckedAgainstTheCapacity) {
  EXPECT_EQ(lsps::rt::check_size<Cap>({8, 8, 4}), Status::kOk);
  EXPECT_EQ(lsps::rt::check_size<Cap>({9, 8, 4}), Status::kExceedsCapacity);
  EXPECT_EQ(lsps::rt::check_size<Cap>({8, 9, 4}), Status::kExceedsCapacity);
  EXPECT_EQ(lsps::rt::check_size<Cap>({8, 8, 5}), Status::kExceedsCapacity);
  EXPECT_EQ(lsps::rt::check_size<Cap>({0, 8, 4}), Status::kInvalidSize);
  EXPECT_EQ(lsps::rt::check_size<Cap>({8, 8, -1}), Status::kInvalidSize);
  lsps::rt::PolicyParams<Cap> p;
  ASSERT_EQ(p.resize({4, 3, 2}), Status::kOk);
  EXPECT_EQ(p.resize({40, 3, 2}), Status::kExceedsCapacity);
  EXPECT_EQ(p.size.joints, 4);  // a failed resize leaves the parameters as they were
  EXPECT_EQ(p.validate(), Status::kOk);
  p.size.joints = 5;  // inconsistent with the matrices
  EXPECT_EQ(p.validate(), Status::kInvalidSize);
}

TEST(ConfigErrors, DefaultCapacityServesTheArmAndTheNao) {
  using D = lsps::rt::DefaultCapacity;
  for (int n = 1; n <= 12; ++n) EXPECT_EQ(lsps::rt::check_size<D>({20, 19, n}), Status::kOk);
  EXPECT_EQ(lsps::rt::check_size<D>({25, 19, 5}), Status::kOk);
}
