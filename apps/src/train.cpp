#include "lsps/apps/train.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "lsps/apps/atomic_file.hpp"
#include "lsps/apps/learning_curve.hpp"
#include "lsps/apps/learning_session.hpp"
#include "lsps/apps/policy_file.hpp"
#include "lsps/apps/progress.hpp"
#include "lsps/apps/rollout_log.hpp"
#include "lsps/apps/rt_thread.hpp"
#include "lsps/hal/clock.hpp"

namespace fs = std::filesystem;

namespace lsps::apps {
namespace {

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One lsps per run folder at a time (an advisory lock held for the whole run).
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) {
    const fs::path p = dir / ".lock";
    fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw CommandError(kExitRun, "cannot create " + p.string());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      throw CommandError(kExitRun, "another lsps is running in " + dir.string());
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

class EventLog {
 public:
  explicit EventLog(const fs::path& path) : out_(path, std::ios::app) {}
  void line(const std::string& text) {
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", std::gmtime(&now));
    out_ << stamp << "Z " << text << '\n';
    out_.flush();
  }

 private:
  std::ofstream out_;
};

struct Channels {
  Executor::ParamsChannel params;
  Executor::RolloutChannel rollouts;
  MetricsChannel metrics;
};

void save_policy(const fs::path& dir, const LearningSession& session, const Settings& s) {
  const PolicyFile p = policy_snapshot(session.learner(), s);
  write_policy_file(policy_path(dir, p.version), p);
  write_policy_file(dir / kLatestPolicyFile, p);
}

void fill_results(RunSummary& sum, const LearningSession& session, const TaskRig& rig) {
  sum.counters = session.counters();
  sum.iterations_done = session.round();
  const auto& h = session.history();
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
  sum.best_return = session.best_return();
  (void)rig;
}

int previous_sessions(const fs::path& dir) {
  try {
    const auto j = nlohmann::json::parse(read_whole_file(dir / "summary.json"));
    return j.value("sessions", 1);
  } catch (...) {
    return 1;
  }
}

}  // namespace

fs::path policy_path(const fs::path& dir, std::uint64_t version) {
  char name[64];
  std::snprintf(name, sizeof name, "policy-%06" PRIu64 ".lsps", version);
  return dir / kPolicyDir / name;
}

void require_live_bus(hal::JointBus& bus, const Settings& s, hal::JointState& state) {
  const auto timeout_ns = static_cast<std::int64_t>(s.rt.bus_timeout_s * 1e9);
  const hal::BusStatus st = bus.read(state, hal::monotonic_ns() + timeout_ns);
  if (st == hal::BusStatus::kTimeout || st == hal::BusStatus::kClosed || st == hal::BusStatus::kError) {
    std::string where = s.run.backend == "can" ? "on " + s.can.interface + " (is lsps-drive-emu or the drive powered and running?)"
                                               : "from the simulated plant";
    char ms[32];
    std::snprintf(ms, sizeof ms, "%.0f ms", s.rt.bus_timeout_s * 1e3);
    throw CommandError(kExitBackend, std::string("the bus is silent: no joint answered within ") + ms + " " +
                                         where + " (bus status: " + hal::to_string(st) + ")");
  }
  if (state.joints != bus.joints())
    throw CommandError(kExitBackend, "the bus reports " + std::to_string(state.joints) + " joints, expected " +
                                         std::to_string(bus.joints()));
}

RunSummary train(const TrainOptions& opt) {
  const bool resuming = !opt.resume_dir.empty();
  Settings s;
  fs::path dir;
  try {
    if (resuming) {
      dir = opt.resume_dir;
      if (!fs::exists(dir / kSettingsFile))
        throw CommandError(kExitUsage, "cannot resume " + dir.string() + ": no " + kSettingsFile + " (not a run folder)");
      s = load_settings_file(dir / kSettingsFile);
      if (opt.extend_iterations > 0) s.run.iterations = opt.extend_iterations;
      s.run.output = dir.string();
    } else {
      s = opt.settings;
      dir = s.run.output;
    }
    validate(s);
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  }

  if (!resuming) {
    std::error_code ec;
    if (fs::exists(dir / kRolloutLogFile) || fs::exists(dir / kSettingsFile))
      throw CommandError(kExitUsage, "run folder " + dir.string() +
                                         " already holds a run: continue it with --resume, or choose another --out");
    fs::create_directories(dir / kPolicyDir, ec);
    if (ec) throw CommandError(kExitRun, "cannot create run folder " + dir.string() + ": " + ec.message());
  }
  FolderLock lock(dir);

  // The rig (plant / bus) and the learner.
  TaskRig rig;
  try {
    rig = opt.rig_factory ? opt.rig_factory(s) : make_rig(s);
  } catch (const CommandError&) {
    throw;
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  } catch (const std::exception& e) {
    throw CommandError(kExitBackend, std::string("cannot start the ") + s.run.backend + " backend: " + e.what());
  }
  auto first_state = std::make_unique<hal::JointState>();
  require_live_bus(*rig.bus, s, *first_state);

  std::unique_ptr<LearningSession> session;
  try {
    session = std::make_unique<LearningSession>(make_learner(s, rig.shape), s.run.iterations, s.run.evaluate,
                                                static_cast<std::uint64_t>(s.run.seed));
  } catch (const std::exception& e) {
    throw CommandError(kExitUsage, std::string("cannot build the learner: ") + e.what());
  }

  RunSummary sum;
  sum.command = "train";
  sum.task = s.run.task;
  sum.algorithm = s.run.algorithm;
  sum.backend = s.run.backend;
  EventLog events(dir / kEventsFile);
  ProgressLine progress(stderr, opt.quiet);
  double prior_wall_s = 0.0;

  std::unique_ptr<RolloutLogWriter> log;
  try {
    if (resuming) {
      const RolloutLogScan scan = scan_rollout_log(dir / kRolloutLogFile);
      for (LoggedEpisode e : scan.episodes) {
        session->replay(e);
        prior_wall_s = e.wall_s;
      }
      sum.replayed_episodes = scan.episodes.size();
      sum.dropped_tail_bytes = scan.dropped_bytes;
      sum.sessions = previous_sessions(dir) + 1;
      log = std::make_unique<RolloutLogWriter>(RolloutLogWriter::append_after(dir / kRolloutLogFile, scan.valid_bytes));
      events.line("resume: replayed " + std::to_string(scan.episodes.size()) + " episodes (" +
                  std::to_string(session->round()) + " updates)" +
                  (scan.dropped_bytes ? "; dropped " + std::to_string(scan.dropped_bytes) +
                                            " bytes of a torn tail (" + scan.tail_problem + ")"
                                      : std::string("; the log ended cleanly")));
      if (!opt.quiet)
        progress.message("lsps: resuming " + dir.string() + ": " + std::to_string(scan.episodes.size()) +
                         " episodes replayed, " + std::to_string(session->round()) + " updates" +
                         (scan.dropped_bytes ? ", torn tail of " + std::to_string(scan.dropped_bytes) + " bytes dropped" : ""));
      if (!fs::exists(policy_path(dir, session->learner().version()))) save_policy(dir, *session, s);
    } else {
      write_file_atomically(dir / kSettingsFile, to_toml(s));
      log = std::make_unique<RolloutLogWriter>(RolloutLogWriter::create(dir / kRolloutLogFile));
      save_policy(dir, *session, s);
      events.line("new run: task " + s.run.task + ", algorithm " + s.run.algorithm + ", backend " + s.run.backend);
    }
  } catch (const CommandError&) {
    throw;
  } catch (const std::exception& e) {
    throw CommandError(kExitRun, (resuming ? "cannot resume " : "cannot start ") + dir.string() + ": " + e.what());
  }
  fill_results(sum, *session, rig);
  write_summary(dir, sum);

  // Executor and channels: preallocated before the threads start.
  auto channels = std::make_unique<Channels>();
  auto exec = std::make_unique<Executor>();
  JointVector q0(rig.bus->joints());
  for (int j = 0; j < rig.bus->joints(); ++j) q0(j) = first_state->position_rad[static_cast<std::size_t>(j)];
  if (const rt::Status st = exec->init(*rig.model, channels->params, channels->rollouts, q0); !rt::ok(st))
    throw CommandError(kExitBackend, std::string("cannot start the executor: ") + rt::to_string(st) +
                                         " (is the robot's posture inside the joint limits?)");

  RtThreadConfig rtc;
  rtc.steady_clock = s.rt.clock == "steady";
  rtc.period_ns = static_cast<std::int64_t>(std::llround(1e9 / s.rt.control_rate_hz));
  rtc.read_budget_fraction = s.rt.read_budget_fraction;
  rtc.lockstep_timeout_ns = static_cast<std::int64_t>(s.rt.bus_timeout_s * 1e9);
  rtc.request_realtime = rtc.steady_clock && (s.rt.fifo_priority > 0 || s.rt.lock_memory || s.rt.cpu >= 0);
  rtc.realtime.fifo_priority = s.rt.fifo_priority;
  rtc.realtime.cpu = s.rt.cpu;
  rtc.realtime.lock_memory = s.rt.lock_memory;
  sum.rt.clock = s.rt.clock;
  sum.rt.control_rate_hz = s.rt.control_rate_hz;

  std::atomic<bool> stop{false}, abort{false};
  std::string learner_error;
  const double t0 = steady_s();
  const std::uint64_t samples_before = session->counters().samples_used;
  RtReport rt_report;
  rt_report.clock = s.rt.clock;
  rt_report.control_rate_hz = s.rt.control_rate_hz;

  std::thread rt_thread([&] {
    run_rt_thread(rtc, *rig.bus, *rig.task, *exec, channels->metrics, stop, abort, rt_report);
  });

  // The learner thread: everything that allocates, logs and updates happens here.
  std::thread learner_thread([&] {
    try {
      std::deque<EpisodeMetrics> metrics;
      auto find_metrics = [&](std::uint64_t id, EpisodeMetrics& out) {
        const double give_up = steady_s() + 1.0;
        for (;;) {
          while (EpisodeMetrics* m = channels->metrics.try_peek()) {
            metrics.push_back(*m);
            channels->metrics.release();
          }
          for (auto it = metrics.begin(); it != metrics.end(); ++it)
            if (it->episode_id == id) {
              out = *it;
              metrics.erase(it);
              return true;
            }
          if (steady_s() > give_up) return false;
          std::this_thread::sleep_for(std::chrono::microseconds(20));
        }
      };
      while (!abort.load()) {
        bool busy = false;
        while (rt::RolloutRecord<Cap>* rec = channels->rollouts.try_peek()) {
          busy = true;
          LoggedEpisode e = from_record(*rec, rec->evaluation ? EpisodeKind::kEvaluation : EpisodeKind::kSample);
          channels->rollouts.release();
          EpisodeMetrics m;
          if (e.completed && find_metrics(e.episode_id, m))
            for (int k = 0; k < m.count && k < static_cast<int>(rig.metric_names.size()); ++k)
              e.metrics.emplace_back(rig.metric_names[static_cast<std::size_t>(k)], m.values[k]);
          e.wall_s = prior_wall_s + (steady_s() - t0);
          const LearningSession::Event ev = session->accept(e);
          log->append(e);
          if (ev.rejected) {
            events.line(ev.message);
            progress.message("lsps: " + ev.message);
          }
          if (ev.guard_rejected) {
            if (ev.guard_restored) save_policy(dir, *session, s);
            events.line(ev.message);
            progress.message("lsps: " + ev.message);
          }
          if (ev.updated) {
            log->sync();
            if (ev.update_ok) {
              save_policy(dir, *session, s);
            } else {
              events.line(ev.message);
              progress.message("lsps: " + ev.message);
            }
          }
          if (ev.updated || ev.evaluation_recorded) {
            write_curve_csv(dir, session->history(), rig.metric_names);
            const double elapsed = std::max(1e-9, steady_s() - t0);
            const double rate = static_cast<double>(session->counters().samples_used - samples_before) / elapsed;
            const IterationPoint& p = session->history()[static_cast<std::size_t>(session->round())];
            if (!ev.updated || !s.run.evaluate) progress.update(p, s.run.iterations, rate);
          }
        }
        if (session->done()) break;
        // Keep the RT thread supplied: publish every episode that can be decided now.
        while (rt::EpisodeParams<Cap>* slot = channels->params.try_claim()) {
          if (!session->next_episode(*slot)) break;
          channels->params.publish();
          busy = true;
        }
        if (!busy) std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
      log->sync();
    } catch (const std::exception& e) {
      learner_error = e.what();
      abort.store(true);
    }
    stop.store(true, std::memory_order_release);
  });
  learner_thread.join();
  rt_thread.join();
  progress.finish();

  sum.rt = rt_report;
  if (rig.bus_counters) sum.bus_counters = rig.bus_counters();
  sum.wall_s = steady_s() - t0;
  sum.run_wall_s = prior_wall_s + sum.wall_s;
  sum.finished = session->done() && learner_error.empty();
  fill_results(sum, *session, rig);
  write_curve_csv(dir, session->history(), rig.metric_names);
  std::string plot_error;
  if (!plot_curve(dir / "curve.csv", dir / "curve.png", s.run.task + " / " + s.run.algorithm, rig.metric_names,
                  rig.primary_metric, plot_error))
    progress.message("lsps: warning: no curve.png: " + plot_error);
  if (!learner_error.empty()) {
    events.line("run failed: " + learner_error);
    write_summary(dir, sum);
    throw CommandError(kExitRun, "the run stopped: " + learner_error);
  }
  if (rig.filmstrip && !s.nao.filmstrip.empty()) {
    try {
      const fs::path png = fs::path(s.nao.filmstrip).is_absolute() ? fs::path(s.nao.filmstrip) : dir / s.nao.filmstrip;
      rig.filmstrip(session->learner().mean_theta(), png.string());
    } catch (const std::exception& e) {
      progress.message(std::string("lsps: warning: no filmstrip: ") + e.what());
    }
  }
  events.line("session finished: " + std::to_string(session->round()) + " updates, " +
              std::to_string(session->counters().episodes) + " episodes");
  write_summary(dir, sum);
  return sum;
}

}  // namespace lsps::apps
