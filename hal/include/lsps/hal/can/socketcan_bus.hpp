// hal::can::SocketCanBus: the JointBus over one or more CAN interfaces.
//
// Per cycle the RT loop calls write(cmd) (one command frame per joint, queued per interface and
// sent non-blocking; frames that hit EAGAIN / ENOBUFS stay queued and are retried) and then
// read(state, deadline): it drains every pending frame on every interface, retries queued frames
// every tx_retry_interval_ns, and sleeps in ppoll() until the next frame, the next retry or the
// deadline. It returns as soon as every joint answered (and nothing is left to send) or at the
// deadline. A joint without a reply in the cycle is kStale (its last good values are kept); after
// stale_cycles_to_fault consecutive stale cycles it is kFault, latched until clear_faults().
// Frames still unsent at the deadline are dropped and counted (never carried into the next cycle).
//
// Malformed traffic (wrong DLC, unknown ids or drive ids, remote or extended frames) is counted and
// ignored; error frames are decoded into per-interface counters and controller states.
//
// RT rules: write(), read() and send_special() neither allocate, lock nor throw. Set-up (init) may
// fail with a message; counters are read by the RT thread (or after it stopped).
#pragma once

#include <poll.h>

#include <array>
#include <cstdint>

#include "lsps/hal/can/error_frame.hpp"
#include "lsps/hal/can/frame_tap.hpp"
#include "lsps/hal/can/frame_transport.hpp"
#include "lsps/hal/can/joint_codec.hpp"
#include "lsps/hal/joint_bus.hpp"

namespace lsps::hal::can {

struct SocketCanBusConfig {
  int interfaces = 1;                  // transports passed to init(), one per CAN interface
  int stale_cycles_to_fault = 3;       // consecutive cycles without a reply before kFault
  std::int64_t tx_retry_interval_ns = 50'000;  // back-off between send retries within a cycle
  bool accept_all_ids = false;         // false: kernel filter on reply ids; true: count unknown ids
  std::uint32_t error_mask = kDefaultErrorMask;  // CAN_ERR_* classes to receive
  int max_frames_per_read = 4096;      // bound on frames handled per read() (a flood cannot stall us)
};

struct BusCounters {
  std::uint64_t cycles = 0;             // read() calls
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;    // every frame that passed the receive filter
  std::uint64_t replies = 0;            // valid replies of mapped joints
  std::uint64_t duplicate_replies = 0;  // a second reply of a joint in one cycle (newest kept)
  std::uint64_t late_replies = 0;       // replies drained by write(): previous cycle's, values kept
  std::uint64_t send_would_block = 0;   // EAGAIN on send (retried)
  std::uint64_t send_no_buffer = 0;     // ENOBUFS on send (retried)
  std::uint64_t send_retries = 0;       // send attempts after a would-block / no-buffer
  std::uint64_t send_dropped = 0;       // frames still unsent at the read deadline
  std::uint64_t send_superseded = 0;    // a queued frame replaced by a newer one before it left
  std::uint64_t send_errors = 0;        // other send errno
  std::uint64_t receive_errors = 0;     // other receive errno (e.g. ENETDOWN)
  std::uint64_t rejected_commands = 0;  // non-finite command fields (joint not sent this cycle)
  std::uint64_t wrong_length = 0;
  std::uint64_t unknown_id = 0;
  std::uint64_t unknown_drive = 0;
  std::uint64_t remote_frames = 0;
  std::uint64_t extended_frames = 0;
  std::uint64_t stale_joint_cycles = 0;  // joint-cycles without a reply
  std::uint64_t faults_raised = 0;       // joints that went to kFault
  std::uint64_t read_budget_exhausted = 0;
  std::uint64_t polls = 0;               // ppoll() calls
  std::uint64_t partial_cycles = 0;
  std::uint64_t timeout_cycles = 0;
  std::uint64_t repeated_reads = 0;      // reads with nothing sent since the last: the latest state
  std::uint64_t malformed() const noexcept {
    return wrong_length + unknown_id + unknown_drive + remote_frames + extended_frames;
  }
};

struct InterfaceHealth {
  CanErrorCounters errors;
  ControllerState state = ControllerState::kErrorActive;
};

class SocketCanBus final : public JointBus {
 public:
  SocketCanBus() = default;
  // Set-up (not RT): `transports[0 .. config.interfaces)` are open transports the bus uses but does
  // not own; installs each interface's receive filter. Returns nullptr or a message.
  const char* init(const SocketCanBusConfig& config, const JointCodec& codec,
                   FrameTransport* const* transports) noexcept;

