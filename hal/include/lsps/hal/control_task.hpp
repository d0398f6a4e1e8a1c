// What a task is to the RT loop: the per-tick reward of a learning run, its end-of-episode metrics
// and the gains of the joint command. A user's own task (their robot, their skill) implements this;
// ours live in sim/ (the planar arm's circle tracking, the NAO's one-leg stand).
//
// RT rules: every member is called on the RT thread, once per tick at most, and must be noexcept,
// allocation-free, lock-free and bounded in time (hal::ControlStep calls them; the run's allocation
// probe counts any heap use in that thread).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lsps/hal/joint_bus.hpp"
#include "lsps/rt/capacity.hpp"
#include "lsps/rt/spsc_queue.hpp"

namespace lsps::hal {

// The capacity of every executor a run drives (32 joints, 32 features, 12 latent, 512 steps).
using RunCapacity = rt::DefaultCapacity;
static_assert(kMaxJoints == RunCapacity::kMaxJoints,
              "a JointState / JointCommand must hold every joint the executor can command");
using JointVector = RunCapacity::JointVector;

// Task metrics per episode (e.g. the NAO's foot clearance): at most this many.
inline constexpr int kMaxMetrics = 8;
// A task that can tell a successful episode reports a metric of this name (1 = success, 0 = not);
// the run summary's time to skill is the first evaluation of the mean policy where it is set.
inline constexpr const char* kSuccessMetric = "success";

class ControlTask {
 public:
  virtual ~ControlTask() = default;
  // The bus state of this tick, before the executor runs (sensor snapshots for the reward).
  virtual void observe(const JointState& /*state*/) noexcept {}
  // r_t for the action of step t, observed one tick later (rt::Executor's reward functor).
  virtual double step_reward(int t, const JointVector& q_cmd_rad, const JointVector& q_meas_rad) noexcept = 0;
  virtual double terminal_reward(const JointVector& q_meas_rad) noexcept = 0;
  // Metrics of the episode that just ended, in the order of the task's metric names; returns the
  // count written (at most `capacity`).
  virtual int episode_metrics(double* /*out*/, int /*capacity*/) noexcept { return 0; }
  // The joint command for the executor's targets: positions plus the task's gains (default: the
  // positions, zero velocity, gains and feed-forward torque, i.e. a pure position command).
  virtual void fill_command(const JointVector& q_cmd_rad, JointCommand& cmd) noexcept {
    cmd.joints = static_cast<int>(q_cmd_rad.size());
    for (int j = 0; j < cmd.joints; ++j) cmd.joint[static_cast<std::size_t>(j)] = MitCommand{q_cmd_rad(j)};
  }
  // The executor began an episode (rt::TickStatus::kEpisodeStarted): this tick's command is its
  // first action. A simulated plant resets to its start state here, so every episode starts from
  // the same state however long the executor held before.
  virtual void episode_started() noexcept {}
  // The executor closed an episode (completed; an aborted one is not closed by the task).
  virtual void episode_finished() noexcept {}
};

// The metrics of one finished episode, RT thread → learner thread.
struct EpisodeMetrics {
  std::uint64_t episode_id = 0;
  int count = 0;
  double values[kMaxMetrics]{};
};
using MetricsChannel = rt::SpscQueue<EpisodeMetrics, 64>;

}  // namespace lsps::hal
