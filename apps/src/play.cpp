#include <atomic>
#include <chrono>
#include <thread>

#include "lsps/apps/commands.hpp"
#include "lsps/apps/policy_file.hpp"
#include "lsps/apps/rt_thread.hpp"
#include "lsps/apps/train.hpp"

namespace lsps::apps {

PlayReport play(const PlayOptions& o) {
  Settings s = o.settings;
  try {
    validate(s);
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  }
  if (o.episodes < 1) throw CommandError(kExitUsage, "--episodes must be >= 1");
  PolicyFile pf;
  try {
    pf = read_policy_file(o.policy);
    check_policy_fits(pf, o.policy.string(), s.run.task, task_joints(s), s.policy.features);
  } catch (const std::exception& e) {
    throw CommandError(kExitUsage, e.what());
  }
  TaskRig rig;
  try {
    rig = o.rig_factory ? o.rig_factory(s) : make_rig(s);
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  } catch (const std::exception& e) {
    throw CommandError(kExitBackend, std::string("cannot start the ") + s.run.backend + " backend: " + e.what());
  }
  auto state = std::make_unique<hal::JointState>();
  require_live_bus(*rig.bus, s, *state);

  auto params = std::make_unique<Executor::ParamsChannel>();
  auto rollouts = std::make_unique<Executor::RolloutChannel>();
  auto metrics = std::make_unique<MetricsChannel>();
  auto exec = std::make_unique<Executor>();
  JointVector q0(rig.bus->joints());
  for (int j = 0; j < rig.bus->joints(); ++j) q0(j) = state->position_rad[static_cast<std::size_t>(j)];
  if (const rt::Status st = exec->init(*rig.model, *params, *rollouts, q0); !rt::ok(st))
    throw CommandError(kExitBackend, std::string("cannot start the executor: ") + rt::to_string(st));
  auto ep = std::make_unique<rt::EpisodeParams<Cap>>();
  ep->resize({static_cast<int>(pf.policy.mean.rows()), static_cast<int>(pf.policy.mean.cols()), 0});
  ep->theta = pf.policy.mean;
  ep->evaluation = true;
  ep->policy_version = pf.version;
  for (int k = 0; k < o.episodes; ++k) {
    ep->episode_id = static_cast<std::uint64_t>(k + 1);
    if (!params->try_push(*ep)) throw CommandError(kExitUsage, "too many episodes for one play");
  }

  RtThreadConfig rtc;
  rtc.steady_clock = s.rt.clock == "steady";
  rtc.period_ns = static_cast<std::int64_t>(std::llround(1e9 / s.rt.control_rate_hz));
  rtc.read_budget_fraction = s.rt.read_budget_fraction;
  rtc.lockstep_timeout_ns = static_cast<std::int64_t>(s.rt.bus_timeout_s * 1e9);
  rtc.request_realtime = rtc.steady_clock && s.rt.fifo_priority > 0;
  rtc.realtime.fifo_priority = s.rt.fifo_priority;
  rtc.realtime.cpu = s.rt.cpu;
  rtc.realtime.lock_memory = s.rt.lock_memory;
  std::atomic<bool> stop{false}, abort{false};
  PlayReport rep;
  rep.rt.clock = s.rt.clock;
  rep.rt.control_rate_hz = s.rt.control_rate_hz;
  std::thread rt_thread([&] { run_rt_thread(rtc, *rig.bus, *rig.task, *exec, *metrics, stop, abort, rep.rt); });
  int received = 0;
  while (received < o.episodes) {
    if (rt::RolloutRecord<Cap>* r = rollouts->try_peek()) {
      rep.returns.push_back(r->total_return());
      rollouts->release();
      ++received;
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }
  stop.store(true);
  rt_thread.join();
  while (EpisodeMetrics* m = metrics->try_peek()) {
    rep.metrics.clear();
    for (int k = 0; k < m->count && k < static_cast<int>(rig.metric_names.size()); ++k)
      rep.metrics.emplace_back(rig.metric_names[static_cast<std::size_t>(k)], m->values[k]);
    metrics->release();
  }
  if (!o.filmstrip.empty()) {
    if (!rig.filmstrip)
      throw CommandError(kExitUsage, "task " + s.run.task + " on backend " + s.run.backend + " has no filmstrip renderer");
    try {
      rig.filmstrip(pf.policy.mean, o.filmstrip);
    } catch (const std::exception& e) {
      throw CommandError(kExitRun, std::string("filmstrip: ") + e.what());
    }
  }
  return rep;
}

}  // namespace lsps::apps
