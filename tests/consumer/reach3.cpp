// A control stack that brings its own robot and its own task to lsps (the README's "Linking lsps
// into a control stack"): a 3-joint planar arm behind the stack's own hal::JointBus (each joint a
// first-order servo: it closes 60 % of the gap to its command per 10 ms period), a reaching task
// lsps does not ship (r_t = −|x_ee(t) − x_goal|² on the second half of the episode), PePPcEr as the
// learner. Trained twice through the installed lsps::run API:
//   1. run::train — lsps runs the RT thread and the learner thread;
//   2. run::Run step-wise — the stack's own RT thread calls rt_step() once per period and does the
//      bus I/O itself, its own non-RT thread calls learner_poll().
// Each must learn: the mean policy's return improves by at least a factor 5 (it starts at
// the stretched arm, 0.86 m from the goal), and the RT thread allocates nothing (0 heap allocations
// counted by the allocation probe in run 1; the probe armed around the stack's RT loop in run 2).
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <thread>
#include <unistd.h>

#include <lsps/alloc_probe.hpp>
#include <lsps/hal/control_task.hpp>
#include <lsps/hal/joint_bus.hpp>
#include <lsps/learner/peppcer.hpp>
#include <lsps/run/run.hpp>

namespace hal = lsps::hal;
namespace run = lsps::run;

namespace {

constexpr int kJoints = 3, kFeatures = 6, kLatent = 2, kSteps = 40;
constexpr double kPeriod_s = 0.01;
constexpr double kFactor = 5.0;  // the mean policy's return must grow at least this much

// The stack's robot: three servos that follow their commands with a first-order lag.
class LaggingServoBus final : public hal::JointBus {
 public:
  LaggingServoBus() {
    state_.joints = kJoints;
    for (int j = 0; j < kJoints; ++j) state_.status[static_cast<std::size_t>(j)] = hal::JointStatus::kOk;
  }
  int joints() const noexcept override { return kJoints; }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override {
    for (int j = 0; j < kJoints; ++j) {
      const auto k = static_cast<std::size_t>(j);
      const double dq = 0.6 * (cmd.joint[k].position_rad - state_.position_rad[k]);
      state_.velocity_rad_s[k] = dq / kPeriod_s;
      state_.position_rad[k] += dq;
    }
    return hal::BusStatus::kOk;
  }
  hal::BusStatus read(hal::JointState& state, std::int64_t) noexcept override {
    state = state_;
    return hal::BusStatus::kOk;
  }
  // A simulated robot resets itself at each episode start (ResetMode::kJumpToStart): without it the
  // start state depends on how many ticks the executor held before (the learner's timing), and the
  // two runs below part in the 12th digit.
  void set_start_rad(int j, double q) noexcept { start_rad_[static_cast<std::size_t>(j)] = q; }
  void reset() noexcept {
    for (std::size_t k = 0; k < kJoints; ++k) {
      state_.position_rad[k] = start_rad_[k];
      state_.velocity_rad_s[k] = 0.0;
    }
  }

 private:
  hal::JointState state_{};
  double start_rad_[kJoints] = {};
};

// The stack's task: reach a point with the end effector of a 3-link planar arm (links 0.3 m each).
class ReachTask final : public hal::ControlTask {
 public:
  explicit ReachTask(LaggingServoBus& robot) : robot_(robot) {}
  void episode_started() noexcept override { robot_.reset(); }
  double step_reward(int t, const hal::JointVector&, const hal::JointVector& q) noexcept override {
    double x = 0.0, y = 0.0, angle = 0.0;
    for (int j = 0; j < kJoints; ++j) {
      angle += q(j);
      x += 0.3 * std::cos(angle);
      y += 0.3 * std::sin(angle);
    }
    const double d = std::hypot(x - 0.2, y - 0.5);
    if (t == kSteps - 1) final_distance_m_ = d;
    // Positive rewards (the EM weights rollouts by them), rising as the hand nears the goal.
    return t >= kSteps / 2 ? std::exp(-4.0 * d) : 0.0;
  }
  double terminal_reward(const hal::JointVector&) noexcept override { return 0.0; }
  int episode_metrics(double* out, int capacity) noexcept override {
    if (capacity < 1) return 0;
    out[0] = final_distance_m_;
    return 1;
  }

