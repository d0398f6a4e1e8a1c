#include "lsps/run/summary.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "lsps/hal/control_task.hpp"
#include "lsps/learner/logged_episode.hpp"
#include "lsps/learner/store/atomic_file.hpp"

namespace lsps::run {
namespace {

static_assert(std::string_view(hal::kSuccessMetric) == std::string_view(learner::kSuccessMetricName),
              "the learner reads a task's success under the hal's metric name");

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

FirstSuccess find_first_success(const std::vector<learner::IterationPoint>& history) {
  for (const learner::IterationPoint& p : history)
    if (learner::metrics_say_success(p.eval_metrics)) return FirstSuccess{true, p.iteration, p.rollouts, p.wall_s};
  return FirstSuccess{};
}

std::string summary_json(const RunSummary& s) {
  nlohmann::json j;
  j["command"] = s.command;
  j["task"] = s.task;
  j["algorithm"] = s.algorithm;
  j["backend"] = s.backend;
  j["finished"] = s.finished;
  j["sessions"] = s.sessions;
  j["wall_s"] = s.wall_s;
  j["run_wall_s"] = s.run_wall_s;
  j["iterations_done"] = s.iterations_done;
  j["replayed_episodes"] = s.replayed_episodes;
  j["dropped_tail_bytes"] = s.dropped_tail_bytes;
  j["damaged_regions"] = s.damaged_regions;
  j["salvaged_records"] = s.salvaged_records;
  j["first_eval_return"] = finite_or_null(s.first_eval_return);
  j["final_eval_return"] = finite_or_null(s.final_eval_return);
  j["best_return"] = finite_or_null(s.best_return);
  for (const auto& [n, v] : s.final_metrics) j["final_metrics"][n] = finite_or_null(v);
  // Time to skill: null until the task's success metric says the mean policy succeeded.
  j["first_success"] = nullptr;
  if (s.first_success.reached)
    j["first_success"] = {{"iteration", s.first_success.iteration},
                          {"rollouts", s.first_success.rollouts},
                          {"wall_s", s.first_success.wall_s}};
  auto& c = j["learner"];
  c["episodes"] = s.counters.episodes;
  c["samples_used"] = s.counters.samples_used;
  c["rejected_nonfinite_reward"] = s.counters.rejected_nonfinite;
  c["rejected_aborted"] = s.counters.rejected_aborted;
  c["update_failures"] = s.counters.update_failures;
  c["guard_rejections"] = s.counters.guard_rejections;
  for (const auto& [n, v] : s.learner_counters) c[n] = v;
  const RtReport& r = s.rt;
  auto& t = j["rt"];
  t["clock"] = r.clock;
  t["control_rate_hz"] = r.control_rate_hz;
  t["realtime"] = r.realtime;
  t["ticks"] = r.ticks;
  t["deadline_misses"] = r.deadline_misses;
  t["missed_periods"] = r.missed_periods;
  t["wake_latency_ns"] = {{"min", r.latency_min_ns}, {"mean", r.latency_mean_ns},
                          {"p99", r.latency_p99_us * 1000.0}, {"p99_9", r.latency_p999_us * 1000.0},
                          {"max", r.latency_max_ns}};
  t["learner_late_ticks"] = r.learner_late_ticks;
  t["rollout_backpressure_ticks"] = r.rollout_backpressure_ticks;
  t["params_rejected"] = r.params_rejected;
  t["episodes_started"] = r.episodes_started;
  t["episodes_completed"] = r.episodes_completed;
  t["episodes_aborted"] = r.episodes_aborted;
  t["fault_ticks"] = r.fault_ticks;
  t["position_clamps"] = r.position_clamps;
  t["velocity_clamps"] = r.velocity_clamps;
  t["nonfinite_actions"] = r.nonfinite_actions;
  t["nonfinite_rewards"] = r.nonfinite_rewards;
  t["bus_timeouts"] = r.bus_timeouts;
  t["bus_errors"] = r.bus_errors;
  t["bus_partial"] = r.bus_partial;
  t["rt_heap_allocations"] = r.rt_heap_allocations;
  t["loop_runs"] = r.loop_runs;
  t["reactivations"] = r.reactivations;
  t["reactivation_failures"] = r.reactivation_failures;
  for (const auto& [n, v] : s.bus_counters) j["bus"][n] = v;
  if (s.transfer.workers > 0) {
    auto& w = j["workers"];
    w["ranks"] = s.transfer.workers;
    w["episodes_sent"] = s.transfer.episodes_sent;
    w["results_received"] = s.transfer.results_received;
    w["bytes_to_workers"] = s.transfer.bytes_to_workers;
    w["bytes_from_workers"] = s.transfer.bytes_from_workers;
  }
  return j.dump(2) + "\n";
}

std::string summary_text(const RunSummary& s) {
  const RtReport& r = s.rt;
  char buf[4096];
  std::ostringstream out;
  std::snprintf(buf, sizeof buf,
                "lsps %s: task %s, algorithm %s, backend %s — %s\n"
                "  iterations done %d, episodes %llu (samples used %llu), rejected: %llu non-finite reward, "
                "%llu aborted; update failures %llu\n"
                "  return of the mean policy: first %.6g, final %.6g; best episode %.6g\n"
                "  wall time: this session %.2f s, whole run %.2f s (%d session(s), %llu episodes replayed, "
                "%llu torn bytes dropped)\n",
                s.command.c_str(), s.task.c_str(), s.algorithm.c_str(), s.backend.c_str(),
                s.finished ? "finished" : "NOT finished", s.iterations_done,
                static_cast<unsigned long long>(s.counters.episodes),
                static_cast<unsigned long long>(s.counters.samples_used),
                static_cast<unsigned long long>(s.counters.rejected_nonfinite),
                static_cast<unsigned long long>(s.counters.rejected_aborted),
                static_cast<unsigned long long>(s.counters.update_failures), s.first_eval_return,
                s.final_eval_return, s.best_return, s.wall_s, s.run_wall_s, s.sessions,
                static_cast<unsigned long long>(s.replayed_episodes),
                static_cast<unsigned long long>(s.dropped_tail_bytes));
  out << buf;
  if (!s.final_metrics.empty()) {
    out << "  final metrics:";
    for (const auto& [n, v] : s.final_metrics) {
      std::snprintf(buf, sizeof buf, " %s=%.6g", n.c_str(), v);
      out << buf;
    }
    out << '\n';
  }
  if (s.first_success.reached) {
    std::snprintf(buf, sizeof buf,
                  "  time to skill: first successful mean policy after %d rollouts (update %d), %.1f s of run wall time\n",
                  s.first_success.rollouts, s.first_success.iteration, s.first_success.wall_s);
    out << buf;
  } else {
    out << "  time to skill: no successful mean policy (or the task reports no success metric)\n";
  }
  std::snprintf(buf, sizeof buf,
                "RT thread (%s clock, %.1f Hz; %s):\n"
                "  ticks %llu, deadline misses %llu (missed periods %llu)\n"
                "  wake-up latency: min %.1f us, mean %.1f us, p99 %.0f us, p99.9 %.0f us, max %.1f us\n"
                "  learner late %llu ticks, rollout back-pressure %llu ticks, params rejected %llu\n"
                "  episodes started %llu, completed %llu, aborted %llu; fault ticks %llu\n"
                "  clamps: position %llu, velocity %llu; non-finite actions %llu, rewards %llu\n"
                "  bus: timeouts %llu, errors %llu, partial %llu\n"
                "  heap allocations in the RT thread: %llu%s\n",
                r.clock.c_str(), r.control_rate_hz, r.realtime.c_str(),
                static_cast<unsigned long long>(r.ticks), static_cast<unsigned long long>(r.deadline_misses),
                static_cast<unsigned long long>(r.missed_periods), static_cast<double>(r.latency_min_ns) / 1e3,
                r.latency_mean_ns / 1e3, r.latency_p99_us, r.latency_p999_us,
                static_cast<double>(r.latency_max_ns) / 1e3, static_cast<unsigned long long>(r.learner_late_ticks),
                static_cast<unsigned long long>(r.rollout_backpressure_ticks),
                static_cast<unsigned long long>(r.params_rejected),
                static_cast<unsigned long long>(r.episodes_started),
                static_cast<unsigned long long>(r.episodes_completed),
                static_cast<unsigned long long>(r.episodes_aborted), static_cast<unsigned long long>(r.fault_ticks),
                static_cast<unsigned long long>(r.position_clamps), static_cast<unsigned long long>(r.velocity_clamps),
                static_cast<unsigned long long>(r.nonfinite_actions),
                static_cast<unsigned long long>(r.nonfinite_rewards), static_cast<unsigned long long>(r.bus_timeouts),
                static_cast<unsigned long long>(r.bus_errors), static_cast<unsigned long long>(r.bus_partial),
                static_cast<unsigned long long>(r.rt_heap_allocations),
                r.rt_heap_allocations == 0 ? " (ok)" : " (VIOLATION: must be 0)");
  out << buf;
  return out.str();
}

void write_summary(const std::filesystem::path& dir, const RunSummary& s) {
  learner::store::write_file_atomically(dir / "summary.json", summary_json(s));
  learner::store::write_file_atomically(dir / "summary.txt", summary_text(s));
}

}  // namespace lsps::run
