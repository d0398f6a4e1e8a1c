// The Simbody side of sim::NaoPlant (internal; includes Simbody, compile with -UNDEBUG).
#pragma once

#include <Simbody.h>

#include <array>
#include <map>
#include <string>
#include <vector>

#include "ground_contact.hpp"
#include "mass_matrix.hpp"
#include "lsps/sim/nao_plant.hpp"
#include "servo_force.hpp"

namespace lsps::sim::detail {

class NaoSystem {
 public:
  NaoSystem(const NaoPlantConfig& config, NaoReferenceData data);

  // Model construction (nao_model.cpp).
  void build();
  // Puts the default state in StandInit with both soles flat, sphere bottoms 0.5 mm above the floor.
  void place_standinit(SimTK::State& state) const;

  // One fixed step: u += Δu with (M + h·D + h²·K)·Δu = h·(f − c) − h²·K·u (M·u̇ = f − c; linearly
  // implicit in the joint-space servo/coupling/stop springs and dampers and in the contact,
  // explicit in gravity and the velocity terms c); q += h·N(q)·u; renormalise the torso
  // quaternion; slide the friction anchors.
  void integrate_step(SimTK::State& state, double h);
  void update_sensors();
  // The applied forces of the state (Stage::Velocity realised): servos, coupling and stops as
  // mobility forces; gravity and the ground contact as body forces.
  void calc_applied_forces(const SimTK::State& state, SimTK::Vector& mobility_forces,
                           SimTK::Vector_<SimTK::SpatialVec>& body_forces) const;
  void set_command(const hal::JointCommand& cmd);

  NaoPlantConfig config;
  NaoReferenceData data;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::Force::Gravity gravity;

  std::map<std::string, SimTK::MobilizedBody> link_body;  // by link name
  SimTK::MobilizedBodyIndex torso, head, left_foot, right_foot, left_wrist, right_wrist;
  SimTK::MobilizedBodyIndex right_hip_yaw_pitch;
  int torso_q0 = 0;  // first q of the torso's free mobilizer (its unit quaternion)
  std::array<SimTK::MobilizedBodyIndex, kNaoJoints> joint_body{};  // invalid for the hands
  std::map<SimTK::MobilizedBodyIndex, SimTK::Vec3> pin_axis;       // unit axis in the child body

  ServoForce* servo = nullptr;            // owned by its Force::Custom
  GroundContactForce* contact = nullptr;  // owned by its Force::Custom

  std::array<double, kNaoJoints> lower_rad{}, upper_rad{}, max_torque_Nm{}, max_velocity_rad_s{};

  SimTK::State state;
  SimTK::State standinit_state;
  std::vector<GroundContactForce::Anchor> standinit_anchors;
  std::array<double, kNaoJoints> hand_opening{};  // kinematic hand state (only the two hands used)
  std::array<double, kNaoJoints> standinit_hand_opening{};

  NaoSensors sensors;
  std::int64_t rejected_commands = 0;
  std::int64_t steps_taken = 0;
  MassMatrixTree mass_tree;  // set by build()
  struct BodyWeight {
    const SimTK::MobilizedBody* body;  // Simbody's own handle (getMobilizedBody costs a dynamic_cast)
    SimTK::Vec3 com_in_body;
    SimTK::Vec3 weight_N;  // m·g, in ground
  };
  std::vector<BodyWeight> body_weights;  // every body but Ground (set by build())

  static constexpr double kSoleBelowAnkle_m = 0.04511;
  static constexpr double kHipCouplingStiffness_Nm_per_rad = 300.0;
  static constexpr double kHipCouplingDamping_Nm_s_per_rad = 0.5;

 private:
  SimTK::Vector qdot_scratch_, residual_, mobility_forces_;
  SimTK::Vector_<SimTK::SpatialVec> body_forces_;
  const SimTK::Vector zero_udot_;  // empty: Simbody reads it as u̇ = 0
  MassMatrixWorkspace mass_work_;
  ImplicitMatrix mass_eigen_, damping_, stiffness_, system_matrix_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 32, 1> rhs_, delta_u_;
  std::vector<ContactPointForce> contact_scratch_;
};

}  // namespace lsps::sim::detail