 private:
  LaggingServoBus& robot_;
  double final_distance_m_ = 0.0;
};

run::Rig make_rig() {
  run::Rig rig;
  rig.model = run::make_executor_model(kJoints, kFeatures, kLatent, kSteps, 0.0, kPeriod_s);
  rig.model->action_mode = lsps::rt::ActionMode::kAbsolute;
  rig.model->reset_mode = lsps::rt::ResetMode::kJumpToStart;
  rig.shape = run::task_shape_of(*rig.model, "reach3");
  auto robot = std::make_shared<LaggingServoBus>();
  for (int j = 0; j < kJoints; ++j) robot->set_start_rad(j, rig.model->start_posture_rad(j));
  rig.task = std::make_shared<ReachTask>(*robot);
  rig.bus = robot;
  rig.metric_names = {"final_distance_m"};
  rig.primary_metric = "final_distance_m";
  rig.lockstep = true;
  return rig;
}

std::unique_ptr<lsps::learner::Learner> make_learner(const run::Rig& rig) {
  lsps::learner::PeppcerOptions o;
  o.common.rollouts_per_update = 20;
  o.common.variance_floor = 1e-6;
  o.noise = lsps::learner::NoiseModel::kDiagonal;
  auto init = lsps::learner::random_initial_policy(rig.shape.initial_mean, kLatent, 0.2, 0.3, 7);
  return std::make_unique<lsps::learner::Peppcer>(rig.shape.features_pt, std::move(init), o);
}

run::RunOptions options(const std::filesystem::path& dir) {
  run::RunOptions o;
  o.folder = dir;
  o.iterations = 40;
  o.seed = 3;
  o.task_name = "reach3";
  o.algorithm_name = "peppcer-diag";
  o.backend_name = "lagging-servos";
  o.loop.steady_clock = false;  // lockstep with the bus: as fast as it answers
  o.loop.control_rate_hz = 1.0 / kPeriod_s;
  o.quiet = true;
  o.plot = false;
  return o;
}

bool learned(const char* what, const run::RunSummary& s) {
  const double first = s.first_eval_return, last = s.final_eval_return;
  const bool improved = std::isfinite(first) && std::isfinite(last) && first > 0.0 && last >= kFactor * first;
  std::printf("%s: mean-policy return %.5f -> %.5f (x%.1f, needs x%.1f), %llu episodes, RT heap allocations %llu\n",
              what, first, last, last / first, kFactor, static_cast<unsigned long long>(s.counters.episodes),
              static_cast<unsigned long long>(s.rt.rt_heap_allocations));
  return s.finished && improved && s.rt.rt_heap_allocations == 0;
}

}  // namespace

int main() {
  const std::filesystem::path base =
      std::filesystem::temp_directory_path() / ("lsps_consumer_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);

  // 1. lsps's own threads.
  run::Rig rig = make_rig();
  const run::RunSummary a = run::train(rig, make_learner(rig), options(base / "threads"));
  if (!learned("run::train", a)) return 1;

  // 2. The stack's own threads: its RT loop does the bus I/O and calls rt_step() once per period.
  run::Rig rig2 = make_rig();
  run::Run r(rig2, make_learner(rig2), options(base / "stepwise"));
  auto state = std::make_unique<hal::JointState>();
  auto command = std::make_unique<hal::JointCommand>();
  rig2.bus->read(*state, 0);
  r.start(*state);
  std::atomic<bool> stop{false};
  std::uint64_t rt_allocations = 0;
  std::thread stack_rt([&] {
    lsps::alloc_probe::arm_this_thread();
    while (!stop.load(std::memory_order_acquire)) {  // the stack's control callback, period after period
      const hal::BusStatus st = rig2.bus->read(*state, 0);
      r.rt_step(*state, st, *command);
      rig2.bus->write(*command);
    }
    lsps::alloc_probe::disarm_this_thread();
    rt_allocations = lsps::alloc_probe::this_thread_count();
  });
  while (!r.done())  // the stack's own non-RT thread
    if (!r.learner_poll()) std::this_thread::sleep_for(std::chrono::microseconds(50));
  stop.store(true, std::memory_order_release);
  stack_rt.join();
  run::RunSummary b = r.finish();
  b.rt.rt_heap_allocations = rt_allocations;
  if (!learned("run::Run step-wise", b)) return 2;
  // One implementation: the step-wise run in the stack's threads is the same run, bit for bit.
  if (b.final_eval_return != a.final_eval_return) {
    std::printf("the step-wise run ended at %.17g, run::train at %.17g\n", b.final_eval_return, a.final_eval_return);
    return 3;
  }
  std::filesystem::remove_all(base);
  return 0;
}
