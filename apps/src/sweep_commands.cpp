#include "lsps/apps/sweep_commands.hpp"

#include <unistd.h>

#include <fstream>

#include "lsps/apps/train.hpp"
#include "lsps/learner/store/run_folder.hpp"
#include "lsps/run/report.hpp"

namespace lsps::apps {
namespace {

namespace fs = std::filesystem;

std::string this_executable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("lsps") : self.string();
}

run::Sweep load(const fs::path& manifest) {
  try {
    return run::load_sweep(manifest);
  } catch (const run::SweepError& e) {
    throw CommandError(kExitUsage, e.what());
  }
}

}  // namespace

Settings sweep_run_settings(const run::Sweep& sweep, const run::SweepRun& r) {
  try {
    Settings s = sweep.config.empty() ? Settings{} : load_settings_file(sweep.config);
    for (const std::string& o : r.overrides) apply_override(s, o);
    s.run.seed = r.seed;
    s.run.output = r.folder.string();
    validate(s);
    return s;
  } catch (const SettingsError& e) {
    throw CommandError(kExitUsage, sweep.manifest.string() + ": run " + std::to_string(r.index) + " (" + r.id + "): " + e.what());
  }
}

int sweep_command(const SweepOptions& o, std::FILE* out) {
  const run::Sweep sweep = load(o.manifest);
  // Every run's settings are checked first: a bad axis value fails here, not in run 17 of 40.
  std::vector<Settings> settings;
  for (const run::SweepRun& r : sweep.runs) settings.push_back(sweep_run_settings(sweep, r));
  const std::string lsps = o.lsps_executable.empty() ? this_executable() : o.lsps_executable;
  switch (o.mode) {
    case SweepMode::kCount:
      std::fprintf(out, "%zu\n", sweep.runs.size());
      return 0;
    case SweepMode::kList:
      for (const run::SweepRun& r : sweep.runs) std::fprintf(out, "%zu %s %s\n", r.index, r.id.c_str(), r.folder.c_str());
      return 0;
    case SweepMode::kCommands:
      for (const run::SweepRun& r : sweep.runs) std::fprintf(out, "%s\n", run::train_command(sweep, r, lsps).c_str());
      return 0;
    case SweepMode::kSlurmScript: {
      fs::create_directories(sweep.out / "slurm");  // Slurm opens each task's output file there before it starts
      std::ofstream f(o.slurm_script);
      f << run::slurm_script(sweep, lsps);
      if (!f) throw CommandError(kExitRun, "cannot write " + o.slurm_script.string());
      std::fprintf(out, "wrote %s: sbatch %s (an array of %zu tasks, 0-%zu)\n", o.slurm_script.c_str(), o.slurm_script.c_str(),
                   sweep.runs.size(), sweep.runs.empty() ? 0 : sweep.runs.size() - 1);
      return 0;
    }
    case SweepMode::kSummary: {
      std::size_t groups = 1;
      for (const auto& a : sweep.axes) groups *= a.second.size();
      std::fprintf(out, "%s: %zu runs (%zu groups x %zu seeds) into %s\n", sweep.manifest.c_str(), sweep.runs.size(),
                   groups, sweep.seeds.size(), sweep.out.c_str());
      for (const auto& [k, v] : sweep.axes) {
        std::string values;
        for (const std::string& x : v) values += (values.empty() ? "" : ", ") + x;
        std::fprintf(out, "  %s: %s\n", k.c_str(), values.c_str());
      }
      return 0;
    }
    case SweepMode::kIndex: {
      if (o.index < 0 || static_cast<std::size_t>(o.index) >= sweep.runs.size())
        throw CommandError(kExitUsage, "--index " + std::to_string(o.index) + ": the sweep has runs 0-" +
                                           std::to_string(sweep.runs.size()) + " (exclusive)");
      const run::SweepRun& r = sweep.runs[static_cast<std::size_t>(o.index)];
      const run::RunOutcome before = run::read_run_outcome(r.folder, r.id);
      if (before.state == run::RunState::kFinished) {
        std::fprintf(out, "run %zu (%s): already finished in %s\n", r.index, r.id.c_str(), r.folder.c_str());
        return 0;
      }
      TrainOptions t;
      t.quiet = o.quiet;
      t.rig_factory = o.rig_factory;
      t.stop_request = o.stop_request;
      // A run that was started (preempted, killed, stopped) continues where its log ends.
      if (before.state == run::RunState::kUnfinished) t.resume_dir = r.folder;
      else t.settings = settings[r.index];
      fs::create_directories(sweep.out);
      const RunSummary sum = train(t);
      std::fprintf(out, "run %zu (%s): %s, %d updates, final mean-policy return %.6g, RT heap allocations %llu\n", r.index,
                   r.id.c_str(), t.resume_dir.empty() ? "done" : "resumed and done", sum.iterations_done, sum.final_eval_return,
                   static_cast<unsigned long long>(sum.rt.rt_heap_allocations));
      return sum.rt.rt_heap_allocations == 0 ? 0 : kExitRun;
    }
  }
  return kExitUsage;
}

int report_command(const ReportOptions& o, std::FILE* out) {
  std::vector<run::RunOutcome> runs;
  fs::path dir = o.out;
  std::string title;
  if (!o.manifest.empty()) {
    const run::Sweep sweep = load(o.manifest);
    runs = run::read_sweep_outcomes(sweep);
    if (dir.empty()) dir = sweep.out / "report";
    title = "sweep " + o.manifest.filename().string();
  } else {
    if (o.folders.empty()) throw CommandError(kExitUsage, "lsps report: give --manifest M or run folders");
    for (const fs::path& f : o.folders) runs.push_back(run::read_run_outcome(f, f.filename().string()));
    run::group_by_settings(runs);
    if (dir.empty()) dir = "report";
    title = std::to_string(runs.size()) + " runs";
  }
  const run::Report rep = run::merge_runs(runs);
  std::string plot_error;
  try {
    run::write_report(dir, rep, title, plot_error);
  } catch (const std::exception& e) {
    throw CommandError(kExitRun, std::string("cannot write the report: ") + e.what());
  }
  std::fprintf(out, "report: %s (report.csv, report.md%s)\n", dir.c_str(), plot_error.empty() ? ", report.png" : "");
  for (const run::ReportGroup& g : rep.groups) {
    if (g.checkpoints.empty()) continue;
    const run::Checkpoint& last = g.checkpoints.back();
    std::fprintf(out, "  %-40s %2d runs  %g rollouts  %s %.6g +- %.6g\n", g.name.c_str(), last.runs, last.rollouts,
                 rep.value_columns.empty() ? "" : rep.value_columns[0].c_str(), last.mean.empty() ? 0.0 : last.mean[0],
                 last.stddev.empty() ? 0.0 : last.stddev[0]);
  }
  if (!plot_error.empty()) std::fprintf(stderr, "lsps: warning: no report.png: %s\n", plot_error.c_str());
  for (const run::RunOutcome& r : rep.not_merged)
    std::fprintf(stderr, "lsps: run %s %s (%s): %s\n", r.id.c_str(), run::to_string(r.state), r.folder.c_str(), r.problem.c_str());
  if (!rep.not_merged.empty()) {
    std::fprintf(stderr, "lsps: %zu of %zu runs not merged (report.md lists them)\n", rep.not_merged.size(), rep.runs_total);
    return kExitRun;
  }
  return 0;
}

}  // namespace lsps::apps
