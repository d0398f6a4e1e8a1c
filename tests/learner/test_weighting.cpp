// Reward-to-go / return weights, the transforms, and the importance-sampling memory.
#include <gtest/gtest.h>

#include <cmath>

#include "lsps/learner/weighting.hpp"

namespace lsps::learner {
namespace {

Rollout with_rewards(std::vector<double> r, double terminal = 0.0) {
  Rollout out;
  out.rewards = Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  out.terminal_reward = terminal;
  return out;
}

TEST(Weighting, RewardToGoAndReturnByHand) {
  const Rollout a = with_rewards({1.0, 2.0, 3.0}, 0.5);
  Eigen::MatrixXd q;
  ASSERT_TRUE(raw_weights({&a}, WeightMode::kRewardToGo, q).ok);
  EXPECT_DOUBLE_EQ(q(0, 0), 6.5);
  EXPECT_DOUBLE_EQ(q(0, 1), 5.5);
  EXPECT_DOUBLE_EQ(q(0, 2), 3.5);
  ASSERT_TRUE(raw_weights({&a}, WeightMode::kReturn, q).ok);
  EXPECT_TRUE((q.array() == 6.5).all());
}

TEST(Weighting, ExponentialTransformPerStep) {
  const Rollout a = with_rewards({0.0, -1.0}), b = with_rewards({1.0, 1.0});
  WeightingOptions o;
  o.mode = WeightMode::kRewardToGo;
  o.transform = RewardTransform::kExponential;
  o.beta = 2.0;
  Eigen::MatrixXd q;
  ASSERT_TRUE(compute_weights({&a, &b}, o, q).ok);
  // Step 0: Q = (-1, 2): range 3 → exp(2 (Q − 2)/3) = (e^-2, 1). Step 1: Q = (-1, 1): (e^-2, 1).
  EXPECT_NEAR(q(0, 0), std::exp(-2.0), 1e-15);
  EXPECT_DOUBLE_EQ(q(1, 0), 1.0);
  EXPECT_NEAR(q(0, 1), std::exp(-2.0), 1e-15);
  EXPECT_DOUBLE_EQ(q(1, 1), 1.0);
}

TEST(Weighting, ShiftMinAndNegativeWithoutTransform) {
  const Rollout a = with_rewards({-1.0}), b = with_rewards({2.0});
  WeightingOptions o;
  Eigen::MatrixXd q;
  const Result r = compute_weights({&a, &b}, o, q);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("negative"), std::string::npos);
  o.transform = RewardTransform::kShiftMin;
  ASSERT_TRUE(compute_weights({&a, &b}, o, q).ok);
  EXPECT_DOUBLE_EQ(q(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(q(1, 0), 3.0);
}

TEST(Weighting, NonFiniteAndMismatchedRewardsAreErrors) {
  const Rollout a = with_rewards({1.0, std::nan("")}), b = with_rewards({1.0, 2.0}), c = with_rewards({1.0});
  WeightingOptions o;
  Eigen::MatrixXd q;
  EXPECT_FALSE(compute_weights({&a, &b}, o, q).ok);
  EXPECT_FALSE(compute_weights({&b, &c}, o, q).ok);
  EXPECT_FALSE(compute_weights({}, o, q).ok);
  const Rollout z = with_rewards({0.0, 0.0});
  EXPECT_FALSE(compute_weights({&z}, o, q).ok);  // all zero
}

TEST(Weighting, EliteMemoryKeepsTheBestKAcrossBatches) {
  EliteMemory m(2);
  const Rollout a = with_rewards({1.0}), b = with_rewards({5.0}), c = with_rewards({3.0});
  m.commit({&a, &b});
  const Rollout d = with_rewards({4.0}), e = with_rewards({0.0});
  const auto sel = m.select({&d, &e});
  ASSERT_EQ(sel.size(), 2u);
  EXPECT_DOUBLE_EQ(sel[0]->total_return(), 5.0);
  EXPECT_DOUBLE_EQ(sel[1]->total_return(), 4.0);
  EliteMemory off(0);
  EXPECT_EQ(off.select({&d, &e}).size(), 2u);
  (void)c;
}

}  // namespace
}  // namespace lsps::learner
