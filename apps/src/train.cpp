#include "lsps/apps/train.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "lsps/apps/learner_factory.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/learner/store/run_folder.hpp"
#include "lsps/run/run.hpp"

namespace fs = std::filesystem;

namespace lsps::apps {

int exit_code_of(const run::RunError& e) {
  switch (e.kind) {
    case run::ErrorKind::kSettings: return kExitUsage;
    case run::ErrorKind::kBackend: return kExitBackend;
    case run::ErrorKind::kRun: break;
  }
  return kExitRun;
}

run::LoopOptions loop_options(const Settings& s) {
  run::LoopOptions l;
  l.steady_clock = s.rt.clock == "steady";
  l.control_rate_hz = s.rt.control_rate_hz;
  l.read_budget_fraction = s.rt.read_budget_fraction;
  l.bus_timeout_s = s.rt.bus_timeout_s;
  l.request_realtime = l.steady_clock && (s.rt.fifo_priority > 0 || s.rt.lock_memory || s.rt.cpu >= 0);
  l.realtime.fifo_priority = s.rt.fifo_priority;
  l.realtime.cpu = s.rt.cpu;
  l.realtime.lock_memory = s.rt.lock_memory;
  return l;
}

std::string backend_hint(const Settings& s) {
  return s.run.backend == "can" ? "on " + s.can.interface + " (is lsps-drive-emu or the drive powered and running?)"
                                : "from the simulated plant";
}

namespace {

run::RunOptions run_options(const Settings& s, const TrainOptions& opt, bool resuming) {
  run::RunOptions ro;
  ro.folder = s.run.output;
  ro.resume = resuming;
  ro.iterations = s.run.iterations;
  ro.evaluate = s.run.evaluate;
  ro.sample_order = s.run.sample_after_evaluation ? learner::SampleOrder::kAfterEvaluation
                                                  : learner::SampleOrder::kWithEvaluation;
  ro.seed = static_cast<std::uint64_t>(s.run.seed);
  ro.settings_text = to_toml(s);
  ro.task_name = s.run.task;
  ro.algorithm_name = s.run.algorithm;
  ro.backend_name = s.run.backend;
  ro.bus_hint = backend_hint(s);
  ro.loop = loop_options(s);
  ro.quiet = opt.quiet;
  ro.stop_request = opt.stop_request;
  ro.on_iteration = opt.on_iteration;
  return ro;
}

Rig build_rig(const Settings& s, const TrainOptions& opt) {
  try {
    return opt.rig_factory ? opt.rig_factory(s) : make_rig(s);
  } catch (const CommandError&) {
    throw;
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  } catch (const std::exception& e) {
    throw CommandError(kExitBackend, std::string("cannot start the ") + s.run.backend + " backend: " + e.what());
  }
}

// A fall metric the task does not report would never mark a fall: refuse it, naming what it does.
void require_fall_metric(const Settings& s, const Rig& rig) {
  const std::string& m = s.learner.fall_metric;
  if (m.empty() || std::find(rig.metric_names.begin(), rig.metric_names.end(), m) != rig.metric_names.end()) return;
  std::string known;
  for (const auto& n : rig.metric_names) known += (known.empty() ? "" : ", ") + n;
  throw CommandError(kExitUsage, "setting learner.fall_metric: task " + s.run.task + " reports no metric \"" + m +
                                     "\" (it reports: " + (known.empty() ? "none" : known) + ")");
}

// A worker rank of a distributed run: the settings come from rank 0 (a worker host needs no config
// file or run folder); it serves episodes until rank 0 says stop.
RunSummary serve_as_worker(const TrainOptions& opt) {
  const DistributedTrain& d = *opt.distributed;
  std::string text;
  RunSummary sum;
  sum.command = "worker";
  if (!d.share_settings(text, false)) return sum;  // rank 0 has no run (it says why)
  Settings s;
  try {
    s = parse_settings(text, "the settings rank 0 sent");
    validate(s);
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  }
  Rig rig = build_rig(s, opt);
  try {
    d.serve(rig, run_options(s, opt, false));
  } catch (const run::RunError& e) {
    throw CommandError(exit_code_of(e), e.what());
  }
  return sum;
}

// Rank 0 shares the settings once; if it leaves before (bad settings, a folder in use), the
// workers are told there is no run.
struct ShareOnce {
  const DistributedTrain* d;
  bool done = false;
  void share(std::string text) {
    if (d == nullptr || done) return;
    done = true;
    d->share_settings(text, true);
  }
  ~ShareOnce() {
    if (d != nullptr && !done) {
      std::string none;
      d->share_settings(none, false);
    }
  }
};

}  // namespace

RunSummary train(const TrainOptions& opt) {
  if (opt.distributed != nullptr && opt.distributed->worker) return serve_as_worker(opt);
  ShareOnce share{opt.distributed};
  const bool resuming = !opt.resume_dir.empty();
  Settings s;
  try {
    if (resuming) {
      if (!fs::exists(opt.resume_dir / learner::store::kSettingsFile))
        throw CommandError(kExitUsage, "cannot resume " + opt.resume_dir.string() + ": no " +
                                           learner::store::kSettingsFile + " (not a run folder)");
      s = load_settings_file(opt.resume_dir / learner::store::kSettingsFile);
      if (opt.extend_iterations > 0) s.run.iterations = opt.extend_iterations;
      s.run.output = opt.resume_dir.string();
    } else {
      s = opt.settings;
    }
    validate(s);
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, e.what());
  }

  const run::RunOptions ro = run_options(s, opt, resuming);

  // Refuse a folder that holds another run before any backend starts.
  if (!resuming && (fs::exists(fs::path(ro.folder) / learner::store::kRolloutLogFile) ||
                    fs::exists(fs::path(ro.folder) / learner::store::kSettingsFile)))
    throw CommandError(kExitUsage, "run folder " + ro.folder.string() +
                                       " already holds a run: continue it with --resume, or choose another --out");
  Rig rig = build_rig(s, opt);
  require_fall_metric(s, rig);
  std::unique_ptr<learner::Learner> l;
  try {
    l = make_learner(s, rig.shape);
  } catch (const std::exception& e) {
    throw CommandError(kExitUsage, std::string("cannot build the learner: ") + e.what());
  }
  share.share(ro.settings_text);
  RunSummary sum;
  try {
    sum = opt.distributed != nullptr ? opt.distributed->train(rig, std::move(l), ro, s.rt.worker_silence_s) : run::train(rig, std::move(l), ro);
  } catch (const run::RunError& e) {
    throw CommandError(exit_code_of(e), e.what());
  }
  if (rig.filmstrip && !s.nao.filmstrip.empty()) {
    try {
      const fs::path png = fs::path(s.nao.filmstrip).is_absolute() ? fs::path(s.nao.filmstrip) : ro.folder / s.nao.filmstrip;
      // The final mean policy, as the curve's last point evaluated it.
      const learner::store::PolicyFile p = learner::store::read_policy_file(ro.folder / learner::store::kLatestPolicyFile);
      rig.filmstrip(p.policy.mean, png.string());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "lsps: warning: no filmstrip: %s\n", e.what());
    }
  }
  return sum;
}

}  // namespace lsps::apps
