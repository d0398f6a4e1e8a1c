#include "lsps/sim/drive_emulator/damped_inertia_plant.hpp"

#include <cmath>

namespace lsps::sim {

DampedInertiaPlant::DampedInertiaPlant(int joints, const DampedInertiaJoint& joint,
                                       double max_substep_s) noexcept
    : joints_(std::clamp(joints, 1, hal::kMaxJoints)),
      max_substep_s_(max_substep_s > 0 ? max_substep_s : 1e-4) {
  for (int j = 0; j < joints_; ++j) set_joint(j, joint);
}

void DampedInertiaPlant::set_joint(int j, const DampedInertiaJoint& joint) noexcept {
  params_[j] = joint;
  q_[j] = joint.position_rad;
  v_[j] = joint.velocity_rad_s;
  tau_[j] = 0.0;
}

bool DampedInertiaPlant::reset() {
  for (int j = 0; j < joints_; ++j) set_joint(j, params_[j]);
  return true;
}

void DampedInertiaPlant::step(const ServoTarget* targets, double dt_s) {
  if (!(dt_s > 0.0)) return;
  const int substeps = static_cast<int>(std::ceil(dt_s / max_substep_s_));
  const double h = dt_s / substeps;
  for (int j = 0; j < joints_; ++j) {
    const ServoTarget& t = targets[j];
    const double inv_inertia = 1.0 / params_[j].inertia_kg_m2;
    const double b = params_[j].damping_Nm_s_per_rad;
    auto accel = [&](double q, double v) { return (servo_torque_Nm(t, q, v) - b * v) * inv_inertia; };
    double q = q_[j], v = v_[j];
    for (int s = 0; s < substeps; ++s) {
      const double k1q = v, k1v = accel(q, v);
      const double k2q = v + 0.5 * h * k1v, k2v = accel(q + 0.5 * h * k1q, v + 0.5 * h * k1v);
      const double k3q = v + 0.5 * h * k2v, k3v = accel(q + 0.5 * h * k2q, v + 0.5 * h * k2v);
      const double k4q = v + h * k3v, k4v = accel(q + h * k3q, v + h * k3v);
      q += h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
      v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    q_[j] = q;
    v_[j] = v;
    tau_[j] = servo_torque_Nm(t, q, v);
  }
}

}  // namespace lsps::sim
