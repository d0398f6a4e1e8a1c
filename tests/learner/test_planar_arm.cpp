// Planar-arm kinematics and the circle task against hand-computed configurations.
#include <gtest/gtest.h>

#include <cmath>

#include "lsps/sim/circle_tracking.hpp"

namespace lsps::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(PlanarArm, KnownConfigurations) {
  const PlanarArm arm(4);
  EXPECT_DOUBLE_EQ(arm.link_length_m(), 0.25);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  EXPECT_LT((arm.end_effector_m(q) - Eigen::Vector2d(1.0, 0.0)).norm(), 1e-15);
  q(0) = kPi / 2;  // the whole arm turned up
  EXPECT_LT((arm.end_effector_m(q) - Eigen::Vector2d(0.0, 1.0)).norm(), 1e-15);
  q.setZero();
  q(2) = kPi / 2;  // elbow after two links: (0.5, 0) then two links up
  EXPECT_LT((arm.end_effector_m(q) - Eigen::Vector2d(0.5, 0.5)).norm(), 1e-15);
  q.setZero();
  q(1) = kPi;  // folded back onto itself after one link
  EXPECT_LT((arm.end_effector_m(q) - Eigen::Vector2d(-0.5, 0.0)).norm(), 1e-15);
  EXPECT_THROW(PlanarArm(0), std::invalid_argument);
}

TEST(CircleTracking, TargetsAndDistances) {
  const CircleTracking task(PlanarArm(2), CircleSettings{0.4, 0.3, 0.2, 4});
  EXPECT_LT((task.target_m(0) - Eigen::Vector2d(0.6, 0.3)).norm(), 1e-15);
  EXPECT_LT((task.target_m(1) - Eigen::Vector2d(0.4, 0.5)).norm(), 1e-15);
  const Eigen::MatrixXd q = Eigen::MatrixXd::Zero(2, 4);  // end effector at (1, 0) throughout
  Eigen::VectorXd d(4);
  task.distances(q, d);
  EXPECT_NEAR(d(0), std::hypot(0.4, 0.3), 1e-15);
  EXPECT_NEAR(d(2), std::hypot(0.8, 0.3), 1e-15);
  EXPECT_DOUBLE_EQ(CircleTracking::reward(0.0), 1.0);
  EXPECT_NEAR(CircleTracking::reward(1.0), std::exp(-1.0), 1e-16);
}

}  // namespace
}  // namespace lsps::sim
