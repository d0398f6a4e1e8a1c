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
  // head_fraction metric's denominator).
  OneLegStandTask(NaoSensorSource& source, const OneLegStandReward& reward, const NaoGains& gains,
                  double standinit_head_m);
  void observe(const hal::JointState&) noexcept override { source_.refresh(); }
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
  double min_head_m_ = 0.0;
  NaoSensors last_{};
};

}  // namespace lsps::sim
