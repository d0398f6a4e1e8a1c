// One independent damped inertia per joint: I q'' = tau(q, q') - b q', with tau the MIT servo law.
// Integrated with classical RK4 on sub-steps of at most max_substep_s, the servo law evaluated at
// every stage. With the servo law linear (no torque clamp) the closed loop is the second-order
// system I q'' + (b + kd) q' + kp q = kp q* + kd v* + tau_ff, which the tests check in closed form.
#pragma once

#include <array>

#include "lsps/hal/joint_bus.hpp"
#include "lsps/sim/drive_emulator/plant.hpp"

namespace lsps::sim {

struct DampedInertiaJoint {
  double inertia_kg_m2 = 0.01;
  double damping_Nm_s_per_rad = 0.05;
  double position_rad = 0.0;  // initial state
  double velocity_rad_s = 0.0;
};

class DampedInertiaPlant final : public Plant {
 public:
  // joints in [1, hal::kMaxJoints]; every joint gets `joint` as parameters and initial state.
  DampedInertiaPlant(int joints, const DampedInertiaJoint& joint, double max_substep_s = 1e-4) noexcept;
  void set_joint(int j, const DampedInertiaJoint& joint) noexcept;

  int joints() const noexcept override { return joints_; }
  void step(const ServoTarget* targets, double dt_s) override;
  double position_rad(int j) const noexcept override { return q_[j]; }
  double velocity_rad_s(int j) const noexcept override { return v_[j]; }
  double effort_Nm(int j) const noexcept override { return tau_[j]; }
  bool reset() override;

 private:
  int joints_;
  double max_substep_s_;
  std::array<DampedInertiaJoint, hal::kMaxJoints> params_{};  // includes the initial state
  std::array<double, hal::kMaxJoints> q_{}, v_{}, tau_{};
};

}  // namespace lsps::sim
