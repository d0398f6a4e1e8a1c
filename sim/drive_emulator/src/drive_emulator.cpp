#include "lsps/sim/drive_emulator/drive_emulator.hpp"

#include <cmath>

#include "lsps/hal/clock.hpp"

namespace lsps::sim {

namespace mit = hal::can::mit;
using hal::can::Frame;
using hal::can::IoResult;

const char* DriveEmulator::init(const DriveEmulatorConfig& config, Plant& plant,
                                hal::can::FrameTransport* const* transports) {
  if (config.interfaces < 1 || config.interfaces > hal::can::kMaxInterfaces)
    return "DriveEmulator: interfaces must be in [1, 4]";
  if (config.drives < 1 || config.drives > hal::kMaxJoints) return "DriveEmulator: drives must be in [1, 32]";
  if (config.drives > plant.joints()) return "DriveEmulator: the plant has fewer joints than drives";
  if (!(config.dt_s > 0.0)) return "DriveEmulator: dt_s must be > 0";
  if (config.sensor_frames) {
    sensor::Readings probe;
    if (!plant.sensor_readings(probe)) return "DriveEmulator: sensor frames asked for, but the plant has no sensors";
    if (config.mode != EmulatorMode::kLockstep) return "DriveEmulator: sensor frames are sent in lockstep mode only";
    if (config.sensor_interface < 0 || config.sensor_interface >= config.interfaces)
      return "DriveEmulator: sensor interface index out of range";
    if (config.sensor_base_id <= 0xFF || config.sensor_base_id + sensor::kResetOffset > 0x7FF)
      return "DriveEmulator: sensor base id must be in 0x100..0x7F0 (above the node ids)";
  }
  for (auto& row : drive_of_) row.fill(-1);
  for (int d = 0; d < config.drives; ++d) {
    const hal::can::JointAddress& a = config.drive[d].address;
    if (a.interface < 0 || a.interface >= config.interfaces) return "DriveEmulator: interface index out of range";
    if (a.node_id == 0) return "DriveEmulator: node id 0 is the host";
    if (!config.drive[d].ranges.valid()) return "DriveEmulator: invalid ranges";
    if (drive_of_[a.interface][a.node_id] != -1) return "DriveEmulator: node id used twice on one interface";
    drive_of_[a.interface][a.node_id] = static_cast<std::int8_t>(d);
  }
  for (int i = 0; i < config.interfaces; ++i) {
    if (transports[i] == nullptr || !transports[i]->is_open()) return "DriveEmulator: a transport is not open";
    hal::can::ReceiveFilter filter;  // every data frame: foreign and malformed ones are counted
    filter.accept_all_ids = true;
    if (!transports[i]->set_filter(filter)) return "DriveEmulator: could not set the receive filter";
    transports_[i] = transports[i];
    pollfds_[i] = pollfd{transports[i]->fd(), POLLIN, 0};
  }
  config_ = config;
  plant_ = &plant;
  const std::int64_t now = hal::monotonic_ns();
  for (int d = 0; d < config.drives; ++d) {
    const mit::Ranges& r = config.drive[d].ranges;
    targets_[d] = ServoTarget{};
    targets_[d].torque_min_Nm = r.torque_min_Nm;
    targets_[d].torque_max_Nm = r.torque_max_Nm;
    targets_[d].command.position_rad = plant.position_rad(d);
    enabled_[d] = config.start_enabled;
    targets_[d].enabled = enabled_[d];
    zero_offset_rad_[d] = 0.0;
    last_command_ns_[d] = now;
    in_cycle_[d] = false;
  }
  in_cycle_count_ = 0;
  plant_time_ns_ = now;
  counters_ = DriveEmulatorCounters{};
  closed_ = false;
  return nullptr;
}

void DriveEmulator::reply(int d) {
  const mit::Ranges& r = config_.drive[d].ranges;
  mit::ReplyCodes codes;
  codes.node_id = config_.drive[d].address.node_id;
  codes.position = mit::quantise(plant_->position_rad(d) - zero_offset_rad_[d], r.position_min_rad,
                                 r.position_max_rad, mit::kPositionBits);
  codes.velocity = mit::quantise(plant_->velocity_rad_s(d), r.velocity_min_rad_s, r.velocity_max_rad_s,
                                 mit::kVelocityBits);
  codes.torque = mit::quantise(plant_->effort_Nm(d), r.torque_min_Nm, r.torque_max_Nm, mit::kTorqueBits);
  Frame f = hal::can::make_frame(config_.drive[d].address.reply_can_id, mit::kReplyLength);
  mit::pack_reply(codes, f.data);
  if (send(config_.drive[d].address.interface, f)) {
    ++counters_.replies_sent;
  } else {
    ++counters_.reply_send_failures;
  }
}

bool DriveEmulator::send(int iface, const Frame& f) {
  hal::can::FrameTransport* t = transports_[iface];
  // A drive retries a full mailbox briefly; the bus in front of it is never blocked for long.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const IoResult res = t->send(f);
    if (res == IoResult::kOk) return true;
    if (res == IoResult::kClosed) {
      closed_ = true;
      return false;
    }
    if (res == IoResult::kError) return false;
    pollfd p{t->fd(), POLLOUT, 0};
    ::poll(&p, 1, 1);
  }
  return false;
}

