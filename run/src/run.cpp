#include "lsps/run/run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <nlohmann/json.hpp>
#include <thread>

#include "lsps/hal/clock.hpp"
#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/crash_point.hpp"
#include "lsps/learner/store/learning_curve.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/learner/store/rollout_log.hpp"
#include "lsps/learner/store/run_folder.hpp"
#include "lsps/run/progress.hpp"
#include "rt_thread.hpp"

namespace fs = std::filesystem;

namespace lsps::run {

namespace store = learner::store;

namespace {

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int previous_sessions(const fs::path& dir) {
  try {
    const auto j = nlohmann::json::parse(store::read_whole_file(dir / "summary.json"));
    return j.value("sessions", 1);
  } catch (...) {
    return 1;
  }
}

}  // namespace

struct Run::State {
  Rig& rig;
  RunOptions opt;
  fs::path dir;
  std::unique_ptr<store::FolderLock> lock;
  std::unique_ptr<store::DiskReserve> reserve;  // given back when a write fails (full disk)
  std::unique_ptr<learner::LearningSession> session;
  std::unique_ptr<store::EventLog> events;
  std::unique_ptr<ProgressLine> progress;
  std::unique_ptr<store::RolloutLogWriter> log;
  // Preallocated before the RT side starts; the RT side touches nothing else of the run.
  std::unique_ptr<hal::RunExecutor::ParamsChannel> params;
  std::unique_ptr<hal::RunExecutor::RolloutChannel> rollouts;
  std::unique_ptr<hal::MetricsChannel> metrics;
  std::unique_ptr<hal::RunExecutor> exec;
  std::deque<hal::EpisodeMetrics> pending_metrics;
  learner::EpisodesInFlight in_flight;  // Θ, Z, E and the plan of the episodes sent and not yet back
  RunSummary summary;
  double t0 = 0.0;
  double prior_wall_s = 0.0;
  std::uint64_t samples_before = 0;
  bool started = false;
  bool finished = false;

  State(Rig& r, const RunOptions& o) : rig(r), opt(o), dir(o.folder) {}

  // A write fails: the disk may be full, so the reserve goes, and the lines that tell of the
  // failure (events.log, curve.csv, summary.json) find room.
  void give_back_reserve(const std::string& cause) {
    if (reserve && reserve->release())
      events->line("disk: the run folder's reserve was given back after: " + cause);
  }

  void note(const std::string& text) {
    if (events->line(text)) return;
    give_back_reserve("cannot write " + (dir / store::kEventsFile).string());
    events->line(text);
  }

  // One of the writes at the end of a session: tried again once after the reserve is given back;
  // the first failure is kept in `first_error`, and the other writes still happen.
  template <class Write>
  void write_at_end(Write&& write, std::string& first_error) {
    try {
      write();
      return;
    } catch (const std::exception& e) {
      const bool freed = reserve && reserve->held();
      give_back_reserve(e.what());
      if (freed) {
        try {
          write();
          return;
        } catch (const std::exception& again) {
          if (first_error.empty()) first_error = again.what();
          return;
        }
      }
      if (first_error.empty()) first_error = e.what();
    }
  }

  void save_policy() {
    const store::PolicyFile p = store::policy_snapshot(session->learner(), opt.task_name, opt.algorithm_name);
    store::write_policy_file(store::policy_path(dir, p.version), p);
    store::crash_point("policy-numbered");
    store::write_policy_file(dir / store::kLatestPolicyFile, p);
    store::crash_point("policy-latest");
  }

  void fill_results() {
    RunSummary& sum = summary;
    sum.counters = session->counters();
    sum.learner_counters = session->learner().counters();
    sum.iterations_done = session->round();
    const auto& h = session->history();
    sum.first_eval_return = h.empty() ? std::nan("") : h.front().eval_return;
    sum.final_eval_return = std::nan("");
    sum.final_metrics.clear();
    for (auto it = h.rbegin(); it != h.rend(); ++it) {
      if (std::isfinite(it->eval_return)) {
        sum.final_eval_return = it->eval_return;
        sum.final_metrics = it->eval_metrics;
        break;
      }
    }
    sum.best_return = session->best_return();
    sum.first_success = find_first_success(h);
  }

