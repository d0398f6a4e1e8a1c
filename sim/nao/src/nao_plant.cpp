#include "lsps/sim/nao_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "nao_system.hpp"

namespace lsps::sim {

using namespace SimTK;

NaoGains NaoGains::standard() {
  // Legs: stiff like NAO's position servos: the one-leg stance loads the stance hip roll with
  // ≈2.9 N·m (limit 3.35), a 0.03 rad sag at kp = 100 (kp = 40 sagged 0.07 rad and the reference
  // lift reached only 1.1 cm). The stepper treats kp/kd implicitly, so gains do not limit the step.
  // Arms and head: softer, their loads are small. Wrists: tiny inertia (7e-5 kg·m²), small gains.
  NaoGains g;
  for (int j = 0; j < kNaoJoints; ++j) {
    g.kp_Nm_per_rad[j] = 8.0;
    g.kd_Nm_s_per_rad[j] = 0.06;
  }
  for (int j = kLHipYawPitch; j <= kRAnkleRoll; ++j) {
    g.kp_Nm_per_rad[j] = 100.0;
    g.kd_Nm_s_per_rad[j] = 0.5;
  }
  for (int j : {kLWristYaw, kRWristYaw}) {
    g.kp_Nm_per_rad[j] = 1.0;
    g.kd_Nm_s_per_rad[j] = 0.005;
  }
  for (int j : {kLHand, kRHand}) {  // not a motor in the model; kept for a sane command
    g.kp_Nm_per_rad[j] = 0.0;
    g.kd_Nm_s_per_rad[j] = 0.0;
  }
  return g;
}

namespace detail {

void NaoSystem::calc_applied_forces(const State& s, Vector& mobility_forces,
                                    Vector_<SpatialVec>& body_forces) const {
  // What realize(Stage::Dynamics) sums (tests/sim/nao_stepper_test.cpp holds the two equal),
  // without Simbody's per-force bookkeeping: a sixth of a step.
  mobility_forces.resize(s.getNU());
  mobility_forces = 0.0;
  body_forces.resize(matter.getNumBodies());
  body_forces = SpatialVec(Vec3(0.0), Vec3(0.0));
  Vector_<Vec3> no_particles;
  servo->calcForce(s, body_forces, no_particles, mobility_forces);
  contact->calcForce(s, body_forces, no_particles, mobility_forces);
  for (const BodyWeight& w : body_weights) {
    const Vec3 com_in_ground = w.body->getBodyRotation(s) * w.com_in_body;
    body_forces[w.body->getMobilizedBodyIndex()] += SpatialVec(com_in_ground % w.weight_N, w.weight_N);
  }
}

void NaoSystem::integrate_step(State& s, double h) {
  // Velocity kinematics (Position was realised at the end of the last step) and applied forces.
  system.realize(s, Stage::Velocity);
  calc_applied_forces(s, mobility_forces_, body_forces_);
  const int n = s.getNU();
  // M·u̇ = f − c: inverse dynamics at u̇ = 0 gives the residual c − f in O(n), so the step needs
  // neither Simbody's forward dynamics (its articulated-body inertias were a third of a step) nor
  // u̇ itself: M is formed every step anyway (composite-rigid-body algorithm, 6 µs; calcM took 60).
  matter.calcResidualForceIgnoringConstraints(s, mobility_forces_, body_forces_, zero_udot_, residual_);
  calc_mass_matrix(matter, s, mass_tree, mass_work_, mass_eigen_);
  // Linearly implicit in the joint-space springs/dampers and the contact, H = h·D + h²·K:
  //   (M + H)·Δu = h·(f − c) − h²·K·u.
  damping_.setZero(n, n);
  stiffness_.setZero(n, n);
  servo->add_implicit_terms(s, damping_, stiffness_);
  contact->add_implicit_terms(s, damping_, stiffness_);
  const Eigen::Map<const Eigen::VectorXd> u_now(&s.getU()[0], n);
  const Eigen::Map<const Eigen::VectorXd> residual(&residual_[0], n);
  rhs_.noalias() = -h * residual;
  rhs_.noalias() -= (h * h) * (stiffness_ * u_now);
  system_matrix_.noalias() = h * damping_ + (h * h) * stiffness_;
  system_matrix_ += mass_eigen_;
  delta_u_ = system_matrix_.llt().solve(rhs_);
  Vector& u_new = s.updU();
  for (int i = 0; i < n; ++i) u_new[i] += delta_u_[i];
  // q̇ = N(q)·u with the new u (semi-explicit: positions see the updated velocities).
  matter.multiplyByN(s, false, s.getU(), qdot_scratch_);
  s.updQ() += h * qdot_scratch_;
  s.updTime() += h;
  // The only position constraint is the torso quaternion's unit norm.
  Vector& q = s.updQ();
  const int q0 = torso_q0;
  const double norm = std::sqrt(q[q0] * q[q0] + q[q0 + 1] * q[q0 + 1] + q[q0 + 2] * q[q0 + 2] +
                                q[q0 + 3] * q[q0 + 3]);
  for (int i = 0; i < 4; ++i) q[q0 + i] /= norm;
  system.realize(s, Stage::Position);
  contact->update_anchors(s);
  ++steps_taken;
}

void NaoSystem::set_command(const hal::JointCommand& cmd) {
  ServoCommand& c = servo->command();
  bool bad = cmd.joints != kNaoJoints;
  for (int j = 0; j < kNaoJoints && !bad; ++j) {
    const hal::MitCommand& m = cmd.joint[j];
    bad = !hal::all_finite(m) || m.kp_Nm_per_rad < 0.0 || m.kd_Nm_s_per_rad < 0.0;
  }
  if (bad) {
    // Rejected: hold where the joints are, with the standard gains (what a drive does on a bad frame).
    ++rejected_commands;
    for (int j = 0; j < kNaoJoints; ++j)
      c[j] = hal::MitCommand{sensors.q_rad[j], 0.0, config.gains.kp_Nm_per_rad[j], config.gains.kd_Nm_s_per_rad[j], 0.0};
    return;
  }
  for (int j = 0; j < kNaoJoints; ++j) c[j] = cmd.joint[j];
}

void NaoSystem::update_sensors() {
  system.realize(state, Stage::Velocity);
  NaoSensors& out = sensors;
  out.time_s = state.getTime();
  // The pins' q and u straight from the state's vectors (what MobilizedBody::getOneQ/getOneU
  // return, without a Simbody lookup per joint).
  const Vector& q = state.getQ();
  const Vector& u = state.getU();
  for (int j = 0; j < kNaoJoints; ++j) {
    if (is_hand(j)) {
      out.q_rad[j] = hand_opening[j];
      out.v_rad_s[j] = 0.0;
      continue;
    }
    out.q_rad[j] = q[servo->q_index(j)];
    out.v_rad_s[j] = u[servo->u_index(j)];
  }
  servo->motor_torques(state, out.tau_Nm);

  const Transform& X_GT = matter.getMobilizedBody(torso).getBodyTransform(state);
  const Quaternion quat = X_GT.R().convertRotationToQuaternion();
  for (int i = 0; i < 4; ++i) out.torso_quaternion_wxyz[i] = quat[i];
  const Vec3 xyz = X_GT.R().convertRotationToBodyFixedXYZ();
  out.torso_roll_rad = xyz[0];
  out.torso_pitch_rad = xyz[1];
  out.torso_yaw_rad = xyz[2];
  for (int i = 0; i < 3; ++i) out.torso_position_m[i] = X_GT.p()[i];

  out.head_height_m = matter.getMobilizedBody(head).getBodyOriginLocation(state)[2];
  const Vec3 sole(0, 0, -kSoleBelowAnkle_m);
  const Vec3 ls = matter.getMobilizedBody(left_foot).findStationLocationInGround(state, sole);
  const Vec3 rs = matter.getMobilizedBody(right_foot).findStationLocationInGround(state, sole);
  for (int i = 0; i < 3; ++i) {
    out.left_sole_m[i] = ls[i];
    out.right_sole_m[i] = rs[i];
  }

  contact->evaluate(state, contact_scratch_);
  double lowest[2] = {1e9, 1e9};
  double mean[2] = {0.0, 0.0};
  int corners[2] = {0, 0};
  double force[2] = {0.0, 0.0};
  const auto& spheres = contact->spheres();
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const int g = static_cast<int>(spheres[i].group);
    if (g > 1) continue;
    const double z = contact_scratch_[i].point_in_ground[2];
    lowest[g] = std::min(lowest[g], z);
    mean[g] += std::max(z, 0.0);
    ++corners[g];
    force[g] += contact_scratch_[i].force_in_ground[2];
  }
  out.left_foot_height_m = lowest[0];
  out.right_foot_height_m = lowest[1];
  out.left_foot_mean_height_m = mean[0] / std::max(1, corners[0]);
  out.right_foot_mean_height_m = mean[1] / std::max(1, corners[1]);
  out.left_sole_force_N = force[0];
  out.right_sole_force_N = force[1];
  const Vec3 com = matter.calcSystemMassCenterLocationInGround(state);
  for (int i = 0; i < 3; ++i) out.com_m[i] = com[i];
}

}  // namespace detail

