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

TEST(Weighting, RankTransformByHandWithTiesAndScaleInvariance) {
  // Returns 3, 1, 2, 2, 0.5 with μ = 3: ranks 1 (3), 2–3 tied (2, 2), 4 (1), 5 (0.5).
  // w_1 = ln 3.5, w_2 = ln 3.5 − ln 2, w_3 = ln 3.5 − ln 3; the tie shares (w_2 + w_3)/2; ranks 4, 5 get 0.
  const Rollout a = with_rewards({3.0}), b = with_rewards({1.0}), c = with_rewards({2.0}),
                d = with_rewards({2.0}), e = with_rewards({0.5});
  WeightingOptions o;
  o.mode = WeightMode::kReturn;
  o.transform = RewardTransform::kRank;
  o.rank_mu = 3;
  Eigen::MatrixXd q;
  ASSERT_TRUE(compute_weights({&a, &b, &c, &d, &e}, o, q).ok);
  const double l = std::log(3.5);
  EXPECT_NEAR(q(0, 0), l, 1e-15);
  EXPECT_DOUBLE_EQ(q(1, 0), 0.0);
  EXPECT_NEAR(q(2, 0), 0.5 * ((l - std::log(2.0)) + (l - std::log(3.0))), 1e-15);
  EXPECT_DOUBLE_EQ(q(2, 0), q(3, 0));
  EXPECT_DOUBLE_EQ(q(4, 0), 0.0);
  // A monotone change of the reward's scale (eq. 25's exp of the heights, squared) changes nothing.
  const Rollout a2 = with_rewards({9.0}), b2 = with_rewards({1.0}), c2 = with_rewards({4.0}),
                d2 = with_rewards({4.0}), e2 = with_rewards({0.25});
  Eigen::MatrixXd q2;
  ASSERT_TRUE(compute_weights({&a2, &b2, &c2, &d2, &e2}, o, q2).ok);
  EXPECT_EQ(q, q2);
  // μ = 0: half of the rollouts used (5 → 3), the same as above; per step with reward-to-go.
  o.rank_mu = 0;
  ASSERT_TRUE(compute_weights({&a, &b, &c, &d, &e}, o, q2).ok);
  EXPECT_EQ(q, q2);
  const Rollout f = with_rewards({0.0, 1.0}), g = with_rewards({2.0, 0.0});
  o.mode = WeightMode::kRewardToGo;
  o.rank_mu = 1;
  ASSERT_TRUE(compute_weights({&f, &g}, o, q).ok);
  // Step 0: Q = (1, 2) → g first; step 1: Q = (1, 0) → f first. w_1 = ln 1.5.
  EXPECT_DOUBLE_EQ(q(0, 0), 0.0);
  EXPECT_NEAR(q(1, 0), std::log(1.5), 1e-15);
  EXPECT_NEAR(q(0, 1), std::log(1.5), 1e-15);
  EXPECT_DOUBLE_EQ(q(1, 1), 0.0);
  o.rank_mu = -1;
  EXPECT_FALSE(compute_weights({&f, &g}, o, q).ok);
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