  // The metrics of episode `id` from the RT side (they are published in the tick that closes the
  // episode, right after its record; waits up to 1 s for a slow publisher).
  bool find_metrics(std::uint64_t id, hal::EpisodeMetrics& out) {
    const double give_up = steady_s() + 1.0;
    for (;;) {
      while (hal::EpisodeMetrics* m = metrics->try_peek()) {
        pending_metrics.push_back(*m);
        metrics->release();
      }
      for (auto it = pending_metrics.begin(); it != pending_metrics.end(); ++it)
        if (it->episode_id == id) {
          out = *it;
          pending_metrics.erase(it);
          return true;
        }
      if (steady_s() > give_up) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
  }
};

Run::Run(Rig& rig, std::unique_ptr<learner::Learner> learner, const RunOptions& options)
    : s_(std::make_unique<State>(rig, options)) {
  State& s = *s_;
  try {
    validate_rig(rig);
  } catch (const std::exception& e) {
    throw RunError(ErrorKind::kSettings, e.what());
  }
  if (!learner) throw RunError(ErrorKind::kSettings, "no learner");
  if (options.iterations < 1) throw RunError(ErrorKind::kSettings, "iterations must be >= 1");
  const fs::path& dir = s.dir;
  // A resume of a folder killed before its first rollout was logged (no log yet: right after
  // settings.toml was written) starts that run afresh, in that folder.
  bool resume = options.resume && fs::exists(dir / store::kRolloutLogFile);
  if (options.resume && !resume) {
    std::error_code ec;
    fs::create_directories(dir / store::kPolicyDir, ec);
    if (ec) throw RunError(ErrorKind::kRun, "cannot create " + (dir / store::kPolicyDir).string() + ": " + ec.message());
  } else if (!options.resume) {
    std::error_code ec;
    if (fs::exists(dir / store::kRolloutLogFile) || fs::exists(dir / store::kSettingsFile))
      throw RunError(ErrorKind::kSettings, "run folder " + dir.string() +
                                               " already holds a run: continue it with --resume, or choose another --out");
    fs::create_directories(dir / store::kPolicyDir, ec);
    if (ec) throw RunError(ErrorKind::kRun, "cannot create run folder " + dir.string() + ": " + ec.message());
  }
  try {
    s.lock = std::make_unique<store::FolderLock>(dir);
  } catch (const std::exception& e) {
    throw RunError(ErrorKind::kRun, e.what());
  }
  try {
    s.session = std::make_unique<learner::LearningSession>(std::move(learner), options.iterations, options.evaluate,
                                                           options.seed, options.sample_order);
  } catch (const std::exception& e) {
    throw RunError(ErrorKind::kSettings, std::string("cannot build the learning session: ") + e.what());
  }
  s.summary.command = "train";
  s.summary.task = options.task_name;
  s.summary.algorithm = options.algorithm_name;
  s.summary.backend = options.backend_name;
  s.events = std::make_unique<store::EventLog>(dir / store::kEventsFile);
  s.progress = std::make_unique<ProgressLine>(stderr, options.quiet);
  try {
    s.reserve = std::make_unique<store::DiskReserve>(dir);
  } catch (const std::exception& e) {
    s.events->line(std::string("run refused: ") + e.what());
    throw RunError(ErrorKind::kRun, std::string("cannot ") + (resume ? "resume " : "start ") + dir.string() + ": " +
                                        e.what() + " (is the disk full?)");
  }
  try {
    if (resume) {
      // The settings in force (a resume may extend the iterations): the next resume reads these.
      if (!options.settings_text.empty()) store::write_file_atomically(dir / store::kSettingsFile, options.settings_text);
      const store::RolloutLogScan scan = store::scan_rollout_log(dir / store::kRolloutLogFile);
      // The intact records before the first damage replay the run bit-exactly. Intact records
      // after a damaged one were learned from it (their policies came from an update that saw it),
      // so they cannot be replayed; they are kept, byte for byte, in a salvage log beside the run
      // (lsps update and analysis read them), never deleted.
      if (scan.prefix_records < scan.episodes.size()) {
        const std::uint64_t at = scan.valid_bytes;
        const fs::path salvage = dir / ("rollouts.salvaged-" + std::to_string(at) + ".lsrl");
        const std::size_t kept = store::copy_intact_records(dir / store::kRolloutLogFile, scan, at, salvage);
        s.summary.salvaged_records = kept;
        const std::string text = "resume: damaged record at byte " + std::to_string(at) + " (" + scan.tail_problem +
                                 "); " + std::to_string(scan.damaged.size()) + " damaged region(s); the " +
                                 std::to_string(kept) + " intact records after it are kept in " +
                                 salvage.filename().string() + " (not replayed: they depend on the lost record)";
        s.events->line(text);
        s.progress->message("lsps: " + text);
      }
      for (std::size_t k = 0; k < scan.prefix_records; ++k) {
        learner::LoggedEpisode e = scan.episodes[k];
        const learner::LearningSession::Event ev = s.session->replay(e);
        if (ev.continued_after_restore) {
          s.events->line("resume: " + ev.message);
          s.progress->message("lsps: " + ev.message);
        }
        s.prior_wall_s = e.wall_s;
      }
      s.summary.damaged_regions = scan.damaged.size();
      s.summary.replayed_episodes = scan.prefix_records;
      s.summary.dropped_tail_bytes = scan.dropped_bytes;
      s.summary.sessions = previous_sessions(dir) + 1;
      s.log = std::make_unique<store::RolloutLogWriter>(
          store::RolloutLogWriter::append_after(dir / store::kRolloutLogFile, scan.valid_bytes));
      s.events->line("resume: replayed " + std::to_string(scan.prefix_records) + " episodes (" +
                     std::to_string(s.session->round()) + " updates)" +
                     (scan.dropped_bytes ? "; dropped " + std::to_string(scan.dropped_bytes) +
                                               " bytes of a torn tail (" + scan.tail_problem + ")"
                                         : std::string("; the log ended cleanly")));
      if (!options.quiet)
        s.progress->message("lsps: resuming " + dir.string() + ": " + std::to_string(scan.prefix_records) +
                            " episodes replayed, " + std::to_string(s.session->round()) + " updates" +
                            (scan.dropped_bytes ? ", torn tail of " + std::to_string(scan.dropped_bytes) + " bytes dropped"
                                                : ""));
      // Always: a kill between policies/policy-N and policy.lsps leaves policy.lsps one version
      // behind; the replayed learner is the truth, and both writes are atomic and idempotent.
      s.save_policy();
    } else {
      if (options.resume) s.events->line("resume: no rollout was logged yet; the run starts afresh");
      if (!options.settings_text.empty()) store::write_file_atomically(dir / store::kSettingsFile, options.settings_text);
      store::crash_point("settings");
      s.log = std::make_unique<store::RolloutLogWriter>(store::RolloutLogWriter::create(dir / store::kRolloutLogFile));
      store::crash_point("log-created");
      s.save_policy();
      s.events->line("new run: task " + options.task_name + ", algorithm " + options.algorithm_name + ", backend " +
                     options.backend_name);
    }
  } catch (const RunError&) {
    throw;
  } catch (const std::exception& e) {
    throw RunError(ErrorKind::kRun, (resume ? "cannot resume " : "cannot start ") + dir.string() + ": " + e.what());
  }
  s.fill_results();
  write_summary(dir, s.summary);

  s.params = std::make_unique<hal::RunExecutor::ParamsChannel>();
  s.rollouts = std::make_unique<hal::RunExecutor::RolloutChannel>();
  s.metrics = std::make_unique<hal::MetricsChannel>();
  s.exec = std::make_unique<hal::RunExecutor>();
  control_step_ = std::make_unique<hal::ControlStep>(*rig.task, *s.exec, *s.metrics);
}

Run::~Run() = default;

void Run::start(const hal::JointState& now) {
  State& s = *s_;
  start_executor(*s.exec, *s.rig.model, *s.params, *s.rollouts, now);
  start_remote();  // the rest is what a run without a local executor does too
}

void Run::start_remote() {
  State& s = *s_;
  s.t0 = steady_s();
  s.samples_before = s.session->counters().samples_used;
  s.started = true;
  // The first episodes, before the RT side's first tick.
  learner_poll();
}

Run::RemoteEpisodes Run::remote() { return RemoteEpisodes{*s_->params, *s_->rollouts, *s_->metrics}; }

bool Run::learner_poll() {
  State& s = *s_;
  if (!s.started || s.finished) return false;
  bool busy = false;
  try {
    while (rt::RolloutRecord<Cap>* rec = s.rollouts->try_peek()) {
      busy = true;
      learner::LoggedEpisode e = learner::from_record(
          s.in_flight.take(rec->episode_id), *rec, rec->evaluation ? learner::EpisodeKind::kEvaluation : learner::EpisodeKind::kSample);
      s.rollouts->release();
      hal::EpisodeMetrics m;
      if (e.completed && s.find_metrics(e.episode_id, m))
        for (int k = 0; k < m.count && k < static_cast<int>(s.rig.metric_names.size()); ++k)
          e.metrics.emplace_back(s.rig.metric_names[static_cast<std::size_t>(k)], m.values[k]);
      e.wall_s = s.prior_wall_s + (steady_s() - s.t0);
      const learner::LearningSession::Event ev = s.session->accept(e);
      s.log->append(e);
      store::crash_point("log-append");
      if (ev.rejected) {
        s.events->line(ev.message);
        s.progress->message("lsps: " + ev.message);
      }
      if (ev.guard_rejected) {
        if (ev.guard_restored) s.save_policy();
        s.events->line(ev.message);
        s.progress->message("lsps: " + ev.message);
      }
      if (ev.updated) {
        s.log->sync();
        if (ev.update_ok) {
          s.save_policy();
        } else {
          s.events->line(ev.message);
          s.progress->message("lsps: " + ev.message);
        }
      }
      if (ev.updated || ev.evaluation_recorded) {
        store::write_curve_csv(s.dir, s.session->history(), s.rig.metric_names);
        store::crash_point("curve");
        const double elapsed = std::max(1e-9, steady_s() - s.t0);
        const double rate = static_cast<double>(s.session->counters().samples_used - s.samples_before) / elapsed;
        const learner::IterationPoint& p = s.session->history()[static_cast<std::size_t>(s.session->round())];
        if (!ev.updated || !s.opt.evaluate) {
          s.progress->update(p, s.opt.iterations, rate);
          if (s.opt.on_iteration) s.opt.on_iteration(p);
        }
      }
    }
    if (s.session->done()) return busy;
    // Keep the RT side supplied: publish every episode that can be decided now.
    while (rt::EpisodeParams<Cap>* slot = s.params->try_claim()) {
      if (!s.session->next_episode(*slot)) break;
      // The tick runs planned rows: T × D × P multiply-adds here, none in the RT thread.
      if (const rt::Status st = slot->plan_actions(s.rig.model->features); !rt::ok(st))
        throw RunError(ErrorKind::kRun, "episode " + std::to_string(slot->episode_id) +
                                            ": its actions could not be planned: " + rt::to_string(st));
      s.in_flight.sent(*slot);
      s.params->publish();
      busy = true;
    }
  } catch (const RunError&) {
    throw;
  } catch (const std::exception& e) {
    s.give_back_reserve(e.what());  // the session ends here; what reports it needs room
    throw RunError(ErrorKind::kRun, e.what());
  }
  return busy;
}

bool Run::done() const { return s_->session->done(); }

void Run::note(const std::string& text) { s_->note(text); }

void Run::skip_plot() { s_->opt.plot = false; }

const learner::LearningSession& Run::session() const { return *s_->session; }
const RunOptions& Run::options() const { return s_->opt; }

RunSummary Run::finish(const RtReport* rt) {
  State& s = *s_;
  s.finished = true;
  RunSummary& sum = s.summary;
  if (rt != nullptr) {
    sum.rt = *rt;
  } else {
    sum.rt = RtReport{};
    sum.rt.clock = "host";
    sum.rt.realtime = "the host's own RT thread";
    fill_counters(*control_step_, sum.rt);
  }
  std::string write_error;
  if (s.log) s.write_at_end([&] { s.log->sync(); }, write_error);
  if (s.rig.bus_counters) sum.bus_counters = s.rig.bus_counters();
  sum.wall_s = s.started ? steady_s() - s.t0 : 0.0;
  sum.run_wall_s = s.prior_wall_s + sum.wall_s;
  sum.finished = s.session->done();
  s.fill_results();
  s.write_at_end([&] { store::write_curve_csv(s.dir, s.session->history(), s.rig.metric_names); }, write_error);
  s.progress->finish();
  if (s.opt.plot && write_error.empty()) {
    std::string plot_error;
    if (!store::plot_curve(s.dir / store::kCurveCsvFile, s.dir / store::kCurvePngFile,
                           s.opt.task_name + " / " + s.opt.algorithm_name, s.rig.metric_names, s.rig.primary_metric,
                           plot_error))
      s.progress->message("lsps: warning: no curve.png: " + plot_error);
  }
  s.note("session finished: " + std::to_string(s.session->round()) + " updates, " +
         std::to_string(s.session->counters().episodes) + " episodes");
  s.write_at_end([&] { write_summary(s.dir, sum); }, write_error);
  if (!write_error.empty()) {
    s.note("results not all written: " + write_error);
    throw RunError(ErrorKind::kRun, "the run's results could not all be written: " + write_error +
                                        "; the rollout log holds every episode logged, resume with --resume");
  }
  return sum;
}

void require_live_bus(hal::JointBus& bus, double timeout_s, const std::string& backend_hint, hal::JointState& state) {
  const auto timeout_ns = static_cast<std::int64_t>(timeout_s * 1e9);
  const hal::BusStatus st = bus.read(state, hal::monotonic_ns() + timeout_ns);
  if (st == hal::BusStatus::kTimeout || st == hal::BusStatus::kClosed || st == hal::BusStatus::kError) {
    char ms[32];
    std::snprintf(ms, sizeof ms, "%.0f ms", timeout_s * 1e3);
    throw RunError(ErrorKind::kBackend, std::string("the bus is silent: no joint answered within ") + ms + " " +
                                            backend_hint + " (bus status: " + hal::to_string(st) + ")");
  }
  if (state.joints != bus.joints())
    throw RunError(ErrorKind::kBackend, "the bus reports " + std::to_string(state.joints) + " joints, expected " +
                                            std::to_string(bus.joints()));
}

}  // namespace lsps::run