NaoPlant::NaoPlant(const NaoPlantConfig& config) {
  if (!(config.step_s > 0.0) || !(config.control_period_s >= config.step_s))
    throw std::invalid_argument("NaoPlant: need 0 < step_s <= control_period_s");
  const double ratio = config.control_period_s / config.step_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    throw std::invalid_argument("NaoPlant: control_period_s must be a multiple of step_s");
  NaoReferenceData data = load_nao_reference(config.data_dir, config.v6_head);
  sys_ = std::make_unique<detail::NaoSystem>(config, std::move(data));
  sys_->build();
  sys_->place_standinit(sys_->state);
  for (int j : {kLHand, kRHand}) sys_->hand_opening[j] = kStandInit[j];
  sys_->update_sensors();
  // Settle: hold StandInit until the contact has found its equilibrium, then save.
  const hal::JointCommand hold = hold_command(kStandInit);
  const int periods = static_cast<int>(std::lround(config.settle_s / config.control_period_s));
  for (int k = 0; k < periods; ++k) step(hold);
  sys_->state.setTime(0.0);
  sys_->standinit_state = sys_->state;
  sys_->standinit_anchors = sys_->contact->anchors();
  sys_->standinit_hand_opening = sys_->hand_opening;
  sys_->update_sensors();
}

