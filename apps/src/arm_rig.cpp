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
#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/mit_codec.hpp"
#include "lsps/hal/can/socketcan_bus.hpp"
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
namespace {
// The CAN side of a run: one raw socket and the MIT codec, owned by the rig (the bus refers to them).
struct CanParts {
  hal::can::RawCanSocket socket;
  hal::can::MitCodec codec;
};

// SocketCanBus counts as a cycle's answer only replies to frames sent in that cycle, so a read()
// without a write() before it (the silent-bus check at start, then the RT loop's first tick) would
// wait for its deadline and count every joint stale. Such a read sends the enable frame first
// (drives answer it with their state): it is the liveness probe, and it enables the drives right
// before the first command, so a drive-side command watchdog (100 ms on lsps-drive-emu and the
// mini-cheetah firmware) cannot disable them in the gap between the rig's set-up and the RT
// thread's start (seconds in a slow VM). After that the RT loop alternates write/read.
class EnablingCanBus final : public hal::JointBus {
 public:
  int joints() const noexcept override { return bus.joints(); }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override {
    written_ = true;
    return bus.write(cmd);
  }
  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override {
    if (!written_) {
      bus.send_special(hal::can::SpecialCommand::kEnable, -1);
      ++enable_probes;
    }
    written_ = false;
    return bus.read(state, deadline_ns);
  }
  hal::can::SocketCanBus bus;
  std::uint64_t enable_probes = 0;

 private:
  bool written_ = false;
};
}  // namespace

// arm-ik over SocketCAN: the drives (lsps-drive-emu's plant, or real ones) are the arm's joints,
// node ids first_node_id … first_node_id + d − 1 on one interface; the reward is the planar arm's
// forward kinematics of the measured joint angles. The arm returns to its start posture at the
// velocity limit between episodes, as a real robot would (no plant reset).
TaskRig make_arm_can_rig(const Settings& s) {
  TaskRig rig;
  const int d = s.arm.joints, t = s.arm.steps;
  auto parts = std::make_shared<CanParts>();
  if (!parts->socket.open(s.can.interface.c_str()))
    throw std::runtime_error("cannot open CAN interface " + s.can.interface +
                             " (does it exist and is it up? e.g. ip link add dev vcan0 type vcan && ip link set up vcan0)");
  hal::can::MitCodecConfig cc;
  cc.joints = d;
  for (int j = 0; j < d; ++j) {
    auto& jc = cc.joint[static_cast<std::size_t>(j)];
    jc.address.interface = 0;
    jc.address.node_id = static_cast<std::uint8_t>(s.can.first_node_id + j);
    jc.address.reply_can_id = 0;
  }
  if (const char* err = parts->codec.configure(cc)) throw SettingsError(std::string("CAN joint map: ") + err);
  auto bus = std::make_unique<EnablingCanBus>();
  hal::can::SocketCanBusConfig bc;
  bc.interfaces = 1;
  hal::can::FrameTransport* transports[1] = {&parts->socket};
  if (const char* err = bus->bus.init(bc, parts->codec, transports))
    throw std::runtime_error(std::string("SocketCAN bus: ") + err);
  rig.model = base_executor_model(s);
  rig.model->action_mode = rt::ActionMode::kAbsolute;
  rig.model->reset_mode = rt::ResetMode::kRampToStart;
  rig.model->velocity_max_rad_s.setConstant(s.can.velocity_max_rad_s);
  rig.shape = task_shape(s);
  auto task = std::make_unique<ArmTask>(d, t);
  task->set_gains(s.can.kp, s.can.kd);
  rig.task = std::move(task);
  // The bus's counters for summary.json (read after the RT thread stopped): the HIL test checks
  // from them that every command was answered and nothing was dropped, late or stale.
  const EnablingCanBus* probe = bus.get();
  rig.bus_counters = [probe] {
    const hal::can::BusCounters& c = probe->bus.counters();
    return std::vector<std::pair<std::string, std::uint64_t>>{
        {"cycles", c.cycles},
        {"enable_probes", probe->enable_probes},
        {"frames_sent", c.frames_sent},
        {"frames_received", c.frames_received},
        {"replies", c.replies},
        {"duplicate_replies", c.duplicate_replies},
        {"late_replies", c.late_replies},
        {"send_would_block", c.send_would_block},
        {"send_no_buffer", c.send_no_buffer},
        {"send_dropped", c.send_dropped},
        {"send_superseded", c.send_superseded},
        {"send_errors", c.send_errors},
        {"receive_errors", c.receive_errors},
        {"rejected_commands", c.rejected_commands},
        {"malformed", c.malformed()},
        {"stale_joint_cycles", c.stale_joint_cycles},
        {"faults_raised", c.faults_raised},
        {"partial_cycles", c.partial_cycles},
        {"timeout_cycles", c.timeout_cycles},
        {"kernel_drops", probe->bus.kernel_drops(0)},
    };
  };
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
