#include "servo_force.hpp"

#include <algorithm>
#include <cmath>

namespace lsps::sim::detail {

void ServoForce::set_actuated(int joint, int q_index, int u_index, double max_torque_Nm) {
  q_[joint] = q_index;
  u_[joint] = u_index;
  actuated_[joint] = q_index >= 0;
  max_torque_[joint] = max_torque_Nm;
}

void ServoForce::set_coupling(int q_left, int u_left, int q_right, int u_right,
                              double stiffness_Nm_per_rad, double damping_Nm_s_per_rad) {
  cq_left_ = q_left;
  cu_left_ = u_left;
  cq_right_ = q_right;
  cu_right_ = u_right;
  coupling_k_ = stiffness_Nm_per_rad;
  coupling_d_ = damping_Nm_s_per_rad;
}

void ServoForce::motor_torques(const SimTK::State& state,
                               std::array<double, kNaoJoints>& tau_Nm) const {
  const SimTK::Vector& q = state.getQ();
  const SimTK::Vector& u = state.getU();
  for (int j = 0; j < kNaoJoints; ++j)
    tau_Nm[j] = actuated_[j] ? std::clamp(unclamped(j, q, u), -max_torque_[j], max_torque_[j]) : 0.0;
}

void ServoForce::add_implicit_terms(const SimTK::State& state, ImplicitMatrix& D,
                                    ImplicitMatrix& K) const {
  const SimTK::Vector& q = state.getQ();
  const SimTK::Vector& u = state.getU();
  for (int j = 0; j < kNaoJoints; ++j) {
    if (!actuated_[j]) continue;
    if (std::abs(unclamped(j, q, u)) >= max_torque_[j]) continue;
    D(u_[j], u_[j]) += command_[j].kd_Nm_s_per_rad;
    K(u_[j], u_[j]) += command_[j].kp_Nm_per_rad;
  }
  if (cu_left_ >= 0) {
    const int l = cu_left_, r = cu_right_;
    D(l, l) += coupling_d_;
    D(r, r) += coupling_d_;
    D(l, r) -= coupling_d_;
    D(r, l) -= coupling_d_;
    K(l, l) += coupling_k_;
    K(r, r) += coupling_k_;
    K(l, r) -= coupling_k_;
    K(r, l) -= coupling_k_;
  }
  for (const PinLimit& lim : limits_) {
    const double qi = q[lim.q];
    if (qi > lim.upper_rad || qi < lim.lower_rad) {
      K(lim.u, lim.u) += kLimitStiffness_Nm_per_rad;
      D(lim.u, lim.u) += kLimitDamping_Nm_s_per_rad;
    }
  }
}

void ServoForce::calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&,
                           SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobility_forces) const {
  const SimTK::Vector& q = state.getQ();
  const SimTK::Vector& u = state.getU();
  for (int j = 0; j < kNaoJoints; ++j) {
    if (!actuated_[j]) continue;
    mobility_forces[u_[j]] += std::clamp(unclamped(j, q, u), -max_torque_[j], max_torque_[j]);
  }
  if (cu_left_ >= 0) {
    const double tau_couple = coupling_k_ * (q[cq_left_] - q[cq_right_]) +
                              coupling_d_ * (u[cu_left_] - u[cu_right_]);
    mobility_forces[cu_right_] += tau_couple;
    mobility_forces[cu_left_] -= tau_couple;
  }
  for (const PinLimit& lim : limits_) {
    const double qi = q[lim.q];
    const double vi = u[lim.u];
    if (qi > lim.upper_rad)
      mobility_forces[lim.u] += -kLimitStiffness_Nm_per_rad * (qi - lim.upper_rad) -
                                kLimitDamping_Nm_s_per_rad * vi;
    else if (qi < lim.lower_rad)
      mobility_forces[lim.u] += kLimitStiffness_Nm_per_rad * (lim.lower_rad - qi) -
                                kLimitDamping_Nm_s_per_rad * vi;
  }
}

}  // namespace lsps::sim::detail
