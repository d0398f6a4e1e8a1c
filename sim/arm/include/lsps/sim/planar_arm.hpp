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

  // End-effector position for joint angles q (relative angles, rad); the first min(size, joints)
  // angles are used.
  Eigen::Vector2d end_effector_m(const Eigen::Ref<const Eigen::VectorXd>& q_rad) const;
  // The same for every column of q (joints × T) into tips (2 × T), with the sines and cosines of all
  // T · joints angles taken together (vectorised: see sincos_implementation). Column t gives exactly
  // end_effector_m(q.col(t)). Throws std::invalid_argument on other sizes.
  void end_effectors_m(const Eigen::Ref<const Eigen::MatrixXd>& q_rad, Eigen::Ref<Eigen::MatrixXd> tips_m) const;

  // "sleef-avx", "sleef-sse2" or "libm": how this build on this CPU takes the sines and cosines.
  static const char* sincos_implementation();

 private:
  int joints_;
  double link_length_m_;
};

}  // namespace lsps::sim
