// Task arm-ik: the paper's circle tracking with the planar arm of sim/arm, as a kinematic plant
// behind a trivial in-process JointBus (the joints are where they were commanded one tick earlier),
// so the whole RT loop + learner thread path runs at full speed in lockstep with a virtual clock.
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "lsps/apps/rig.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/circle_tracking.hpp"
#ifdef LSPS_APPS_HAVE_HAL
#include "can_rig_parts.hpp"
#endif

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
  void set_gains(double kp, double kd) {
    kp_ = kp;
    kd_ = kd;
  }
  void fill_command(const JointVector& q_cmd_rad, hal::JointCommand& cmd) noexcept override {
    RtTask::fill_command(q_cmd_rad, cmd);
    for (int j = 0; j < cmd.joints; ++j) {
      cmd.kp_Nm_per_rad[static_cast<std::size_t>(j)] = kp_;
      cmd.kd_Nm_s_per_rad[static_cast<std::size_t>(j)] = kd_;
    }
  }

 private:
  double kp_ = 0.0, kd_ = 0.0;
  sim::CircleTracking tracking_;
  double sum_distance_m_ = 0.0;
};

}  // namespace

#ifdef LSPS_APPS_HAVE_HAL

// arm-ik over SocketCAN: the drives (lsps-drive-emu's plant, or real ones) are the arm's joints,
// node ids first_node_id … first_node_id + d − 1 on one interface; the reward is the planar arm's
// forward kinematics of the measured joint angles. The arm returns to its start posture at the
// velocity limit between episodes, as a real robot would (no plant reset).
TaskRig make_arm_can_rig(const Settings& s) {
  TaskRig rig;
  const int d = s.arm.joints, t = s.arm.steps;
  auto parts = std::make_shared<CanParts>();
  // A bad joint map is a settings error (node ids past 255), an absent interface a backend one.
  if (s.can.first_node_id + d - 1 > 255)
    throw SettingsError("CAN joint map: node ids can.first_node_id .. + arm.joints - 1 must be <= 255");
  auto bus = open_can_joints(s.can.interface, s.can.first_node_id, d, *parts);
  rig.model = base_executor_model(s);
  rig.model->action_mode = rt::ActionMode::kAbsolute;
  rig.model->reset_mode = rt::ResetMode::kRampToStart;
  rig.model->velocity_max_rad_s.setConstant(s.can.velocity_max_rad_s);
  rig.shape = task_shape(s);
  auto task = std::make_unique<ArmTask>(d, t);
  task->set_gains(s.can.kp, s.can.kd);
  rig.task = std::move(task);
  const EnablingCanBus* probe = bus.get();
  rig.bus_counters = [probe] { return can_bus_counters(*probe); };
  rig.bus = std::move(bus);
  rig.metric_names = {"sum_distance_m"};
  rig.primary_metric = "sum_distance_m";
  rig.lockstep = s.rt.clock != "steady";
  rig.keepalive = parts;
  return rig;
}
#endif

TaskRig make_arm_rig(const Settings& s) {
#ifdef LSPS_APPS_HAVE_HAL
  if (s.run.backend == "can") return make_arm_can_rig(s);
#endif
  if (s.run.backend != "sim")
    throw SettingsError("task arm-ik: backend " + s.run.backend + " is not available in this build");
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
