// Planar-arm kinematics and the circle task against hand-computed configurations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <random>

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

// The vectorised kinematics (SLEEF's sincos where built, sim/arm/src/sincos_many.hpp) against the
// plain sum in long double with the C library's sinl/cosl (within the error bound
// below), for many random configurations: every
// link count from 1 to 9 (odd ones leave a lane over), 20 and 300 (longer than the 256-angle buffer)
// and T up to 40 steps (runs across the buffer), with angles up to ±20 rad; and each batched column equal to the one-column call.
TEST(PlanarArm, BatchedTipsMatchALongDoubleReferenceAndTheOneColumnCall) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> angle(-2.0, 2.0);
  double worst_m = 0.0;
  for (const int links : {1, 2, 3, 4, 5, 6, 7, 8, 9, 20, 300})  // 300: more than the 256-angle buffer
    for (const int steps : {1, 2, 3, 29, 40}) {
      const PlanarArm arm(links);
      Eigen::MatrixXd q(links, steps);
      for (Eigen::Index i = 0; i < q.size(); ++i) q.data()[i] = angle(gen);
      q(0, 0) = 20.0;  // a large angle: the argument reduction
      Eigen::MatrixXd tips(2, steps);
      arm.end_effectors_m(q, tips);
      for (int t = 0; t < steps; ++t) {
        // The absolute angles summed in double, as the arm sums them (their rounding is the
        // model's, not the sines'); their sines and cosines and the tip in long double.
        double a = 0.0;
        long double x = 0.0L, y = 0.0L;
        for (int j = 0; j < links; ++j) {
          a += q(j, t);
          x += std::cos(static_cast<long double>(a)) / links;
          y += std::sin(static_cast<long double>(a)) / links;
        }
        // Each term (≤ 1/links) within 1 ULP, and each of the links additions rounds by at most
        // half an ULP of a partial sum (≤ 1): in all ≤ (2 + links/2) ε.
        const double bound_m = (2.0 + 0.5 * links) * std::numeric_limits<double>::epsilon();
        const double error_m = std::max(std::abs(static_cast<double>(x - tips(0, t))),
                                        std::abs(static_cast<double>(y - tips(1, t))));
        EXPECT_LE(error_m, bound_m) << links << " links, step " << t << ", sincos " << PlanarArm::sincos_implementation();
        worst_m = std::max(worst_m, error_m / bound_m);
        EXPECT_TRUE(tips.col(t) == arm.end_effector_m(q.col(t))) << links << " links, step " << t;
      }
    }
  RecordProperty("worst_error_over_bound", std::to_string(worst_m));
  const PlanarArm arm(3);
  Eigen::MatrixXd tips(2, 4);
  EXPECT_THROW(arm.end_effectors_m(Eigen::MatrixXd::Zero(2, 4), tips), std::invalid_argument);
  EXPECT_THROW(arm.end_effectors_m(Eigen::MatrixXd::Zero(3, 5), tips), std::invalid_argument);
  // A stride: the tips written into a block of a larger matrix.
  Eigen::MatrixXd wide = Eigen::MatrixXd::Constant(3, 4, 7.0);
  const Eigen::MatrixXd q = Eigen::MatrixXd::Constant(3, 4, 0.1);
  arm.end_effectors_m(q, wide.topRows(2));
  arm.end_effectors_m(q, tips);
  EXPECT_TRUE(wide.topRows(2) == tips);
  EXPECT_TRUE(wide.row(2) == Eigen::RowVectorXd::Constant(4, 7.0));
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
