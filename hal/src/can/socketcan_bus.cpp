#include "lsps/hal/can/socketcan_bus.hpp"

#include <poll.h>

#include "lsps/hal/clock.hpp"

namespace lsps::hal::can {

const char* SocketCanBus::init(const SocketCanBusConfig& config, const JointCodec& codec,
                               FrameTransport* const* transports) noexcept {
  if (config.interfaces < 1 || config.interfaces > kMaxInterfaces)
    return "SocketCanBus: interfaces must be in [1, 4]";
  if (config.stale_cycles_to_fault < 1) return "SocketCanBus: stale_cycles_to_fault must be >= 1";
  if (config.tx_retry_interval_ns <= 0) return "SocketCanBus: tx_retry_interval_ns must be > 0";
  if (config.max_frames_per_read < 1) return "SocketCanBus: max_frames_per_read must be >= 1";
  if (codec.joints() < 1 || codec.joints() > kMaxJoints) return "SocketCanBus: codec has no joints";
  for (int j = 0; j < codec.joints(); ++j) {
    const int iface = codec.address(j).interface;
    if (iface < 0 || iface >= config.interfaces)
      return "SocketCanBus: a joint is mapped to an interface the bus does not have";
  }
  for (int i = 0; i < config.interfaces; ++i) {
    if (transports[i] == nullptr || !transports[i]->is_open())
      return "SocketCanBus: a transport is not open";
    ReceiveFilter filter;
    filter.accept_all_ids = config.accept_all_ids;
    filter.error_mask = config.error_mask;
    filter.id_count = codec.reply_ids(i, filter.ids, ReceiveFilter::kMaxIds);
    if (filter.id_count > ReceiveFilter::kMaxIds) return "SocketCanBus: too many reply ids";
    if (!transports[i]->set_filter(filter)) return "SocketCanBus: could not install the receive filter";
  }
  config_ = config;
  codec_ = &codec;
  joints_ = codec.joints();
  for (int i = 0; i < config.interfaces; ++i) {
    transports_[i] = transports[i];
    pollfds_[i] = pollfd{transports[i]->fd(), POLLIN, 0};
    health_[i] = InterfaceHealth{};
  }
  for (int j = 0; j < joints_; ++j) iface_of_[j] = codec.address(j).interface;
  pending_.fill(false);
  pending_count_ = 0;
  fresh_.fill(false);
  fresh_count_ = 0;
  stale_cycles_.fill(0);
  faulted_.fill(false);
  reply_stamp_ns_.fill(0);
  counters_ = BusCounters{};
  return nullptr;
}

void SocketCanBus::queue(int joint, const Frame& f) noexcept {
  if (pending_[joint]) {
    ++counters_.send_superseded;
  } else {
    pending_[joint] = true;
    ++pending_count_;
  }
  pending_frame_[joint] = f;
}

bool SocketCanBus::flush(std::int64_t now_realtime_ns) noexcept {
  bool blocked[kMaxInterfaces] = {};
  bool ok = true;
  for (int j = 0; j < joints_ && pending_count_ > 0; ++j) {
    if (!pending_[j]) continue;
    const int iface = iface_of_[j];
    if (blocked[iface]) continue;  // keep the per-interface order: no overtaking
    switch (transports_[iface]->send(pending_frame_[j])) {
      case IoResult::kOk:
        pending_[j] = false;
        --pending_count_;
        ++counters_.frames_sent;
        if (tap_ != nullptr) tap_->on_frame(iface, pending_frame_[j], now_realtime_ns, true);
        break;
      case IoResult::kWouldBlock:
        ++counters_.send_would_block;
        blocked[iface] = true;
        break;
      case IoResult::kNoBuffer:
        ++counters_.send_no_buffer;
        blocked[iface] = true;
        break;
      case IoResult::kClosed:
        closed_ = true;
        blocked[iface] = true;
        break;
      case IoResult::kError:
        ++counters_.send_errors;
        pending_[j] = false;  // a frame the kernel refuses will not get better by retrying
        --pending_count_;
        transport_error_ = true;
        ok = false;
        break;
    }
  }
  return ok;
}

void SocketCanBus::handle(int iface, const Frame& f, std::int64_t stamp_realtime_ns,
                          std::int64_t mono_minus_real_ns) noexcept {
  ++counters_.frames_received;
  if (tap_ != nullptr) tap_->on_frame(iface, f, stamp_realtime_ns, false);
  if (count_error_frame(f, health_[iface].errors, health_[iface].state)) return;
  int joint = -1;
  DriveReply reply;
  switch (codec_->decode_reply(iface, f, joint, reply)) {
    case DecodeStatus::kReply: {
      ++counters_.replies;
      last_good_[joint] = reply;
      const std::int64_t stamp = stamp_realtime_ns + mono_minus_real_ns;
      reply_stamp_ns_[joint] = stamp;
      if (stamp > newest_stamp_ns_) newest_stamp_ns_ = stamp;
      if (!collecting_) {
        ++counters_.late_replies;
      } else if (fresh_[joint]) {
        ++counters_.duplicate_replies;
      } else {
        fresh_[joint] = true;
        ++fresh_count_;
      }
      break;
    }
    case DecodeStatus::kErrorFrame: break;  // handled above
    case DecodeStatus::kRemoteFrame: ++counters_.remote_frames; break;
    case DecodeStatus::kExtendedId: ++counters_.extended_frames; break;
    case DecodeStatus::kUnknownId: ++counters_.unknown_id; break;
    case DecodeStatus::kWrongLength: ++counters_.wrong_length; break;
    case DecodeStatus::kUnknownDrive: ++counters_.unknown_drive; break;
  }
}

void SocketCanBus::drain(int iface, std::int64_t mono_minus_real_ns, int& budget) noexcept {
  Frame f;
  std::int64_t stamp = 0;
  while (budget > 0) {
    const IoResult r = transports_[iface]->receive(f, stamp);
    if (r == IoResult::kWouldBlock) return;
    if (r == IoResult::kClosed) {
      closed_ = true;
      return;
    }
    if (r == IoResult::kError) {
      ++counters_.receive_errors;
      transport_error_ = true;
      return;
    }
    --budget;
    handle(iface, f, stamp, mono_minus_real_ns);
  }
}

BusStatus SocketCanBus::write(const JointCommand& cmd) noexcept {
  if (codec_ == nullptr) return BusStatus::kClosed;
  if (cmd.joints != joints_) {
    ++counters_.rejected_commands;
    return BusStatus::kError;
  }
  // Replies that came in after the last read() belong to the previous cycle: take their values,
  // but they do not count as this cycle's answer.
  collecting_ = false;
  const std::int64_t mono_minus_real = monotonic_ns() - realtime_ns();
  int budget = config_.max_frames_per_read;
  for (int i = 0; i < config_.interfaces; ++i) drain(i, mono_minus_real, budget);
  bool rejected = false;
  for (int j = 0; j < joints_; ++j) {
    Frame f;
    if (codec_->encode_command(j, cmd.joint[j], f) != EncodeStatus::kOk) {
      ++counters_.rejected_commands;
      rejected = true;
      continue;
    }
    queue(j, f);
  }
  const bool sent_ok = flush(realtime_ns());
  collecting_ = true;
  if (closed_) return BusStatus::kClosed;
  return (rejected || !sent_ok) ? BusStatus::kError : BusStatus::kOk;
}

BusStatus SocketCanBus::send_special(SpecialCommand s, int joint) noexcept {
  if (codec_ == nullptr) return BusStatus::kClosed;
  if (joint >= joints_) return BusStatus::kError;
  // As in write(): what came in before belongs to the previous cycle, and the drives' answers to
  // these frames are the answer a following read() waits for (README: "after this cycle's write()
  // (or send_special())"). Without this a send_special() + read() pair timed out, every answer
  // counted late — e.g. the controller's liveness probe with the enable frame at start.
  collecting_ = false;
  const std::int64_t mono_minus_real = monotonic_ns() - realtime_ns();
  int budget = config_.max_frames_per_read;
  for (int i = 0; i < config_.interfaces; ++i) drain(i, mono_minus_real, budget);
  for (int j = 0; j < joints_; ++j) {
    if (joint >= 0 && j != joint) continue;
    Frame f;
    if (codec_->encode_special(j, s, f) == EncodeStatus::kOk) queue(j, f);
  }
  const bool sent_ok = flush(realtime_ns());
  collecting_ = true;
  if (closed_) return BusStatus::kClosed;
  return sent_ok ? BusStatus::kOk : BusStatus::kError;
}

void SocketCanBus::clear_faults() noexcept {
  faulted_.fill(false);
  stale_cycles_.fill(0);
}

BusStatus SocketCanBus::read(JointState& state, std::int64_t deadline_ns) noexcept {
  if (codec_ == nullptr) return BusStatus::kClosed;
  // The JointBus contract: nothing sent since the last read (no write, no special command) -> the
  // latest state, at once; no cycle is counted and no joint goes stale for a question not asked.
  if (!collecting_ && pending_count_ == 0 && have_latest_) {
    state = latest_;
    ++counters_.repeated_reads;
    return latest_status_;
  }
  ++counters_.cycles;
  const std::int64_t mono_minus_real = monotonic_ns() - realtime_ns();
  int budget = config_.max_frames_per_read;
  std::int64_t next_retry_ns = 0;
  for (;;) {
    for (int i = 0; i < config_.interfaces; ++i) drain(i, mono_minus_real, budget);
    std::int64_t now = monotonic_ns();
    if (pending_count_ > 0 && now >= next_retry_ns) {
      if (next_retry_ns != 0) ++counters_.send_retries;
      flush(now - mono_minus_real);
      next_retry_ns = now + config_.tx_retry_interval_ns;
    }
    if ((fresh_count_ == joints_ && pending_count_ == 0) || closed_) break;
    if (budget <= 0) {
      ++counters_.read_budget_exhausted;
      break;
    }
    now = monotonic_ns();
    if (now >= deadline_ns) break;
    std::int64_t wake_ns = deadline_ns;
    if (pending_count_ > 0 && next_retry_ns < wake_ns) wake_ns = next_retry_ns;
    const timespec timeout = to_timespec(wake_ns - now);
    ++counters_.polls;
    ::ppoll(pollfds_.data(), static_cast<nfds_t>(config_.interfaces), &timeout, nullptr);
  }
  if (pending_count_ > 0) {
    counters_.send_dropped += static_cast<std::uint64_t>(pending_count_);
    pending_.fill(false);
    pending_count_ = 0;
  }

  state.joints = joints_;
  state.stamp_ns = newest_stamp_ns_;
  int ok_count = 0;
  for (int j = 0; j < joints_; ++j) {
    if (fresh_[j]) {
      stale_cycles_[j] = 0;
    } else {
      ++stale_cycles_[j];
      ++counters_.stale_joint_cycles;
      if (!faulted_[j] && stale_cycles_[j] >= config_.stale_cycles_to_fault) {
        faulted_[j] = true;
        ++counters_.faults_raised;
      }
    }
    const JointStatus st = faulted_[j] ? JointStatus::kFault
                           : fresh_[j] ? JointStatus::kOk
                                       : JointStatus::kStale;
    if (st == JointStatus::kOk) ++ok_count;
    state.status[j] = st;
    state.position_rad[j] = last_good_[j].position_rad;
    state.velocity_rad_s[j] = last_good_[j].velocity_rad_s;
    state.effort_Nm[j] = last_good_[j].effort_Nm;
  }
  const int fresh = fresh_count_;
  fresh_.fill(false);
  fresh_count_ = 0;
  collecting_ = false;

  BusStatus result = BusStatus::kOk;
  if (closed_) {
    result = BusStatus::kClosed;
  } else if (transport_error_) {
    result = BusStatus::kError;
  } else if (fresh == 0) {
    result = BusStatus::kTimeout;
  } else if (ok_count < joints_) {
    result = BusStatus::kPartial;
  }
  if (result == BusStatus::kTimeout) ++counters_.timeout_cycles;
  if (result == BusStatus::kPartial) ++counters_.partial_cycles;
  closed_ = false;
  transport_error_ = false;
  latest_ = state;
  latest_status_ = result == BusStatus::kOk || result == BusStatus::kPartial ? result : BusStatus::kPartial;
  have_latest_ = true;
  return result;
}

BusStatus SocketCanBus::activate() noexcept {
  clear_faults();
  // The drives answer the enable frame with their state: the next read() collects those answers.
  return send_special(SpecialCommand::kEnable, -1);
}

BusStatus SocketCanBus::deactivate() noexcept {
  JointState last;
  // The answer to the last command first (the RT loop's last write is never read back), so that
  // it counts as that cycle's answer and not as a late reply; then the disable frames and theirs.
  // Not RT: up to 0.5 s each (a read returns as soon as every joint answered; a simulated plant
  // behind the drives may take a while for its last step), so dead drives cost at most 1 s here.
  if (collecting_) read(last, monotonic_ns() + 500'000'000);
  const BusStatus st = send_special(SpecialCommand::kDisable, -1);
  read(last, monotonic_ns() + 500'000'000);
  return st;
}

}  // namespace lsps::hal::can