NaoPlant::~NaoPlant() = default;

void NaoPlant::reset() {
  sys_->state = sys_->standinit_state;
  sys_->contact->set_anchors(sys_->standinit_anchors);
  sys_->hand_opening = sys_->standinit_hand_opening;
  sys_->update_sensors();
}

void NaoPlant::step(const hal::JointCommand& command) {
  detail::NaoSystem& s = *sys_;
  s.set_command(command);
  const int steps = static_cast<int>(std::lround(s.config.control_period_s / s.config.step_s));
  for (int k = 0; k < steps; ++k) s.integrate_step(s.state, s.config.step_s);
  // Hands: a massless follower at the hand motor's maximum speed.
  for (int j : {kLHand, kRHand}) {
    const double target = std::clamp(s.servo->command()[j].position_rad, s.lower_rad[j], s.upper_rad[j]);
    const double max_move = s.max_velocity_rad_s[j] * s.config.control_period_s;
    s.hand_opening[j] += std::clamp(target - s.hand_opening[j], -max_move, max_move);
  }
  s.update_sensors();
}

const NaoSensors& NaoPlant::sensors() const { return sys_->sensors; }

void NaoPlant::read(hal::JointState& state) const {
  const NaoSensors& s = sys_->sensors;
  state.joints = kNaoJoints;
  state.stamp_ns = static_cast<std::int64_t>(std::llround(s.time_s * 1e9));
  for (int j = 0; j < kNaoJoints; ++j) {
    state.position_rad[j] = s.q_rad[j];
    state.velocity_rad_s[j] = s.v_rad_s[j];
    state.effort_Nm[j] = s.tau_Nm[j];
    state.status[j] = hal::JointStatus::kOk;
  }
}