void DriveEmulator::send_sensor_frames() {
  sensor::Readings r;
  if (!plant_->sensor_readings(r)) return;
  Frame frames[sensor::kFrames];
  sensor::pack(r, static_cast<std::uint8_t>(counters_.plant_steps & 0xFFu), config_.sensor_base_id, frames);
  for (const Frame& f : frames) {
    if (send(config_.sensor_interface, f)) {
      ++counters_.sensor_frames_sent;
    } else {
      ++counters_.sensor_send_failures;
    }
  }
}

void DriveEmulator::apply_command(int d, const mit::CommandCodes& c) {
  const mit::Ranges& r = config_.drive[d].ranges;
  hal::MitCommand& t = targets_[d].command;
  t.position_rad = mit::dequantise(c.position, r.position_min_rad, r.position_max_rad, mit::kPositionBits) +
                   zero_offset_rad_[d];
  t.velocity_rad_s = mit::dequantise(c.velocity, r.velocity_min_rad_s, r.velocity_max_rad_s, mit::kVelocityBits);
  t.kp_Nm_per_rad = mit::dequantise(c.kp, r.kp_min_Nm_per_rad, r.kp_max_Nm_per_rad, mit::kGainBits);
  t.kd_Nm_s_per_rad = mit::dequantise(c.kd, r.kd_min_Nm_s_per_rad, r.kd_max_Nm_s_per_rad, mit::kGainBits);
  t.torque_ff_Nm = mit::dequantise(c.torque, r.torque_min_Nm, r.torque_max_Nm, mit::kTorqueBits);
}

void DriveEmulator::close_cycle() {
  plant_->step(targets_.data(), config_.dt_s);
  ++counters_.plant_steps;
  if (in_cycle_count_ < config_.drives) ++counters_.early_cycles;
  for (int d = 0; d < config_.drives; ++d) {
    if (!in_cycle_[d]) continue;
    in_cycle_[d] = false;
    reply(d);
  }
  in_cycle_count_ = 0;
  // After the joint replies, as a robot's sensor boards answer the same control period.
  if (config_.sensor_frames) send_sensor_frames();
}

void DriveEmulator::advance_realtime(std::int64_t now_ns) {
  const auto dt_ns = static_cast<std::int64_t>(std::llround(config_.dt_s * 1e9));
  // Bounded catch-up: after a stall (debugger, slow VM) the plant skips time rather than spins,
  // so replies stay prompt; skipped time is counted.
  int steps = 0;
  while (now_ns - plant_time_ns_ >= dt_ns && steps < kMaxCatchUpSteps) {
    plant_->step(targets_.data(), config_.dt_s);
    ++counters_.plant_steps;
    plant_time_ns_ += dt_ns;
    ++steps;
  }
  if (now_ns - plant_time_ns_ >= dt_ns) {
    counters_.skipped_ns += static_cast<std::uint64_t>(now_ns - plant_time_ns_);
    plant_time_ns_ = now_ns;
  }
}

