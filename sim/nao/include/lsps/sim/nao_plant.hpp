// sim::NaoPlant: the Simbody NAO H25 as a plant that steps one control period per command.
//
// It owns its System, State and stepper; one NaoPlant per thread (a Simbody System shared by
// threads gives wrong results). Simbody allocates on every step, so a NaoPlant never runs on the
// RT thread: it sits behind the HAL (sim::PlantBus) or in an offline rollout worker.
// This header carries no Simbody types, so code that includes it need not be built with -UNDEBUG.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "lsps/hal/joint_bus.hpp"
#include "lsps/sim/nao_data.hpp"
#include "lsps/sim/nao_joints.hpp"

namespace lsps::sim {

namespace detail {
class NaoSystem;
}

// Servo gains per bus joint (MIT mode). standard() is what the task and the hold posture use.
struct NaoGains {
  std::array<double, kNaoJoints> kp_Nm_per_rad{};
  std::array<double, kNaoJoints> kd_Nm_s_per_rad{};
  static NaoGains standard();
};

// Ground contact (see sim/README.md for why these values).
struct NaoContactConfig {
  double plane_modulus_Pa = 5.0e6;       // effective Hertz modulus (Simbody E = 1e7 on both sides)
  double dissipation_s_per_m = 2.0;      // Hunt–Crossley dissipation
  double friction_coefficient = 0.9;     // μ; not a sourced value (geometry.md §3)
  double tangential_stiffness_N_per_m = 2.0e4;
  double tangential_damping_N_s_per_m = 30.0;
  double sole_sphere_radius_m = 0.01;    // 4 spheres per sole, at the corners pulled in by 5 mm
  double sole_inset_m = 0.005;
};

struct NaoPlantConfig {
  std::string data_dir = default_nao_data_dir();
  double control_period_s = 0.01;  // NAO's DCM cycle, 100 Hz
  double step_s = 0.002;           // fixed step (5 per control period), linearly implicit
  double settle_s = 1.0;           // StandInit is held this long before it is saved as the reset state
  bool v6_head = false;            // use the V6 head mass properties (nao_h25_links_v6.csv)
  NaoContactConfig contact;
  NaoGains gains = NaoGains::standard();
};

// What the plant measures after each control period (SI units, ground frame: z up, origin on the
// floor between the feet at StandInit).
struct NaoSensors {
  double time_s = 0.0;
  std::array<double, kNaoJoints> q_rad{};       // hands: opening 0..1
  std::array<double, kNaoJoints> v_rad_s{};
  std::array<double, kNaoJoints> tau_Nm{};      // servo torque after the clamp (hands: 0)
  std::array<double, 4> torso_quaternion_wxyz{1.0, 0.0, 0.0, 0.0};
  double torso_roll_rad = 0.0, torso_pitch_rad = 0.0, torso_yaw_rad = 0.0;  // body-fixed X-Y-Z
  std::array<double, 3> torso_position_m{};
  double head_height_m = 0.0;                   // HeadPitch axis above the floor
  // Sole clearance: the lowest of the foot's four contact-sphere bottoms above the floor
  // (0 while the sole touches; slightly negative = the compliant penetration).
  double left_foot_height_m = 0.0, right_foot_height_m = 0.0;
  // Mean of the four corner heights, each clipped at 0: rises smoothly as a sole tilts or lifts.
  double left_foot_mean_height_m = 0.0, right_foot_mean_height_m = 0.0;
  std::array<double, 3> left_sole_m{}, right_sole_m{};  // sole frame origin (below the ankle)
  double left_sole_force_N = 0.0, right_sole_force_N = 0.0;  // total normal force (FSR-like)
  std::array<double, 3> com_m{};
};

// Named points of the forward kinematics, in the torso frame (for validation and tools).
struct NaoKeyPoints {
  std::array<double, 3> left_sole_m{}, right_sole_m{};
  std::array<double, 3> left_hand_m{}, right_hand_m{};  // HandOffset point on the wrist link
  std::array<double, 3> head_pitch_axis_m{};
  std::array<double, 3> com_m{};
};

class NaoPlant {
 public:
  // Builds the model from the reference tables, places the robot in StandInit with both soles flat
  // on the floor, holds it for settle_s and saves that State for reset(). Throws on bad data.
  explicit NaoPlant(const NaoPlantConfig& config = NaoPlantConfig{});
  ~NaoPlant();
  NaoPlant(const NaoPlant&) = delete;
  NaoPlant& operator=(const NaoPlant&) = delete;

  // Back to the saved StandInit State (time 0); about 0.1 ms.
  void reset();
  // One control period with this MIT-mode command (joint order: NaoJoint). Non-finite entries are
  // replaced by a hold of the current position with the standard gains (counted).
  void step(const hal::JointCommand& command);

  const NaoSensors& sensors() const;
  void read(hal::JointState& state) const;  // q, v, τ of the last step, all kOk

  // A command holding posture q with the configured gains.
  hal::JointCommand hold_command(const std::array<double, kNaoJoints>& q_rad) const;
  // The same with all gains zero (servos limp).
  hal::JointCommand limp_command() const;

  double total_mass_kg() const;
  const NaoPlantConfig& config() const;
  const std::array<double, kNaoJoints>& lower_limits_rad() const;
  const std::array<double, kNaoJoints>& upper_limits_rad() const;
  const std::array<double, kNaoJoints>& max_torque_Nm() const;
  const std::array<double, kNaoJoints>& max_velocity_rad_s() const;
  std::int64_t rejected_commands() const;

  // Forward kinematics of posture q with the torso frame at the origin (does not touch the
  // simulated State).
  NaoKeyPoints key_points_in_torso(const std::array<double, kNaoJoints>& q_rad) const;

  // Internal access for the filmstrip renderer (sim/nao/src only).
  detail::NaoSystem& system_internals();

 private:
  std::unique_ptr<detail::NaoSystem> sys_;
};

}  // namespace lsps::sim
