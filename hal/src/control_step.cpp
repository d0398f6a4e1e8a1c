#include "lsps/hal/control_step.hpp"

namespace lsps::hal {

rt::TickStatus ControlStep::step(const JointState& state, BusStatus read_status, JointCommand& cmd) noexcept {
  ++counters_.ticks;
  switch (read_status) {
    case BusStatus::kOk: break;
    case BusStatus::kPartial: ++counters_.bus_partial; break;
    case BusStatus::kTimeout: ++counters_.bus_timeouts; break;
    default: ++counters_.bus_errors; break;
  }
  const int joints = state.joints;
  // Fixed-capacity vectors: resizing within the capacity never allocates.
  q_meas_.resize(joints);
  q_cmd_.resize(joints);
  const bool joints_ok = !state.any_fault() && read_status != BusStatus::kError && read_status != BusStatus::kClosed;
  for (int j = 0; j < joints; ++j) q_meas_(j) = state.position_rad[static_cast<std::size_t>(j)];
  task_.observe(state);
  Reward reward{&task_};
  const rt::TickStatus ts = exec_.tick(q_meas_, joints_ok, reward, q_cmd_);
  if (ts == rt::TickStatus::kEpisodeStarted) task_.episode_started();
  if (ts == rt::TickStatus::kEpisodeDone) {
    if (EpisodeMetrics* m = metrics_.try_claim()) {
      m->episode_id = exec_.episode_id();
      m->count = task_.episode_metrics(m->values, kMaxMetrics);
      metrics_.publish();
    } else {
      ++counters_.metrics_dropped;
    }
    task_.episode_finished();
  }
  task_.fill_command(q_cmd_, cmd);
  return ts;
}

rt::TickStatus ControlStep::cycle(JointBus& bus, std::int64_t read_deadline_ns) noexcept {
  const BusStatus bs = bus.read(state_, read_deadline_ns);
  if (state_.joints != bus.joints()) state_.joints = bus.joints();
  const rt::TickStatus ts = step(state_, bs, cmd_);
  if (bus.write(cmd_) != BusStatus::kOk) ++counters_.write_errors;
  return ts;
}

}  // namespace lsps::hal
