// The planar arm's circle tracking (paper Sec. V-A) as a learning task on the RT loop, and the arm
// as a kinematic plant behind a hal::JointBus (the joints are where they were commanded one tick
// earlier), so that a whole run — RT loop, learner thread, run folder — goes at full speed in
// lockstep with a virtual clock. The task works on any bus that serves the arm's joints (the
// drive emulator over SocketCAN, too).
#pragma once

#include "lsps/hal/control_task.hpp"
#include "lsps/hal/joint_bus.hpp"
#include "lsps/sim/circle_tracking.hpp"

namespace lsps::sim {

// r_t = exp(−D_t), D_t the end effector's distance to the target of step t; metric
// "sum_distance_m" = Σ_t D_t (the paper's Fig. 3 / 4 y-axis). Position commands with fixed gains.
class CircleTrackingTask final : public hal::ControlTask {
 public:
  CircleTrackingTask(int joints, int steps, double kp_Nm_per_rad = 0.0, double kd_Nm_s_per_rad = 0.0);
  double step_reward(int t, const hal::JointVector& q_cmd_rad, const hal::JointVector& q_meas_rad) noexcept override;
  double terminal_reward(const hal::JointVector&) noexcept override { return 0.0; }
  int episode_metrics(double* out, int capacity) noexcept override;
  void fill_command(const hal::JointVector& q_cmd_rad, hal::JointCommand& cmd) noexcept override;
  const CircleTracking& tracking() const noexcept { return tracking_; }

 private:
  CircleTracking tracking_;
  double kp_Nm_per_rad_, kd_Nm_s_per_rad_;
  double sum_distance_m_ = 0.0;
};

// The kinematic arm: write() stores the targets, read() reports them as the measured positions
// (the reply to the last write; before the first write, the zero posture).
class KinematicBus final : public hal::JointBus {
 public:
  explicit KinematicBus(int joints);
  int joints() const noexcept override { return joints_; }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override;
  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override;

 private:
  int joints_;
  hal::JointState state_{};
};

}  // namespace lsps::sim
