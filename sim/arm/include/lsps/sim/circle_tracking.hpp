// The circle-tracking task of Fig. 3/4: the target moves once around a circle (centre (0.4, 0.3),
// radius 0.2) over T steps; at step t the arm takes the joint angles a_t and the reward is
// r_t = exp(−D_t), D_t the end-effector-to-target distance (eq. 24). The metric of a policy is Σ_t D_t.
#pragma once

#include <Eigen/Core>

#include "lsps/sim/planar_arm.hpp"

namespace lsps::sim {

struct CircleSettings {
  double centre_x_m = 0.4;
  double centre_y_m = 0.3;
  double radius_m = 0.2;
  int steps = 50;  // T
};

class CircleTracking {
 public:
  CircleTracking(PlanarArm arm, CircleSettings settings = {});

  const PlanarArm& arm() const { return arm_; }
  int steps() const { return settings_.steps; }
  // Target at step t = 0..T−1: angle 2π t / T (one revolution, the start not repeated).
  Eigen::Vector2d target_m(int t) const;

  // Distances D_t for joint-angle trajectories (D × T, column t = a_t). Writes `distances_m` (T).
  void distances(const Eigen::Ref<const Eigen::MatrixXd>& angles_rad, Eigen::Ref<Eigen::VectorXd> distances_m) const;
  // r_t = exp(−D_t).
  static double reward(double distance_m);

 private:
  PlanarArm arm_;
  CircleSettings settings_;
  Eigen::Matrix2Xd targets_m_;
};

}  // namespace lsps::sim