void DriveEmulator::handle(int iface, const Frame& f, std::int64_t now_ns) {
  ++counters_.frames_received;
  if (hal::can::is_error_frame(f)) return;  // not subscribed; defensive
  const bool eff = hal::can::is_extended_frame(f);
  const std::uint32_t id = eff ? (f.can_id & CAN_EFF_MASK) : hal::can::standard_id(f);
  if (config_.sensor_frames && iface == config_.sensor_interface &&
      sensor::is_reset_frame(f, config_.sensor_base_id)) {
    ++counters_.reset_frames;
    if (plant_->reset()) {
      ++counters_.plant_resets;
      for (int k = 0; k < config_.drives; ++k) zero_offset_rad_[k] = 0.0;
    }
    return;
  }
  const int d = (!eff && id <= 0xFF) ? drive_of_[iface][id] : -1;
  if (d < 0) {
    ++counters_.foreign_frames;
    return;
  }
  if (hal::can::is_remote_frame(f) || f.len != mit::kCommandLength) {
    ++counters_.malformed_frames;
    return;
  }
  last_command_ns_[d] = now_ns;
  const mit::Special special = mit::special_of(f);
  if (special != mit::Special::kNone) {
    if (config_.mode == EmulatorMode::kRealtime) advance_realtime(now_ns);
    switch (special) {
      case mit::Special::kEnable:
        ++counters_.enables;
        enabled_[d] = true;
        // Enabling holds the current posture until the first command (no jump to a stale target).
        targets_[d] = ServoTarget{hal::MitCommand{plant_->position_rad(d), 0.0, 0.0, 0.0, 0.0},
                                  targets_[d].torque_min_Nm, targets_[d].torque_max_Nm, true};
        break;
      case mit::Special::kDisable: {
        ++counters_.disables;
        const bool was_enabled = enabled_[d];
        enabled_[d] = false;
        targets_[d].enabled = false;
        bool any_enabled = false;
        for (int k = 0; k < config_.drives; ++k) any_enabled = any_enabled || enabled_[k];
        if (config_.reset_plant_when_all_disabled && was_enabled && !any_enabled && plant_->reset()) {
          ++counters_.plant_resets;
          for (int k = 0; k < config_.drives; ++k) zero_offset_rad_[k] = 0.0;
        }
        break;
      }
      case mit::Special::kSetZero:
        ++counters_.zeroes;
        zero_offset_rad_[d] = plant_->position_rad(d);
        break;
      case mit::Special::kNone: break;
    }
    reply(d);
    return;
  }
  ++counters_.commands;
  if (enabled_[d]) {
    apply_command(d, mit::unpack_command(f.data));
  } else {
    ++counters_.commands_while_disabled;
  }
  if (config_.mode == EmulatorMode::kRealtime) {
    advance_realtime(now_ns);
    reply(d);
    return;
  }
  if (in_cycle_[d]) close_cycle();  // a second command: the previous cycle is complete as it is
  in_cycle_[d] = true;
  ++in_cycle_count_;
  if (in_cycle_count_ == config_.drives) close_cycle();
}

void DriveEmulator::watchdog(std::int64_t now_ns) {
  if (config_.command_timeout_ns <= 0) return;
  for (int d = 0; d < config_.drives; ++d) {
    if (enabled_[d] && now_ns - last_command_ns_[d] > config_.command_timeout_ns) {
      enabled_[d] = false;
      targets_[d].enabled = false;
      ++counters_.timeouts;
    }
  }
}

void DriveEmulator::service(std::int64_t now_ns) {
  Frame f;
  std::int64_t stamp = 0;
  for (int i = 0; i < config_.interfaces; ++i) {
    for (;;) {
      const IoResult r = transports_[i]->receive(f, stamp);
      if (r == IoResult::kOk) {
        handle(i, f, now_ns);
        continue;
      }
      if (r == IoResult::kClosed) closed_ = true;
      break;
    }
  }
  watchdog(now_ns);
  if (config_.mode == EmulatorMode::kRealtime) advance_realtime(now_ns);
}

void DriveEmulator::run(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed) && !closed_) {
    const timespec tick = hal::to_timespec(1'000'000);
    ::ppoll(pollfds_.data(), static_cast<nfds_t>(config_.interfaces), &tick, nullptr);
    service(hal::monotonic_ns());
  }
}

}  // namespace lsps::sim
