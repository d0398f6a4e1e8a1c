// Task arm-ik: the paper's circle tracking (sim::CircleTrackingTask) on the kinematic arm
// (sim::KinematicBus, lockstep with a virtual clock) or on drives over SocketCAN.
#include <memory>

#include "lsps/apps/rig.hpp"
#include "lsps/sim/arm_task.hpp"
#ifdef LSPS_APPS_HAVE_HAL
#include "can_rig_parts.hpp"
#endif

namespace lsps::apps {
namespace {

Rig arm_rig_base(const Settings& s) {
  Rig rig;
  rig.model = base_executor_model(s);
  rig.model->action_mode = rt::ActionMode::kAbsolute;  // a_t are the joint angles (paper Sec. V-A)
  rig.shape = task_shape(s);
  rig.metric_names = {"sum_distance_m"};
  rig.primary_metric = "sum_distance_m";
  return rig;
}

}  // namespace

Rig make_arm_rig(const Settings& s) {
  const int d = s.arm.joints, t = s.arm.steps;
#ifdef LSPS_APPS_HAVE_HAL
  if (s.run.backend == "can") {
    // The drives (lsps-drive-emu's plant, or real ones) are the arm's joints, node ids
    // first_node_id … first_node_id + d − 1 on one interface; the reward is the planar arm's
    // forward kinematics of the measured angles. The arm returns to its start posture at the
    // velocity limit between episodes, as a real robot would (no plant reset).
    if (s.can.first_node_id + d - 1 > 255)
      throw SettingsError("CAN joint map: node ids can.first_node_id .. + arm.joints - 1 must be <= 255");
    Rig rig = arm_rig_base(s);
    auto bus = open_can_joints(s.can.interface, s.can.first_node_id, d);
    rig.model->reset_mode = rt::ResetMode::kRampToStart;
    rig.model->velocity_max_rad_s.setConstant(s.can.velocity_max_rad_s);
    rig.task = std::make_shared<sim::CircleTrackingTask>(d, t, s.can.kp, s.can.kd);
    const hal::can::SocketCanBus* probe = bus.get();
    rig.bus_counters = [probe] { return can_bus_counters(*probe); };
    rig.bus = std::move(bus);
    rig.lockstep = s.rt.clock != "steady";
    return rig;
  }
#endif
  if (s.run.backend != "sim") throw SettingsError("task arm-ik: backend " + s.run.backend + " is not available in this build");
  Rig rig = arm_rig_base(s);
  rig.model->reset_mode = rt::ResetMode::kJumpToStart;
  rig.bus = std::make_shared<sim::KinematicBus>(d);
  rig.task = std::make_shared<sim::CircleTrackingTask>(d, t);
  rig.lockstep = true;
  return rig;
}

}  // namespace lsps::apps
