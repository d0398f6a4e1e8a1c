// nao-stand over SocketCAN, the controller's side of the drive emulator's sensor protocol
// (sim/drive_emulator/sensor_protocol.hpp): NaoCanBus is the 25 joints on a hal::can::SocketCanBus
// plus the sensor channel on a second raw socket of the same interface (filtered to the 4 sensor
// ids, as a robot's IMU / foot boards would be a separate node), and CanSensorAccess gives
// sim::OneLegStandTask its sensors from those frames. RT path: noexcept, allocation-free.
#pragma once

#include <poll.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>

#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/socketcan_bus.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/drive_emulator/sensor_protocol.hpp"
#include "lsps/sim/one_leg_stand_task.hpp"

namespace lsps::sim {

// Counters of the sensor channel (summary.json "bus", prefixed sensor_).
struct SensorCounters {
  std::uint64_t frames = 0;        // valid sensor frames taken
  std::uint64_t sets = 0;          // complete sets (4 frames of one seq) taken, one per answered cycle
  std::uint64_t stale_cycles = 0;  // cycles whose set did not complete by the deadline
  std::uint64_t late_frames = 0;   // frames of an older step (drained before a write, or an abandoned set)
  std::uint64_t duplicates = 0;    // a frame index twice in one set
  std::uint64_t malformed = 0;     // on a sensor id with a wrong DLC / RTR (the filter passes only our ids)
  std::uint64_t seq_gaps = 0;      // a set whose seq is not the previous one + 1
  std::uint64_t resets_sent = 0;
  std::uint64_t reset_send_failures = 0;
  std::uint64_t receive_errors = 0;
};

// nao-stand over SocketCAN: the 25 joints (hal::can::SocketCanBus, activated by the run),
// plus the sensor channel of sim/drive_emulator/.../sensor_protocol.hpp on a second raw socket of the same
// interface (filtered to the 4 sensor ids, as a robot's IMU / foot boards would be a separate
// node): after each answered write() the read() waits, up to the same deadline, for the 4 frames
// of that step. The episode reset is the documented reset frame, sent right before the first
// command of an episode (the emulator resets the plant before it applies that command).
class NaoCanBus final : public hal::JointBus {
 public:
  NaoCanBus(std::shared_ptr<hal::can::SocketCanBus> joints_bus, hal::can::RawCanSocket& sensor_socket, std::uint32_t base_id)
      : joints_(std::move(joints_bus)), socket_(sensor_socket), base_id_(base_id) {}
  int joints() const noexcept override { return joints_->joints(); }
  hal::BusStatus activate() noexcept override { return joints_->activate(); }
  hal::BusStatus deactivate() noexcept override { return joints_->deactivate(); }

  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override {
    drain_late();
    if (reset_pending_) {
      reset_pending_ = false;
      const hal::can::Frame f = sensor::make_reset_frame(base_id_);
      if (socket_.send(f) == hal::can::IoResult::kOk) {
        ++counters_.resets_sent;
      } else {
        ++counters_.reset_send_failures;  // the episode then starts where the last one ended
      }
    }
    written_ = true;
    return joints_->write(cmd);
  }

  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override {
    const hal::BusStatus st = joints_->read(state, deadline_ns);
    if (written_) await_sensors(deadline_ns);  // a probe read (no write) steps nothing: no sensor set
    written_ = false;
    return st;
  }

  void request_reset() noexcept { reset_pending_ = true; }
  // The newest complete set, and whether it is this cycle's.
  const sensor::Readings& readings() const noexcept { return readings_; }
  bool fresh() const noexcept { return fresh_; }
  const SensorCounters& sensor_counters() const noexcept { return counters_; }
  const hal::can::SocketCanBus& joint_bus() const noexcept { return *joints_; }
  std::uint64_t sensor_kernel_drops() const noexcept { return socket_.kernel_drops(); }