hal::JointCommand NaoPlant::hold_command(const std::array<double, kNaoJoints>& q_rad) const {
  hal::JointCommand c;
  c.joints = kNaoJoints;
  const NaoGains& g = sys_->config.gains;
  for (int j = 0; j < kNaoJoints; ++j)
    c.joint[j] = hal::MitCommand{q_rad[j], 0.0, g.kp_Nm_per_rad[j], g.kd_Nm_s_per_rad[j], 0.0};
  return c;
}

hal::JointCommand NaoPlant::limp_command() const {
  hal::JointCommand c = hold_command(sys_->sensors.q_rad);
  for (int j = 0; j < kNaoJoints; ++j) {
    c.joint[j].kp_Nm_per_rad = 0.0;
    c.joint[j].kd_Nm_s_per_rad = 0.0;
  }
  return c;
}

double NaoPlant::total_mass_kg() const { return sys_->matter.calcSystemMass(sys_->state); }
const NaoPlantConfig& NaoPlant::config() const { return sys_->config; }
const std::array<double, kNaoJoints>& NaoPlant::lower_limits_rad() const { return sys_->lower_rad; }
const std::array<double, kNaoJoints>& NaoPlant::upper_limits_rad() const { return sys_->upper_rad; }
const std::array<double, kNaoJoints>& NaoPlant::max_torque_Nm() const { return sys_->max_torque_Nm; }
const std::array<double, kNaoJoints>& NaoPlant::max_velocity_rad_s() const {
  return sys_->max_velocity_rad_s;
}
std::int64_t NaoPlant::rejected_commands() const { return sys_->rejected_commands; }
detail::NaoSystem& NaoPlant::system_internals() { return *sys_; }

NaoKeyPoints NaoPlant::key_points_in_torso(const std::array<double, kNaoJoints>& q_rad) const {
  const detail::NaoSystem& s = *sys_;
  State scratch = s.system.getDefaultState();
  for (int j = 0; j < kNaoJoints; ++j) {
    if (is_hand(j)) continue;
    s.matter.getMobilizedBody(s.joint_body[j]).setOneQ(scratch, 0, q_rad[j]);
  }
  s.matter.getMobilizedBody(s.right_hip_yaw_pitch).setOneQ(scratch, 0, q_rad[kLHipYawPitch]);
  static_cast<const MobilizedBody::Free&>(s.matter.getMobilizedBody(s.torso))
      .setQToFitTransform(scratch, Transform());
  s.system.realize(scratch, Stage::Position);
  auto put = [](std::array<double, 3>& a, const Vec3& v) {
    for (int i = 0; i < 3; ++i) a[i] = v[i];
  };
  NaoKeyPoints k;
  const Vec3 sole(0, 0, -detail::NaoSystem::kSoleBelowAnkle_m);
  put(k.left_sole_m, s.matter.getMobilizedBody(s.left_foot).findStationLocationInGround(scratch, sole));
  put(k.right_sole_m, s.matter.getMobilizedBody(s.right_foot).findStationLocationInGround(scratch, sole));
  // HandOffset (57.75, 0, −12.31) mm from WristYaw: the Hand joint origin in the tables.
  const auto& lh = s.data.joint("LHand").origin_m;
  const auto& rh = s.data.joint("RHand").origin_m;
  put(k.left_hand_m, s.matter.getMobilizedBody(s.left_wrist)
                         .findStationLocationInGround(scratch, Vec3(lh[0], lh[1], lh[2])));
  put(k.right_hand_m, s.matter.getMobilizedBody(s.right_wrist)
                          .findStationLocationInGround(scratch, Vec3(rh[0], rh[1], rh[2])));
  put(k.head_pitch_axis_m, s.matter.getMobilizedBody(s.head).getBodyOriginLocation(scratch));
  put(k.com_m, s.matter.calcSystemMassCenterLocationInGround(scratch));
  return k;
}

}  // namespace lsps::sim
