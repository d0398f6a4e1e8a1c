// sim::DriveEmulator: N MIT-mode drives on one or more CAN interfaces, answering every frame
// addressed to them with a reply computed from a Plant. It speaks the protocol through the same
// byte-level code the controller uses (hal/can/mit_protocol.hpp) and the same transports (PF_CAN
// sockets on vcan, or socketpair ends in unit tests).
//
// Modes:
//   lockstep  — a cycle is one command per drive: when every drive has its command (or a drive
//               gets a second one, which starts the next cycle), the plant advances by dt_s and
//               every commanded drive replies with the new state. Emulation speed does not matter.
//   realtime  — the plant follows CLOCK_MONOTONIC (advanced in steps of dt_s) and each command is
//               answered at once with the state at the time it arrived.
// Drive side behaviour (like the mini-cheetah firmware): drives start disabled (no torque) unless
// start_enabled; enable / disable / set-zero special frames; commands to a disabled drive are
// not applied (but answered); no command for command_timeout_ns disables the drive again.
#pragma once

#include <poll.h>

#include <array>
#include <atomic>
#include <cstdint>

#include "lsps/hal/can/frame_transport.hpp"
#include "lsps/hal/can/joint_codec.hpp"
#include "lsps/hal/can/mit_protocol.hpp"
#include "lsps/hal/joint_bus.hpp"
#include "lsps/sim/drive_emulator/plant.hpp"

namespace lsps::sim {

enum class EmulatorMode : std::uint8_t { kLockstep, kRealtime };

struct EmulatedDrive {
  hal::can::JointAddress address;
  hal::can::mit::Ranges ranges;
};

struct DriveEmulatorConfig {
  int interfaces = 1;
  int drives = 0;  // drive d drives plant joint d
  std::array<EmulatedDrive, hal::kMaxJoints> drive{};
  EmulatorMode mode = EmulatorMode::kLockstep;
  double dt_s = 0.001;
  std::int64_t command_timeout_ns = 100'000'000;  // drive-side watchdog; <= 0 disables it
  bool start_enabled = false;
  // Emulator-only convention for simulated episodes over CAN: when the last enabled drive receives
  // the disable frame, the plant is reset to its initial state (real drives ignore this).
  bool reset_plant_when_all_disabled = false;
  // Sensor channel (sim/drive_emulator/.../sensor_protocol.hpp): after each lockstep step's replies the plant's
  // task sensors go out as 4 frames at sensor_base_id + 0..3 on interface sensor_interface, and a
  // reset frame at sensor_base_id + 0x0F resets the plant. Needs a plant with sensor_readings().
  bool sensor_frames = false;
  std::uint32_t sensor_base_id = sensor::kDefaultBaseId;
  int sensor_interface = 0;
};

struct DriveEmulatorCounters {
  std::uint64_t frames_received = 0;
  std::uint64_t commands = 0;
  std::uint64_t commands_while_disabled = 0;
  std::uint64_t enables = 0, disables = 0, zeroes = 0;
  std::uint64_t replies_sent = 0;
  std::uint64_t reply_send_failures = 0;
  std::uint64_t foreign_frames = 0;    // ids that are no drive of ours (other nodes, replies)
  std::uint64_t malformed_frames = 0;  // our node id with a wrong DLC, RTR, EFF or error frame
  std::uint64_t timeouts = 0;          // drives disabled by the command watchdog
  std::uint64_t plant_steps = 0;
  std::uint64_t early_cycles = 0;      // lockstep cycles closed before every drive had a command
  std::uint64_t skipped_ns = 0;        // realtime: plant time skipped after stalls
  std::uint64_t plant_resets = 0;
  std::uint64_t sensor_frames_sent = 0;
  std::uint64_t sensor_send_failures = 0;
  std::uint64_t reset_frames = 0;      // plant resets requested by the reset frame (in plant_resets too)
};

class DriveEmulator {
 public:
  static constexpr int kMaxCatchUpSteps = 20;  // realtime: plant steps per service() at most

  // Not RT. `plant` and transports must outlive the emulator. Returns nullptr or a message.
  const char* init(const DriveEmulatorConfig& config, Plant& plant,
                   hal::can::FrameTransport* const* transports);
  // Handles every pending frame without blocking, runs the watchdog and (realtime) the plant.
  void service(std::int64_t now_ns);
  // Serves until `stop` is set or a transport closes: ppoll() on every interface, 1 ms ticks.
  void run(const std::atomic<bool>& stop);

  bool enabled(int drive) const noexcept { return enabled_[drive]; }
  const DriveEmulatorCounters& counters() const noexcept { return counters_; }
  bool closed() const noexcept { return closed_; }

 private:
  void handle(int iface, const hal::can::Frame& f, std::int64_t now_ns);
  void apply_command(int d, const hal::can::mit::CommandCodes& c);
  void close_cycle();
  void advance_realtime(std::int64_t now_ns);
  void reply(int d);
  bool send(int iface, const hal::can::Frame& f);
  void send_sensor_frames();
  void watchdog(std::int64_t now_ns);

  DriveEmulatorConfig config_{};
  Plant* plant_ = nullptr;
  std::array<hal::can::FrameTransport*, hal::can::kMaxInterfaces> transports_{};
  std::array<pollfd, hal::can::kMaxInterfaces> pollfds_{};
  std::array<std::array<std::int8_t, 256>, hal::can::kMaxInterfaces> drive_of_{};
  std::array<ServoTarget, hal::kMaxJoints> targets_{};
  std::array<bool, hal::kMaxJoints> enabled_{};
  std::array<double, hal::kMaxJoints> zero_offset_rad_{};
  std::array<std::int64_t, hal::kMaxJoints> last_command_ns_{};
  std::array<bool, hal::kMaxJoints> in_cycle_{};
  int in_cycle_count_ = 0;
  std::int64_t plant_time_ns_ = 0;
  bool closed_ = false;
  DriveEmulatorCounters counters_{};
};

}  // namespace lsps::sim
