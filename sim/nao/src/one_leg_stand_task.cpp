#include "lsps/sim/one_leg_stand_task.hpp"

#include <algorithm>
#include <stdexcept>

namespace lsps::sim {

OneLegStandTask::OneLegStandTask(NaoSensorSource& source, const OneLegStandReward& reward, const NaoGains& gains,
                                 double standinit_head_m, double hold_mean_share)
    : source_(source), reward_(reward), gains_(gains), standinit_head_m_(standinit_head_m),
      hold_mean_share_(hold_mean_share) {
  if (!(hold_mean_share >= 0.0 && hold_mean_share <= 1.0))
    throw std::invalid_argument("OneLegStandTask: hold_mean_share must be in [0, 1]");
}

double OneLegStandTask::step_reward(int t, const hal::JointVector&, const hal::JointVector&) noexcept {
  const double head = source_.sensors().head_height_m;
  min_head_m_ = t == 0 ? head : std::min(min_head_m_, head);
  if (hold_mean_share_ > 0.0) {  // the window opens anew at every action's tick: the last one stays
    window_sum_ = reward_(source_.sensors());
    window_ticks_ = 1;
  }
  return 0.0;  // episodic task: everything is in the terminal reward (paper eq. 25)
}

double OneLegStandTask::terminal_reward(const hal::JointVector&) noexcept {
  const NaoSensors& s = source_.sensors();
  last_ = s;
  min_head_m_ = std::min(min_head_m_, s.head_height_m);
  const double at_end = reward_(s);
  if (!(hold_mean_share_ > 0.0) || window_ticks_ == 0) return at_end;
  // A non-finite R anywhere in the window makes this NaN: the episode is rejected and counted.
  return (1.0 - hold_mean_share_) * at_end + hold_mean_share_ * (window_sum_ / window_ticks_);
}

int OneLegStandTask::episode_metrics(double* out, int capacity) noexcept {
  if (capacity < kOneLegStandMetrics) return 0;
  const double head = last_.head_height_m;
  const double right_min = last_.right_foot_height_m;
  out[0] = head;
  out[1] = right_foot_clearance_m(last_);
  out[2] = left_foot_clearance_m(last_);
  out[3] = right_min;
  out[4] = min_head_m_;
  out[5] = head / standinit_head_m_;
  out[6] = (right_min >= 0.05 && head >= 0.95 * standinit_head_m_) ? 1.0 : 0.0;
  return kOneLegStandMetrics;
}

void OneLegStandTask::fill_command(const hal::JointVector& q_cmd_rad, hal::JointCommand& cmd) noexcept {
  cmd.joints = kNaoJoints;
  for (int j = 0; j < kNaoJoints; ++j) {
    const auto k = static_cast<std::size_t>(j);
    cmd.joint[k] = hal::MitCommand{q_cmd_rad(j), 0.0, gains_.kp_Nm_per_rad[k], gains_.kd_Nm_s_per_rad[k], 0.0};
  }
}

}  // namespace lsps::sim
