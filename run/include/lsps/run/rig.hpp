// A rig is what one learning run drives: a robot (a hal::JointBus: real drives, SocketCAN, or a
// simulated plant) and a task (hal::ControlTask: the per-tick reward, metrics and command gains),
// with the executor's model (sizes, features, limits, start posture) and the learner's view of the
// task. A user's own robot and skill plug in exactly as ours (sim/) do: fill this in, hand it to
// run::train() or run::Run.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lsps/hal/control_task.hpp"
#include "lsps/hal/joint_bus.hpp"
#include "lsps/learner/task_shape.hpp"
#include "lsps/rt/executor_model.hpp"

namespace lsps::run {

using Cap = hal::RunCapacity;
using ExecutorModel = rt::ExecutorModel<Cap>;

struct Rig {
  std::unique_ptr<ExecutorModel> model;  // the executor's constants
  std::shared_ptr<hal::JointBus> bus;    // null for a step-wise run whose host does the bus I/O
  std::shared_ptr<hal::ControlTask> task;
  learner::TaskShape shape;              // sizes, Φ (must be the model's features) and the initial M
  std::vector<std::string> metric_names;  // the task's episode metrics, at most hal::kMaxMetrics
  std::string primary_metric;             // drawn in the curve's lower plot ("" = none)
  // The bus is a simulated plant that answers each command at once: the RT loop may run on a
  // virtual clock in lockstep with it.
  bool lockstep = false;
  // Optional: a PNG filmstrip of one episode executing Θ (sim backends with a renderer).
  std::function<void(const Eigen::MatrixXd& theta, const std::string& png)> filmstrip;
  // Optional: the bus's own counters for summary.json's "bus" section (read after the RT thread
  // stopped).
  std::function<std::vector<std::pair<std::string, std::uint64_t>>()> bus_counters;
  // Objects the bus and task refer to (plants, sockets, threads): destroyed after them.
  std::shared_ptr<void> keepalive;

  Rig() = default;
  Rig(Rig&&) = default;
  Rig& operator=(Rig&&) = default;
  ~Rig();
};

// The executor's model for a task: sizes, normalised Gaussian features over `steps`, the control
// period; the caller sets limits, the action mode and the start posture. Throws
// std::invalid_argument when the sizes do not fit the capacity.
std::unique_ptr<ExecutorModel> make_executor_model(int joints, int features, int latent, int steps,
                                                   double feature_width, double period_s);

// The learner's view of a model: sizes and Φ from the model, M = 0 (override initial_mean after).
learner::TaskShape task_shape_of(const ExecutorModel& model, const std::string& task_name);

// Checks a rig before a run: sizes agree, the metric names fit. Throws std::invalid_argument.
void validate_rig(const Rig& rig);

}  // namespace lsps::run
