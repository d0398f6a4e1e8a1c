// A rig is what one run drives: a task (reward, metrics, command gains) and a backend (a hal::JointBus:
// a simulated plant or SocketCAN), with the executor's model and the learner's view of the task.
// RtTask is everything the RT thread calls per tick: noexcept, no allocation, bounded time.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lsps/apps/learner_factory.hpp"
#include "lsps/apps/logged_episode.hpp"
#include "lsps/apps/settings.hpp"
#include "lsps/hal/joint_bus.hpp"
#include "lsps/rt/executor_model.hpp"

namespace lsps::apps {

using JointVector = Cap::JointVector;

class RtTask {
 public:
  virtual ~RtTask() = default;
  // The bus state of this tick, before the executor runs (sensor snapshots for the reward).
  virtual void observe(const hal::JointState& /*state*/) noexcept {}
  // r_t for the action of step t, observed one tick later (rt::Executor's reward functor).
  virtual double step_reward(int t, const JointVector& q_cmd_rad, const JointVector& q_meas_rad) noexcept = 0;
  virtual double terminal_reward(const JointVector& q_meas_rad) noexcept = 0;
  // Metrics of the episode that just ended (names: TaskRig::metric_names); returns the count written.
  virtual int episode_metrics(double* /*out*/, int /*capacity*/) noexcept { return 0; }
  // The joint command for the executor's targets (positions plus the task's gains).
  virtual void fill_command(const JointVector& q_cmd_rad, hal::JointCommand& cmd) noexcept {
    cmd.joints = static_cast<int>(q_cmd_rad.size());
    for (int j = 0; j < cmd.joints; ++j) {
      cmd.position_rad[static_cast<std::size_t>(j)] = q_cmd_rad(j);
      cmd.velocity_rad_s[static_cast<std::size_t>(j)] = 0.0;
      cmd.torque_ff_Nm[static_cast<std::size_t>(j)] = 0.0;
    }
  }
  // The executor began an episode: this tick's command is its first action (a simulated plant
  // resets to its start state before it executes it, so every episode starts from the same state
  // however long the executor held before).
  virtual void episode_started() noexcept {}
  // The executor closed an episode.
  virtual void episode_finished() noexcept {}
};

inline constexpr int kMaxMetrics = 8;

struct TaskRig {
  TaskShape shape;
  std::unique_ptr<rt::ExecutorModel<Cap>> model;
  std::unique_ptr<hal::JointBus> bus;
  std::unique_ptr<RtTask> task;
  std::vector<std::string> metric_names;  // at most kMaxMetrics
  std::string primary_metric;             // shown in the curve's lower plot ("" = none)
  bool lockstep = true;  // the bus is a simulated plant that answers each command (virtual clock)
  // Optional: a PNG filmstrip of one episode executing Θ (sim backends with a renderer).
  std::function<void(const Eigen::MatrixXd& theta, const std::string& png)> filmstrip;
  // Optional: the bus's own counters (SocketCAN: frames, replies, drops), read once after the RT
  // thread stopped, for summary.json's "bus" section.
  std::function<std::vector<std::pair<std::string, std::uint64_t>>()> bus_counters;
  // Objects the bus and task refer to (plants, threads); destroyed after them.
  std::shared_ptr<void> keepalive;
  ~TaskRig();
  TaskRig() = default;
  TaskRig(TaskRig&&) = default;
  TaskRig& operator=(TaskRig&&) = default;
};

using RigFactory = std::function<TaskRig(const Settings&)>;

// The rig the settings name (task × backend). Throws with a clear message when the combination is
// not available in this build.
TaskRig make_rig(const Settings& s);

// The learner's view of the task the settings name (sizes, features, initial mean), without
// starting any backend: the rigs build theirs with it, and `lsps update` needs nothing more.
TaskShape task_shape(const Settings& s);
// The executor's model for the settings (sizes, features, period, action mode); the rigs refine
// limits and the start posture.
std::unique_ptr<rt::ExecutorModel<Cap>> base_executor_model(const Settings& s);
int task_joints(const Settings& s);
int task_steps(const Settings& s);
int policy_latent(const Settings& s);  // N for PePPcEr, 0 for the others

// The planar arm as a kinematic plant behind an in-process JointBus (task arm-ik).
TaskRig make_arm_rig(const Settings& s);

}  // namespace lsps::apps