 private:
  void drain_late() noexcept {
    hal::can::Frame f;
    std::int64_t stamp = 0;
    while (socket_.receive(f, stamp) == hal::can::IoResult::kOk) ++counters_.late_frames;
    counters_.late_frames += static_cast<std::uint64_t>(have_count_);
    reset_set();
  }
  void reset_set() noexcept {
    have_.fill(false);
    have_count_ = 0;
  }
  void await_sensors(std::int64_t deadline_ns) noexcept {
    fresh_ = false;
    for (;;) {
      hal::can::Frame f;
      std::int64_t stamp = 0;
      const hal::can::IoResult r = socket_.receive(f, stamp);
      if (r == hal::can::IoResult::kOk) {
        if (take(f)) return;
        continue;
      }
      if (r != hal::can::IoResult::kWouldBlock) ++counters_.receive_errors;
      const std::int64_t left = deadline_ns - hal::monotonic_ns();
      if (left <= 0 || r != hal::can::IoResult::kWouldBlock) {
        ++counters_.stale_cycles;
        return;
      }
      pollfd p{socket_.fd(), POLLIN, 0};
      const timespec ts = hal::to_timespec(left);
      ::ppoll(&p, 1, &ts, nullptr);
    }
  }
  // True when `f` completed this cycle's set.
  bool take(const hal::can::Frame& f) noexcept {
    const int k = sensor::frame_index(f, base_id_);
    if (k < 0) {
      ++counters_.malformed;
      return false;
    }
    ++counters_.frames;
    const std::uint8_t seq = f.data[0];
    if (have_count_ > 0 && seq != set_seq_) {  // a newer step's frame: the partial older set is lost
      counters_.late_frames += static_cast<std::uint64_t>(have_count_);
      reset_set();
    }
    set_seq_ = seq;
    auto& slot = have_[static_cast<std::size_t>(k)];
    if (slot) {
      ++counters_.duplicates;
      return false;
    }
    slot = true;
    ++have_count_;
    sensor::unpack(f, k, pending_);
    if (have_count_ < sensor::kFrames) return false;
    if (synced_ && seq != static_cast<std::uint8_t>(last_seq_ + 1)) ++counters_.seq_gaps;
    synced_ = true;
    last_seq_ = seq;
    readings_ = pending_;
    fresh_ = true;
    ++counters_.sets;
    reset_set();
    return true;
  }

  std::shared_ptr<hal::can::SocketCanBus> joints_;
  hal::can::RawCanSocket& socket_;
  std::uint32_t base_id_;
  sensor::Readings readings_{}, pending_{};
  std::array<bool, sensor::kFrames> have_{};
  int have_count_ = 0;
  std::uint8_t set_seq_ = 0, last_seq_ = 0;
  bool synced_ = false, fresh_ = false, written_ = false, reset_pending_ = false;
  SensorCounters counters_{};
};

// The task's sensors from the CAN sensor frames. A cycle whose set did not arrive gives NaN
// heights, so an episode that ends on one gets a NaN reward (rejected and counted by the learner).
class CanSensorAccess final : public NaoSensorSource {
 public:
  explicit CanSensorAccess(NaoCanBus& bus) : bus_(bus) {}
  void refresh() noexcept override {
    const sensor::Readings& r = bus_.readings();
    const double nan = std::nan("");
    const bool ok = bus_.fresh();
    sensors_.head_height_m = ok ? r.head_height_m : nan;
    sensors_.com_m[2] = ok ? r.com_height_m : nan;
    sensors_.right_foot_mean_height_m = ok ? r.right_sole_mean_m : nan;
    sensors_.right_foot_height_m = ok ? r.right_sole_min_m : nan;
    sensors_.left_foot_mean_height_m = ok ? r.left_sole_mean_m : nan;
    sensors_.left_foot_height_m = ok ? r.left_sole_min_m : nan;
    sensors_.right_sole_force_N = ok ? r.right_sole_force_N : nan;
    sensors_.left_sole_force_N = ok ? r.left_sole_force_N : nan;
  }
  const NaoSensors& sensors() const noexcept override { return sensors_; }
  void request_reset() noexcept override { bus_.request_reset(); }

 private:
  NaoCanBus& bus_;
  NaoSensors sensors_{};
};

}  // namespace lsps::sim
