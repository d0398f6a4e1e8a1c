#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "lsps/apps/commands.hpp"
#include "lsps/apps/sweep_commands.hpp"
#include "lsps/apps/train.hpp"
#include "lsps/learner/store/run_folder.hpp"

namespace lsps::apps {
namespace {

// SIGINT / SIGTERM: the run stops at the next episode boundary with its drives disabled (a
// lock-free atomic store is async-signal-safe).
std::atomic<bool> g_stop_requested{false};
extern "C" void request_stop(int) { g_stop_requested.store(true); }
void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = request_stop;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

// The settings options every subcommand shares: a TOML file, then the named shortcuts, then --set.
struct SettingsArgs {
  std::string config;
  std::vector<std::string> sets;
  std::string task, algorithm, backend, out, clock;
  int rollouts = 0, iterations = 0, latent = 0;
  std::int64_t seed = 0;
  double rate = 0.0;
  // Given or not is the option's count, never a sentinel value: zero and negative values reach the
  // settings' validation like any other (`--iterations -3` is an error, `--seed -7` is seed -7).
  CLI::Option *o_rollouts = nullptr, *o_iterations = nullptr, *o_latent = nullptr, *o_seed = nullptr,
              *o_rate = nullptr;
  static bool given(const CLI::Option* o) { return o != nullptr && o->count() > 0; }

  void add_to(CLI::App& app, bool with_run_options) {
    app.add_option("-c,--config", config, "settings file (TOML)");
    app.add_option("--set", sets, "override a setting: section.key=value (repeatable)");
    app.add_option("--task", task, "arm-ik | nao-stand");
    app.add_option("--backend", backend, "sim | can");
    app.add_option("--algorithm", algorithm, "peppcer | peppcer-diag | power | power-adaptive | power-adaptive-joint | cmaes");
    o_latent = app.add_option("--latent", latent, "latent dimensions N");
    o_rate = app.add_option("--rate", rate, "control rate [Hz]");
    app.add_option("--clock", clock, "virtual | steady");
    if (with_run_options) {
      o_rollouts = app.add_option("--rollouts", rollouts, "rollouts per iteration");
      o_iterations = app.add_option("--iterations", iterations, "iterations (policy updates)");
      o_seed = app.add_option("--seed", seed, "random seed");
      app.add_option("-o,--out", out, "run folder");
    }
  }

  Settings resolve(Settings base = Settings{}) const {
    Settings s = base;
    if (!config.empty()) s = load_settings_file(config, s);
    auto set = [&](const std::string& kv) { apply_override(s, kv); };
    if (!task.empty()) set("run.task=" + task);
    if (!backend.empty()) set("run.backend=" + backend);
    if (!algorithm.empty()) set("run.algorithm=" + algorithm);
    if (!out.empty()) set("run.output=" + out);
    if (!clock.empty()) set("rt.clock=" + clock);
    if (given(o_rollouts)) set("run.rollouts_per_iteration=" + std::to_string(rollouts));
    if (given(o_iterations)) set("run.iterations=" + std::to_string(iterations));
    if (given(o_latent)) set("policy.latent=" + std::to_string(latent));
    if (given(o_seed)) set("run.seed=" + std::to_string(seed));
    if (given(o_rate)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "rt.control_rate_hz=%.17g", rate);
      set(buf);
    }
    for (const auto& kv : sets) set(kv);
    validate(s);
    return s;
  }
  bool any_given() const {
    return !config.empty() || !sets.empty() || !task.empty() || !algorithm.empty() || !backend.empty() ||
           !out.empty() || !clock.empty() || given(o_rollouts) || given(o_latent) || given(o_seed) || given(o_rate);
  }
};

void print_metrics(const std::vector<std::pair<std::string, double>>& m) {
  for (const auto& [n, v] : m) std::printf("  %s = %.6g\n", n.c_str(), v);
}

}  // namespace

