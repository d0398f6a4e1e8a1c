#include "lsps/run/rollout_worker.hpp"

#include <chrono>
#include <deque>
#include <mutex>
#include <thread>

#include "lsps/run/error.hpp"
#include "lsps/run/run.hpp"
#include "rt_supervisor.hpp"
#include "rt_thread.hpp"

namespace lsps::run {
namespace {

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

struct RolloutWorker::State {
  Rig& rig;
  RunOptions opt;
  // Preallocated before the RT side starts; the RT side touches nothing else.
  std::unique_ptr<hal::RunExecutor::ParamsChannel> params = std::make_unique<hal::RunExecutor::ParamsChannel>();
  std::unique_ptr<hal::RunExecutor::RolloutChannel> rollouts = std::make_unique<hal::RunExecutor::RolloutChannel>();
  std::unique_ptr<hal::MetricsChannel> metrics = std::make_unique<hal::MetricsChannel>();
  std::unique_ptr<hal::RunExecutor> exec = std::make_unique<hal::RunExecutor>();
  std::unique_ptr<hal::ControlStep> step;
  std::deque<hal::EpisodeMetrics> pending_metrics;
  hal::EpisodeMetrics current_metrics{};
  std::uint64_t metrics_wait_id = 0;  // the record whose metrics are awaited, since when
  double metrics_wait_since_s = 0.0;
  std::atomic<bool> stop{false}, abort{false}, loop_ended{false};
  std::thread supervisor;
  mutable std::mutex failure_mutex;  // the supervisor writes `failure` once, the caller reads it
  std::string failure;
  RtReport report;
  bool activated = false;

  State(Rig& r, const RunOptions& o) : rig(r), opt(o) {}
};

RolloutWorker::RolloutWorker(Rig& rig, const RunOptions& options) : s_(std::make_unique<State>(rig, options)) {
  if (!rig.bus) throw RunError(ErrorKind::kSettings, "a rollout worker needs a rig with a bus");
  try {
    validate_rig(rig);
  } catch (const std::exception& e) {
    throw RunError(ErrorKind::kSettings, e.what());
  }
  s_->step = std::make_unique<hal::ControlStep>(*rig.task, *s_->exec, *s_->metrics);
}

RolloutWorker::~RolloutWorker() {
  try {
    stop();
  } catch (...) {
  }
}

void RolloutWorker::start() {
  State& s = *s_;
  if (const hal::BusStatus st = s.rig.bus->activate(); st != hal::BusStatus::kOk)
    throw RunError(ErrorKind::kBackend, std::string("cannot activate the ") + s.opt.backend_name + " bus (" +
                                            hal::to_string(st) + ")");
  s.activated = true;
  const std::string hint = s.opt.bus_hint.empty() ? "on the " + s.opt.backend_name + " bus" : s.opt.bus_hint;
  auto now = std::make_unique<hal::JointState>();
  require_live_bus(*s.rig.bus, s.opt.loop.bus_timeout_s, hint, *now);
  start_executor(*s.exec, *s.rig.model, *s.params, *s.rollouts, *now);
  s.supervisor = std::thread([&s] {
    std::string why;
    try {
      why = supervise_rt_loop(s.opt, *s.rig.bus, *s.step, s.stop, s.abort, s.report);
    } catch (const std::exception& e) {
      why = e.what();
    }
    {
      std::lock_guard<std::mutex> lock(s.failure_mutex);
      s.failure = why;
    }
    s.loop_ended.store(true);
  });
}

RolloutWorker::EpisodeParams* RolloutWorker::claim() { return s_->params->try_claim(); }

rt::Status RolloutWorker::submit() {
  State& s = *s_;
  EpisodeParams* slot = s.params->try_claim();
  if (slot == nullptr) return rt::Status::kInvalidSize;
  const rt::Status st = slot->plan_actions(s.rig.model->features);
  if (rt::ok(st)) s.params->publish();
  return st;
}

const RolloutWorker::RolloutRecord* RolloutWorker::peek_finished(const hal::EpisodeMetrics*& metrics) {
  State& s = *s_;
  metrics = nullptr;
  RolloutRecord* rec = s.rollouts->try_peek();
  if (rec == nullptr) return nullptr;
  if (rec->completed) {
    while (hal::EpisodeMetrics* m = s.metrics->try_peek()) {
      s.pending_metrics.push_back(*m);
      s.metrics->release();
    }
    while (!s.pending_metrics.empty() && s.pending_metrics.front().episode_id < rec->episode_id)
      s.pending_metrics.pop_front();  // of an episode that was dropped
    if (!s.pending_metrics.empty() && s.pending_metrics.front().episode_id == rec->episode_id) {
      s.current_metrics = s.pending_metrics.front();
      s.pending_metrics.pop_front();
      metrics = &s.current_metrics;
      s.metrics_wait_id = 0;
    } else {
      // The tick that closes an episode publishes its record, then its metrics: not here yet. A
      // metrics channel that was full (counted by the step as metrics_dropped) never brings them:
      // after a second the record goes without, as run::Run does.
      const double now = steady_s();
      if (s.metrics_wait_id != rec->episode_id) {
        s.metrics_wait_id = rec->episode_id;
        s.metrics_wait_since_s = now;
      }
      if (now - s.metrics_wait_since_s < 1.0) return nullptr;
      s.metrics_wait_id = 0;
    }
  }
  return rec;
}

void RolloutWorker::release_finished() { s_->rollouts->release(); }

std::string RolloutWorker::failure() const {
  if (!s_->loop_ended.load()) return "";
  std::lock_guard<std::mutex> lock(s_->failure_mutex);
  return s_->failure;
}

RtReport RolloutWorker::stop() {
  State& s = *s_;
  s.stop.store(true, std::memory_order_release);
  if (s.supervisor.joinable()) s.supervisor.join();
  if (s.activated) {
    s.rig.bus->deactivate();
    s.activated = false;
  }
  return s.report;
}

}  // namespace lsps::run
