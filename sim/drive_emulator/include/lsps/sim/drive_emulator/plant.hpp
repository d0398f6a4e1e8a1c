// The plant behind the simulated drives: whatever mechanics answers the MIT-mode servo targets.
// The first plant is DampedInertiaPlant (one damped inertia per joint); the Simbody NAO plant
// plugs in behind the same interface (see make_plant() and sim/drive_emulator/README.md).
//
// The servo law is evaluated inside step() so a plant can integrate stiff PD gains stably (in its
// own integrator, per sub-step) instead of holding a torque constant over a whole period.
// Plants run in the emulator process, not on an RT thread: they may allocate (Simbody does).
#pragma once

#include <algorithm>
#include <limits>

#include "lsps/hal/mit_command.hpp"
#include "lsps/sim/drive_emulator/sensor_protocol.hpp"

namespace lsps::sim {

// What one drive asks of its joint: the command it last received (hal::MitCommand, the law
// hal::mit_torque_Nm), clamped to the drive's torque range; a disabled drive applies no torque.
// The range and the enable flag are the drive's own state, not part of a command on the bus.
struct ServoTarget {
  hal::MitCommand command;
  double torque_min_Nm = -std::numeric_limits<double>::infinity();
  double torque_max_Nm = std::numeric_limits<double>::infinity();
  bool enabled = false;
};

inline double servo_torque_Nm(const ServoTarget& t, double q_rad, double v_rad_s) noexcept {
  if (!t.enabled) return 0.0;
  return std::clamp(hal::mit_torque_Nm(t.command, q_rad, v_rad_s), t.torque_min_Nm, t.torque_max_Nm);
}

class Plant {
 public:
  virtual ~Plant() = default;
  virtual int joints() const noexcept = 0;
  // Advances the plant by dt_s under the servo targets (one per joint).
  virtual void step(const ServoTarget* targets, double dt_s) = 0;
  virtual double position_rad(int joint) const noexcept = 0;
  virtual double velocity_rad_s(int joint) const noexcept = 0;
  // The torque the joint's drive applied in the last step.
  virtual double effort_Nm(int joint) const noexcept = 0;
  // Back to the initial state (simulation runs reset per episode). False if the plant cannot.
  virtual bool reset() { return false; }
  // Task sensors after the last step (head and sole heights, sole forces: what a robot's IMU and
  // foot boards would send), for the emulator's sensor frames. False if the plant has none.
  virtual bool sensor_readings(sensor::Readings& /*out*/) const { return false; }
};

}  // namespace lsps::sim
