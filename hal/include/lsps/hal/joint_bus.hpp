// The joint bus: what the real-time loop reads joint states from and writes joint commands to.
// The SocketCAN transport (hal::can::SocketCanBus) and the simulated plant (sim::PlantBus) both sit
// behind this interface, so the executor code is the same on the robot and in simulation.
//
// RT rules: read() and write() are called once per tick; implementations must not allocate, lock,
// or throw, and must return by the deadline (read) or within bounded time (write).
#pragma once

#include <array>
#include <cstdint>

#include "lsps/hal/mit_command.hpp"

namespace lsps::hal {

// Compile-time maximum number of joints on one bus (matches rt::DefaultCapacity::kMaxJoints).
inline constexpr int kMaxJoints = 32;

enum class JointStatus : std::uint8_t {
  kOk = 0,     // a fresh reply arrived in this cycle
  kStale = 1,  // no reply this cycle; the values are the last good ones
  kFault = 2,  // stale for too many cycles, or the drive reported a fault: hold the safe posture
};

// Measured state of every joint on the bus, in SI units.
struct JointState {
  int joints = 0;
  std::int64_t stamp_ns = 0;  // CLOCK_MONOTONIC time the newest reply was received
  std::array<double, kMaxJoints> position_rad{};
  std::array<double, kMaxJoints> velocity_rad_s{};
  std::array<double, kMaxJoints> effort_Nm{};  // torque (or current converted to torque)
  std::array<JointStatus, kMaxJoints> status{};

  bool all_ok() const noexcept {
    for (int j = 0; j < joints; ++j)
      if (status[j] != JointStatus::kOk) return false;
    return true;
  }
  bool any_fault() const noexcept {
    for (int j = 0; j < joints; ++j)
      if (status[j] == JointStatus::kFault) return true;
    return false;
  }
};

// One MIT-mode command per joint (mit_command.hpp: tau = kp (q* - q) + kd (v* - v) + tau_ff).
// An array of MitCommand, not five arrays: every consumer (codec, plant, drive) takes one joint's
// command at a time, so one joint's five fields belong together.
struct JointCommand {
  int joints = 0;
  std::array<MitCommand, kMaxJoints> joint{};
};

enum class BusStatus : std::uint8_t {
  kOk = 0,       // every joint answered
  kPartial = 1,  // some joints are stale or faulted (see JointState::status)
  kTimeout = 2,  // no joint answered by the deadline
  kError = 3,    // transport error (counted by the implementation)
  kClosed = 4,   // the bus or the plant was shut down
};

const char* to_string(BusStatus s) noexcept;

// The contract every bus keeps (our SocketCAN bus, the simulated plant bus, a user's own robot):
//  * Lifecycle (as ros2_control's on_activate / on_deactivate): activate() enables the drives and
//    asks each joint for its state; deactivate() disables them. Nothing is enabled as a side effect
//    of a read or a write. A bus with nothing to enable (a kinematic model) keeps the defaults.
//  * read(state, deadline) answers the reply to the last write() — or, when nothing was written
//    since the last read (before the first write, or right after activate()), the latest state it
//    has, at once if it has one. It never waits past the deadline.
//  * Faults are reported per joint (JointStatus::kFault), never hidden; the run decides what to do
//    (abort the episode, hold, re-enable, stop).
//  * Episode starts and ends are the executor's (rt::TickStatus), not the bus's business.
class JointBus {
 public:
  virtual ~JointBus() = default;
  // Number of joints this bus serves (fixed after construction).
  virtual int joints() const noexcept = 0;
  // Enables the drives (and clears latched faults where the drive supports it). Not RT: called
  // before the RT loop starts, and by the run's fault policy to re-enable drives that answer again.
  virtual BusStatus activate() noexcept { return BusStatus::kOk; }
  // Disables the drives (they stop holding). Called when a run ends, however it ends.
  virtual BusStatus deactivate() noexcept { return BusStatus::kOk; }
  // Sends one command to every joint. Bounded time, never blocks on the far side.
  virtual BusStatus write(const JointCommand& cmd) noexcept = 0;
  // Collects replies until every joint answered or until deadline_ns (CLOCK_MONOTONIC), whichever
  // is first, and updates `state` (fresh joints kOk, missing ones kStale / kFault).
  virtual BusStatus read(JointState& state, std::int64_t deadline_ns) noexcept = 0;
};

}  // namespace lsps::hal
