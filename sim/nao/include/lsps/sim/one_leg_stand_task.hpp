// The NAO's one-leg stand (paper Sec. V-C, eq. 25) as a learning task on the RT loop: the reward
// at the episode's end from the task sensors (head height, sole clearances), the servo gains in
// every command, the plant reset at each episode's start. The sensors come from a NaoSensorSource:
// sim::PlantBus (the Simbody plant in-process) or the drive emulator's sensor frames over CAN
// (sim/drive_emulator's NaoCanBus), so the same task runs on both backends.
#pragma once

#include "lsps/hal/control_task.hpp"
#include "lsps/sim/nao_plant.hpp"
#include "lsps/sim/one_leg_stand.hpp"

namespace lsps::sim {

// What the task needs from the plant beyond the joint bus. RT-safe (noexcept, no allocation).
class NaoSensorSource {
 public:
  virtual ~NaoSensorSource() = default;
  virtual void refresh() noexcept {}  // once per tick, after the bus read
  virtual const NaoSensors& sensors() const noexcept = 0;
  virtual void request_reset() noexcept = 0;  // the plant returns to StandInit before the next command
};

// Metric names, in the order OneLegStandTask::episode_metrics writes them.
inline constexpr int kOneLegStandMetrics = 7;
inline constexpr const char* kOneLegStandMetricNames[kOneLegStandMetrics] = {
    "head_height_m", "right_foot_m", "left_foot_m", "right_foot_min_m", "min_head_height_m", "head_fraction", hal::kSuccessMetric};

class OneLegStandTask final : public hal::ControlTask {
 public:
  // `source` must outlive the task; `standinit_head_m`: the settled StandInit head height (the
  // head_fraction metric's denominator); `hold_mean_share` κ in [0, 1] (else std::invalid_argument):
  // the terminal reward is (1 − κ)·R(the last tick) + κ·(the mean of R over the ticks from the
  // last action's to the last), R = `reward` of that tick's sensors. With a hold after the actions
  // (rt::ExecutorModel::hold_steps) that mean is eq. 25 averaged over the hold: a posture the
  // robot tips out of late in the hold keeps the share of the reward it held, where R at the
  // hold's end alone scores it as a fall from the start. κ = 0: R at the last tick alone.
  OneLegStandTask(NaoSensorSource& source, const OneLegStandReward& reward, const NaoGains& gains,
                  double standinit_head_m, double hold_mean_share = 0.0);
  void observe(const hal::JointState&) noexcept override {
    source_.refresh();
    if (hold_mean_share_ > 0.0) {
      window_sum_ += reward_(source_.sensors());
      ++window_ticks_;
    }
  }
  double step_reward(int t, const hal::JointVector&, const hal::JointVector&) noexcept override;
  double terminal_reward(const hal::JointVector&) noexcept override;
  // head_height_m, right/left foot clearance, lowest right-sole corner, the episode's lowest head,
  // head / StandInit head, success (right_foot_min_m ≥ 5 cm and head_fraction ≥ 0.95).
  int episode_metrics(double* out, int capacity) noexcept override;
  void fill_command(const hal::JointVector& q_cmd_rad, hal::JointCommand& cmd) noexcept override;
  void episode_started() noexcept override { source_.request_reset(); }

 private:
  NaoSensorSource& source_;
  OneLegStandReward reward_;
  NaoGains gains_;
  double standinit_head_m_;
  double hold_mean_share_;
  double min_head_m_ = 0.0;
  NaoSensors last_{};
  // R summed over the ticks since the last step_reward (the executor asks for none during the
  // hold), that tick's included: after the actions, the window the terminal reward averages.
  double window_sum_ = 0.0;
  int window_ticks_ = 0;
};

}  // namespace lsps::sim