  int joints() const noexcept override { return joints_; }
  // The interfaces init() was given (0 before it).
  int interfaces() const noexcept { return codec_ != nullptr ? config_.interfaces : 0; }
  BusStatus write(const JointCommand& cmd) noexcept override;
  BusStatus read(JointState& state, std::int64_t deadline_ns) noexcept override;
  // Lifecycle: clears latched faults and sends the enable frame to every joint (their answers are
  // the next read's state); deactivate() reads the answer to the last command, sends the disable
  // frame and reads its answers (up to 0.5 s each; not RT).
  BusStatus activate() noexcept override;
  BusStatus deactivate() noexcept override;

  // Enable / disable / set-zero for one joint (or all with joint = -1), through the same queue.
  BusStatus send_special(SpecialCommand s, int joint = -1) noexcept;
  // Faults are latched; clearing them gives each joint a fresh stale budget.
  void clear_faults() noexcept;

  void set_tap(FrameTap* tap) noexcept { tap_ = tap; }
  const BusCounters& counters() const noexcept { return counters_; }
  const InterfaceHealth& health(int iface) const noexcept { return health_[iface]; }
  // Frames the kernel dropped on interface `iface` because our receive queue was full.
  std::uint32_t kernel_drops(int iface) const noexcept { return transports_[iface]->kernel_drops(); }
  // CLOCK_MONOTONIC time of the joint's newest reply (kernel receive stamp), 0 before the first.
  std::int64_t reply_stamp_ns(int joint) const noexcept { return reply_stamp_ns_[joint]; }
  // Frames queued but not yet accepted by the kernel.
  int pending_frames() const noexcept { return pending_count_; }

 private:
  void queue(int joint, const Frame& f) noexcept;
  bool flush(std::int64_t now_realtime_ns) noexcept;  // false on a hard send error
  void drain(int iface, std::int64_t mono_minus_real_ns, int& budget) noexcept;
  void handle(int iface, const Frame& f, std::int64_t stamp_realtime_ns,
              std::int64_t mono_minus_real_ns) noexcept;

  SocketCanBusConfig config_{};
  const JointCodec* codec_ = nullptr;
  std::array<FrameTransport*, kMaxInterfaces> transports_{};
  std::array<pollfd, kMaxInterfaces> pollfds_{};
  FrameTap* tap_ = nullptr;
  int joints_ = 0;

  // Per-joint TX queue (one slot per joint; sent in joint order per interface).
  std::array<Frame, kMaxJoints> pending_frame_{};
  std::array<bool, kMaxJoints> pending_{};
  int pending_count_ = 0;
  std::array<int, kMaxJoints> iface_of_{};

  // Per-joint RX state.
  std::array<bool, kMaxJoints> fresh_{};
  std::array<int, kMaxJoints> stale_cycles_{};
  std::array<bool, kMaxJoints> faulted_{};
  std::array<DriveReply, kMaxJoints> last_good_{};
  std::array<std::int64_t, kMaxJoints> reply_stamp_ns_{};
  int fresh_count_ = 0;
  std::int64_t newest_stamp_ns_ = 0;
  bool closed_ = false;
  bool collecting_ = false;  // true between write() and the end of read(): replies count as fresh
  JointState latest_{};  // what the last collecting read returned (a read with nothing sent repeats it)
  BusStatus latest_status_ = BusStatus::kTimeout;
  bool have_latest_ = false;
  bool transport_error_ = false;

  BusCounters counters_{};
  std::array<InterfaceHealth, kMaxInterfaces> health_{};
};

}  // namespace lsps::hal::can
