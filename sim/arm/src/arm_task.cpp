#include "lsps/sim/arm_task.hpp"

#include <time.h>

namespace lsps::sim {

CircleTrackingTask::CircleTrackingTask(int joints, int steps, double kp_Nm_per_rad, double kd_Nm_s_per_rad)
    : tracking_(PlanarArm(joints), CircleSettings{0.4, 0.3, 0.2, steps}),
      kp_Nm_per_rad_(kp_Nm_per_rad),
      kd_Nm_s_per_rad_(kd_Nm_s_per_rad) {}

double CircleTrackingTask::step_reward(int t, const hal::JointVector&, const hal::JointVector& q_meas_rad) noexcept {
  if (t == 0) sum_distance_m_ = 0.0;
  const Eigen::Vector2d d = tracking_.arm().end_effector_m(q_meas_rad) - tracking_.target_m(t);
  const double distance_m = d.norm();
  sum_distance_m_ += distance_m;
  return CircleTracking::reward(distance_m);
}

int CircleTrackingTask::episode_metrics(double* out, int capacity) noexcept {
  if (capacity < 1) return 0;
  out[0] = sum_distance_m_;
  return 1;
}

void CircleTrackingTask::fill_command(const hal::JointVector& q_cmd_rad, hal::JointCommand& cmd) noexcept {
  ControlTask::fill_command(q_cmd_rad, cmd);
  for (int j = 0; j < cmd.joints; ++j) {
    hal::MitCommand& m = cmd.joint[static_cast<std::size_t>(j)];
    m.kp_Nm_per_rad = kp_Nm_per_rad_;
    m.kd_Nm_s_per_rad = kd_Nm_s_per_rad_;
  }
}

KinematicBus::KinematicBus(int joints) : joints_(joints) {
  state_.joints = joints;
  for (int j = 0; j < joints; ++j) state_.status[static_cast<std::size_t>(j)] = hal::JointStatus::kOk;
}

hal::BusStatus KinematicBus::write(const hal::JointCommand& cmd) noexcept {
  if (cmd.joints != joints_) return hal::BusStatus::kError;
  for (int j = 0; j < joints_; ++j) {
    const auto k = static_cast<std::size_t>(j);
    state_.velocity_rad_s[k] = cmd.joint[k].position_rad - state_.position_rad[k];
    state_.position_rad[k] = cmd.joint[k].position_rad;
  }
  return hal::BusStatus::kOk;
}

hal::BusStatus KinematicBus::read(hal::JointState& state, std::int64_t) noexcept {
  timespec ts;
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  state_.stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  state = state_;
  return hal::BusStatus::kOk;
}

}  // namespace lsps::sim
