// MIT-mode joint servos, the HipYawPitch gear coupling and joint-limit stops (internal; includes
// Simbody, compile with -UNDEBUG).
//
// τ = clamp(kp·(q_des − q) + kd·(v_des − v) + τ_ff, ±τ_max) on each actuated bus joint: the same
// law (hal::mit_torque_Nm) the CAN drives run, so a hal::JointCommand drives the simulation exactly
// as it would drive the motors. The HipYawPitch motor acts on the left pin; a stiff gear coupling (spring–damper on
// q_R − q_L) carries it to the right pin (see nao_model.cpp for why not a constraint). Every pin
// also has a one-sided spring–damper stop beyond its URDF limits (the real joints' hard stops; they
// matter when the servos are limp or saturated).
//
// The stepper treats these joint-space springs and dampers implicitly (add_implicit_terms), so
// the servo gains a command carries never limit the step size.
#pragma once

#include <Eigen/Core>
#include <Simbody.h>

#include <array>
#include <vector>

#include "lsps/hal/mit_command.hpp"
#include "lsps/sim/nao_joints.hpp"

namespace lsps::sim::detail {

// The command in force on each bus joint: the bus's own per-joint type, nothing converted.
using ServoCommand = std::array<hal::MitCommand, kNaoJoints>;

struct PinLimit {
  int q = -1, u = -1;  // state indices of the pin
  double lower_rad = 0.0;
  double upper_rad = 0.0;
};

// Joint-space stiffness and damping seen by the stepper: (M + h·D + h²·K)·Δu = h·(M·u̇ − h·K·u).
using ImplicitMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 32, 32>;

class ServoForce : public SimTK::Force::Custom::Implementation {
 public:
  // Bus joint j is actuated through the pin with state indices (q, u) (hands are not: -1).
  void set_actuated(int joint, int q_index, int u_index, double max_torque_Nm);
  int q_index(int joint) const { return q_[joint]; }  // -1 for the hands
  int u_index(int joint) const { return u_[joint]; }
  void add_limit(const PinLimit& limit) { limits_.push_back(limit); }
  // Torque k·(q_L − q_R) + d·(v_L − v_R) on the right pin, its reaction on the left.
  void set_coupling(int q_left, int u_left, int q_right, int u_right, double stiffness_Nm_per_rad,
                    double damping_Nm_s_per_rad);

  // The command in force; the plant sets it once per control period, between integration steps
  // (the stepper re-realises every step, so no stale cache can survive a change).
  ServoCommand& command() { return command_; }
  const ServoCommand& command() const { return command_; }

  // Servo torque per bus joint at `state` (after the clamp; 0 for hands).
  void motor_torques(const SimTK::State& state, std::array<double, kNaoJoints>& tau_Nm) const;
  // Adds ∂τ/∂q (as −K) and ∂τ/∂u (as −D) of everything this force applies at `state`; a clamped
  // servo contributes nothing (its torque is constant there).
  void add_implicit_terms(const SimTK::State& state, ImplicitMatrix& D, ImplicitMatrix& K) const;

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& particle_forces,
                 SimTK::Vector& mobility_forces) const override;
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

  static constexpr double kLimitStiffness_Nm_per_rad = 30.0;
  static constexpr double kLimitDamping_Nm_s_per_rad = 0.05;

 private:
  double unclamped(int j, const SimTK::Vector& q, const SimTK::Vector& u) const {
    return hal::mit_torque_Nm(command_[j], q[q_[j]], u[u_[j]]);
  }

  std::array<int, kNaoJoints> q_{}, u_{};
  std::array<bool, kNaoJoints> actuated_{};
  std::array<double, kNaoJoints> max_torque_{};
  std::vector<PinLimit> limits_;
  int cq_left_ = -1, cu_left_ = -1, cq_right_ = -1, cu_right_ = -1;
  double coupling_k_ = 0.0, coupling_d_ = 0.0;
  ServoCommand command_;
};

}  // namespace lsps::sim::detail
