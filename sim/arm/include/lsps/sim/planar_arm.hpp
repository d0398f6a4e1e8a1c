// A planar arm of d revolute joints and links of length 1/d, base at the origin, each joint angle
// relative to the previous link (paper Sec. V-A). Pure kinematics, no allocation per call.
#pragma once

#include <Eigen/Core>

namespace lsps::sim {

class PlanarArm {
 public:
  explicit PlanarArm(int joints);  // throws std::invalid_argument for joints < 1

  int joints() const { return joints_; }
  double link_length_m() const { return link_length_m_; }

  // End-effector position for joint angles q (relative angles, rad).
  Eigen::Vector2d end_effector_m(const Eigen::Ref<const Eigen::VectorXd>& q_rad) const;

 private:
  int joints_;
  double link_length_m_;
};

}  // namespace lsps::sim
