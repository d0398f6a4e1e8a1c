// Task arm-ik: the paper's circle tracking with the planar arm of sim/arm, as a kinematic plant
// behind a trivial in-process JointBus (the joints are where they were commanded one tick earlier),
// so the whole RT loop + learner thread path runs at full speed in lockstep with a virtual clock.
#include <cmath>

#include "lsps/apps/rig.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/circle_tracking.hpp"

namespace lsps::apps {
namespace {

// The kinematic plant: write() stores the targets, read() reports them as the measured positions.
class KinematicBus final : public hal::JointBus {
 public:
  explicit KinematicBus(int joints) : joints_(joints) { state_.joints = joints; }
  int joints() const noexcept override { return joints_; }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override {
    if (cmd.joints != joints_) return hal::BusStatus::kError;
    for (int j = 0; j < joints_; ++j) {
      const auto k = static_cast<std::size_t>(j);
      state_.velocity_rad_s[k] = (cmd.position_rad[k] - state_.position_rad[k]);
      state_.position_rad[k] = cmd.position_rad[k];
    }
    return hal::BusStatus::kOk;
  }
  hal::BusStatus read(hal::JointState& state, std::int64_t) noexcept override {
    state_.stamp_ns = hal::monotonic_ns();
    for (int j = 0; j < joints_; ++j) state_.status[static_cast<std::size_t>(j)] = hal::JointStatus::kOk;
    state = state_;
    return hal::BusStatus::kOk;
  }

 private:
  int joints_;
  hal::JointState state_{};
};

class ArmTask final : public RtTask {
 public:
  ArmTask(int joints, int steps) : tracking_(sim::PlanarArm(joints), sim::CircleSettings{0.4, 0.3, 0.2, steps}) {}
  double step_reward(int t, const JointVector&, const JointVector& q_meas_rad) noexcept override {
    if (t == 0) sum_distance_m_ = 0.0;
    const Eigen::Vector2d d = tracking_.arm().end_effector_m(q_meas_rad) - tracking_.target_m(t);
    const double distance_m = d.norm();
    sum_distance_m_ += distance_m;
    return sim::CircleTracking::reward(distance_m);
  }
  double terminal_reward(const JointVector&) noexcept override { return 0.0; }
  int episode_metrics(double* out, int capacity) noexcept override {
    if (capacity < 1) return 0;
    out[0] = sum_distance_m_;
    return 1;
  }

 private:
  sim::CircleTracking tracking_;
  double sum_distance_m_ = 0.0;
};

}  // namespace

TaskRig make_arm_rig(const Settings& s) {
  if (s.run.backend != "sim")
    throw SettingsError("task arm-ik runs on the in-process kinematic plant only (run.backend = \"sim\")");
  TaskRig rig;
  const int d = s.arm.joints, t = s.arm.steps;
  rig.model = base_executor_model(s);
  rig.model->action_mode = rt::ActionMode::kAbsolute;  // a_t are the joint angles (paper Sec. V-A)
  rig.model->reset_mode = rt::ResetMode::kJumpToStart;
  rig.shape = task_shape(s);
  rig.bus = std::make_unique<KinematicBus>(d);
  rig.task = std::make_unique<ArmTask>(d, t);
  rig.metric_names = {"sum_distance_m"};
  rig.primary_metric = "sum_distance_m";
  rig.lockstep = true;
  return rig;
}

}  // namespace lsps::apps