int run_cli(int argc, const char* const* argv, const RigFactory& rig_factory, const DistributedTrain* distributed) {
  CLI::App app{"lsps: latent space policy search (PePPcEr) on a real-time robot controller"};
  app.require_subcommand(1);

  SettingsArgs train_args;
  std::string resume;
  bool quiet = false;
  CLI::App* train_cmd = app.add_subcommand("train", "learn a policy: RT loop + learner thread, results in a run folder");
  train_args.add_to(*train_cmd, true);
  train_cmd->add_option("--resume", resume, "continue the interrupted run in this folder");
  train_cmd->add_flag("-q,--quiet", quiet, "no progress line");

  SettingsArgs update_args;
  std::string rollouts, policy, update_out;
  bool all = false;
  CLI::App* update_cmd = app.add_subcommand("update", "one offline EM update from logged rollouts");
  update_args.add_to(*update_cmd, false);
  update_cmd->add_option("--rollouts", rollouts, "rollout log (rollouts.lsrl)")->required();
  update_cmd->add_option("--policy", policy, "policy file to update")->required();
  update_cmd->add_option("-o,--out", update_out, "updated policy file (default: <policy>.updated.lsps)");
  update_cmd->add_flag("--all", all, "learn from every usable rollout, not only those of the policy's version");

  SettingsArgs play_args;
  std::string play_policy, filmstrip, run_dir;
  int episodes = 1;
  CLI::App* play_cmd = app.add_subcommand("play", "run the mean policy of a policy file on a backend");
  play_args.add_to(*play_cmd, false);
  play_cmd->add_option("--policy", play_policy, "policy file")->required();
  play_cmd->add_option("--run", run_dir, "take the settings from this run folder's settings.toml");
  play_cmd->add_option("--episodes", episodes, "episodes to play");
  play_cmd->add_option("--filmstrip", filmstrip, "write a PNG filmstrip of the motion (sim renderer)");

  CLI::App* settings_cmd = app.add_subcommand("settings", "print every setting with its default, as TOML");

  std::string sweep_manifest, slurm_script, lsps_exe;
  long long sweep_index = -1;
  bool sweep_list = false, sweep_commands = false, sweep_count = false;
  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep", "a sweep manifest (seeds x settings): list its runs, print their lsps train commands (GNU parallel), "
               "write a Slurm job-array script, or run one run by its index");
  sweep_cmd->add_option("manifest", sweep_manifest, "sweep manifest (TOML)")->required();
  CLI::Option* o_list = sweep_cmd->add_flag("--list", sweep_list, "print 'index id folder' per run");
  CLI::Option* o_cmds = sweep_cmd->add_flag("--commands", sweep_commands, "print one lsps train command per run");
  CLI::Option* o_count = sweep_cmd->add_flag("--count", sweep_count, "print the number of runs");
  CLI::Option* o_index = sweep_cmd->add_option("--index", sweep_index,
      "run run I here (0-based: $SLURM_ARRAY_TASK_ID, GNU parallel's {}); a started run resumes, a finished one is skipped");
  CLI::Option* o_slurm = sweep_cmd->add_option("--slurm-script", slurm_script, "write a Slurm batch script (a job array over the runs)");
  for (CLI::Option* a : {o_list, o_cmds, o_count, o_index, o_slurm})
    for (CLI::Option* b : {o_list, o_cmds, o_count, o_index, o_slurm})
      if (a != b) a->excludes(b);
  sweep_cmd->add_option("--lsps", lsps_exe, "the lsps executable the commands and the script name (default: this one)");

  std::string report_manifest, report_out;
  std::vector<std::string> report_folders;
  CLI::App* report_cmd = app.add_subcommand(
      "report", "merge run folders into mean +- std per checkpoint (report.csv, report.md, report.png); "
                "names the runs that are missing, unfinished or failed");
  report_cmd->add_option("--manifest", report_manifest, "the sweep whose runs to merge (missing ones are named)");
  report_cmd->add_option("folders", report_folders, "run folders (grouped by the settings they differ in)");
  report_cmd->add_option("-o,--out", report_out, "report folder (default: <sweep out>/report, or ./report)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }

  try {
    // Under mpirun only `train` is spread over the ranks; any other command runs on rank 0 alone.
    if (distributed != nullptr && distributed->worker && !*train_cmd) return 0;
    if (*settings_cmd) {
      std::fputs(to_toml(Settings{}).c_str(), stdout);
      return 0;
    }
    if (*train_cmd) {
      TrainOptions o;
      o.quiet = quiet;
      o.rig_factory = rig_factory;
      if (!resume.empty()) {
        if (train_args.any_given())
          throw CommandError(kExitUsage, "--resume takes its settings from the run folder; only --iterations may be given");
        o.resume_dir = resume;
        if (SettingsArgs::given(train_args.o_iterations)) {
          if (train_args.iterations < 1) throw CommandError(kExitUsage, "--iterations must be >= 1");
          o.extend_iterations = train_args.iterations;
        }
      } else {
        try {
          o.settings = train_args.resolve();
        } catch (const SettingsError& e) {
          throw CommandError(kExitUsage, e.what());
        }
      }
      install_stop_handlers();
      o.stop_request = &g_stop_requested;
      o.distributed = distributed;
      const RunSummary sum = train(o);
      if (distributed != nullptr && distributed->worker) return 0;  // rank 0 reports the run
      std::printf("run folder: %s\n", resume.empty() ? o.settings.run.output.c_str() : resume.c_str());
      std::printf("updates %d, episodes %llu, rejected %llu; mean-policy return %.6g -> %.6g (best episode %.6g); %.1f s\n",
                  sum.iterations_done, static_cast<unsigned long long>(sum.counters.episodes),
                  static_cast<unsigned long long>(sum.counters.rejected_nonfinite + sum.counters.rejected_aborted),
                  sum.first_eval_return, sum.final_eval_return, sum.best_return, sum.wall_s);
      print_metrics(sum.final_metrics);
      std::printf("RT: %llu ticks, %llu deadline misses, learner late %llu ticks, RT heap allocations %llu\n",
                  static_cast<unsigned long long>(sum.rt.ticks), static_cast<unsigned long long>(sum.rt.deadline_misses),
                  static_cast<unsigned long long>(sum.rt.learner_late_ticks),
                  static_cast<unsigned long long>(sum.rt.rt_heap_allocations));
      if (sum.iterations_done > 0 && sum.counters.update_failures >= static_cast<std::uint64_t>(sum.iterations_done)) {
        std::fprintf(stderr, "lsps: error: every update failed (%llu of %d): the policy never changed (events.log says why)\n",
                     static_cast<unsigned long long>(sum.counters.update_failures), sum.iterations_done);
        return kExitRun;
      }
      return sum.rt.rt_heap_allocations == 0 ? 0 : kExitRun;
    }
    if (*sweep_cmd) {
      SweepOptions o;
      o.manifest = sweep_manifest;
      o.mode = sweep_list ? SweepMode::kList
               : sweep_commands ? SweepMode::kCommands
               : sweep_count ? SweepMode::kCount
               : o_index->count() > 0 ? SweepMode::kIndex
               : !slurm_script.empty() ? SweepMode::kSlurmScript
               : SweepMode::kSummary;
      o.index = sweep_index;
      o.slurm_script = slurm_script;
      o.lsps_executable = lsps_exe;
      o.rig_factory = rig_factory;
      if (o.mode == SweepMode::kIndex) {
        install_stop_handlers();
        o.stop_request = &g_stop_requested;
      }
      return sweep_command(o, stdout);
    }
    if (*report_cmd) {
      ReportOptions o;
      o.manifest = report_manifest;
      for (const std::string& f : report_folders) o.folders.emplace_back(f);
      o.out = report_out;
      if (!o.manifest.empty() && !o.folders.empty())
        throw CommandError(kExitUsage, "lsps report: --manifest or run folders, not both");
      return report_command(o, stdout);
    }
    if (*update_cmd) {
      UpdateOptions o;
      Settings base;
      const std::filesystem::path run_settings = std::filesystem::path(rollouts).parent_path() / learner::store::kSettingsFile;
      try {
        if (update_args.config.empty() && std::filesystem::exists(run_settings)) base = load_settings_file(run_settings);
        o.settings = update_args.resolve(base);
      } catch (const SettingsError& e) {
        throw CommandError(kExitUsage, e.what());
      }
      o.rollouts = rollouts;
      o.policy = policy;
      o.out = update_out.empty() ? std::filesystem::path(policy + ".updated.lsps") : std::filesystem::path(update_out);
      o.all_rollouts = all;
      const UpdateReport r = offline_update(o);
      std::printf("updated %s -> %s (version %llu) from %d rollouts (mean return %.6g), %d skipped\n", policy.c_str(),
                  o.out.c_str(), static_cast<unsigned long long>(r.new_version), r.rollouts_used, r.mean_return,
                  r.rollouts_skipped);
      if (r.damaged_regions > 0)
        std::printf("the log has %d damaged region(s); every intact record around them was used\n", r.damaged_regions);
      return 0;
    }
    if (*play_cmd) {
      PlayOptions o;
      Settings base;
      try {
        if (!run_dir.empty()) base = load_settings_file(std::filesystem::path(run_dir) / learner::store::kSettingsFile);
        o.settings = play_args.resolve(base);
      } catch (const SettingsError& e) {
        throw CommandError(kExitUsage, e.what());
      }
      o.policy = play_policy;
      o.episodes = episodes;
      o.filmstrip = filmstrip;
      o.rig_factory = rig_factory;
      const PlayReport r = play(o);
      for (std::size_t k = 0; k < r.returns.size(); ++k) std::printf("episode %zu: return %.6g\n", k + 1, r.returns[k]);
      print_metrics(r.metrics);
      if (!filmstrip.empty()) std::printf("filmstrip: %s\n", filmstrip.c_str());
      return 0;
    }
  } catch (const CommandError& e) {
    std::fprintf(stderr, "lsps: error: %s\n", e.what());
    return e.exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lsps: error: %s\n", e.what());
    return kExitRun;
  }
  return kExitUsage;
}

}  // namespace lsps::apps
