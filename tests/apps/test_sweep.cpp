// Sweeps and reports: the manifest's expansion (order, IDs, overrides, every refusal with its line),
// the report's statistics against numbers worked out here by hand, the runs it must name as missing
// or unfinished, and `lsps sweep --index` running, skipping and refusing runs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "lsps/apps/commands.hpp"
#include "lsps/apps/sweep_commands.hpp"
#include "lsps/apps/train.hpp"
#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/run/report.hpp"
#include "lsps/run/sweep.hpp"

namespace {

namespace fs = std::filesystem;
using namespace lsps;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("lsps_sweep_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string error_of(const std::string& manifest) {
  try {
    run::parse_sweep(manifest, "m.toml", "/base");
  } catch (const run::SweepError& e) {
    return e.what();
  }
  return "";
}

TEST(Sweep, ExpandsTheProductInKeyOrderWithTheSeedInnermost) {
  const run::Sweep s = run::parse_sweep(R"(
out = "out"
config = "base.toml"
seeds = [7, 8]
set = ["run.iterations=3"]
[axes]
"run.algorithm" = ["peppcer", "power"]
[axes.policy]
latent = [2, 5, 9]
)", "m.toml", "/base");
  EXPECT_EQ(s.out, fs::path("/base/out"));
  EXPECT_EQ(s.config, fs::path("/base/base.toml"));
  ASSERT_EQ(s.runs.size(), 2u * 3u * 2u);
  // Keys in order: policy.latent before run.algorithm; the last axis fastest, then the seed.
  EXPECT_EQ(s.runs[0].id, "latent-2_algorithm-peppcer_seed-7");
  EXPECT_EQ(s.runs[1].id, "latent-2_algorithm-peppcer_seed-8");
  EXPECT_EQ(s.runs[2].id, "latent-2_algorithm-power_seed-7");
  EXPECT_EQ(s.runs[11].id, "latent-9_algorithm-power_seed-8");
  EXPECT_EQ(s.runs[5].index, 5u);
  EXPECT_EQ(s.runs[5].seed, 8);
  EXPECT_EQ(s.runs[5].folder, fs::path("/base/out/latent-5_algorithm-peppcer_seed-8"));
  EXPECT_EQ(s.runs[5].overrides,
            (std::vector<std::string>{"run.iterations=3", "policy.latent=5", "run.algorithm=peppcer"}));
  EXPECT_EQ(s.runs[5].group(), "latent=5 algorithm=peppcer");
}

TEST(Sweep, SeedRangeValueKindsAndSharedNames) {
  const run::Sweep s = run::parse_sweep(R"(
out = "/abs"
seeds = { from = 3, to = 5 }
[axes]
"learner.beta" = [2.5, 10.0]
"nao.beta" = [1]
"learner.ard" = [true]
)", "m.toml", "/base");
  EXPECT_EQ(s.out, fs::path("/abs"));
  ASSERT_EQ(s.runs.size(), 2u * 3u);
  EXPECT_EQ(s.runs[0].seed, 3);
  EXPECT_EQ(s.runs[2].seed, 5);
  // Two axes end in "beta": both are named by their whole key, the others by their last part;
  // floats stay floats.
  EXPECT_EQ(s.runs[0].id, "ard-true_learner.beta-2.5_nao.beta-1_seed-3");
  EXPECT_EQ(s.runs[3].overrides[1], "learner.beta=10.0");
}

TEST(Sweep, RefusesWhatItCannotRunDeterministically) {
  EXPECT_NE(error_of("seeds = [1]").find("out"), std::string::npos);
  EXPECT_NE(error_of("out = \"o\"").find("seeds"), std::string::npos);
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1, 1]").find("repeat"), std::string::npos);
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1]\nwhat = 3").find("m.toml:3: unknown key 'what'"), std::string::npos);
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1]\n[axes]\n\"run.seed\" = [1, 2]").find("the sweep's own"), std::string::npos);
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1]\n[axes]\n\"run.algorithm\" = [\"a\", \"a\"]").find("repeats"),
            std::string::npos);
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1]\n[axes]\nlatent = [1]").find("not a setting key"), std::string::npos);
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1]\nset = [\"run.seed=4\"]").find("sweep's own"), std::string::npos);
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1]\n[axes]\n\"run.algorithm\" = []").find("non-empty"), std::string::npos);
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1\n").find("m.toml:"), std::string::npos);
  // Values a folder name cannot tell apart.
  EXPECT_NE(error_of("out = \"o\"\nseeds = [1]\n[axes]\n\"nao.filmstrip\" = [\"a/b\", \"a:b\"]").find("share the folder"),
            std::string::npos);
}

TEST(Sweep, CommandsAndSlurmScriptQuoteForTheShell) {
  const run::Sweep s = run::parse_sweep("out = \"it's\"\nseeds = [4]\nset = [\"nao.filmstrip=a b.png\"]\n", "m.toml", "/b");
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_EQ(run::train_command(s, s.runs[0], "/opt/lsps"),
            "'/opt/lsps' train --set 'nao.filmstrip=a b.png' --seed 4 --out '/b/it'\\''s/seed-4' --quiet");
  const std::string script = run::slurm_script(s, "/opt/lsps");
  EXPECT_NE(script.find("#SBATCH --array=0-0"), std::string::npos);
  EXPECT_NE(script.find("--index \"$SLURM_ARRAY_TASK_ID\""), std::string::npos);
}

// A run folder with the files the report reads: settings, a curve and (finished or not) a summary.
void fake_run(const fs::path& dir, const std::string& algorithm, int seed, const std::vector<double>& returns,
              const std::vector<double>& success, bool finished, double first_success_rollouts = -1.0) {
  write(dir / "settings.toml", "[run]\nalgorithm = \"" + algorithm + "\"\nseed = " + std::to_string(seed) +
                                   "\noutput = \"" + dir.string() + "\"\n[policy]\nlatent = 5\n");
  std::string csv = "iteration,rollouts,policy_version,eval_return,batch_mean_return,batch_max_return,best_return,wall_s,"
                    "update_ok,eval_success\n";
  for (std::size_t i = 0; i < returns.size(); ++i)
    csv += std::to_string(i) + "," + std::to_string(10 * i) + "," + std::to_string(i) + "," + std::to_string(returns[i]) +
           ",nan,nan,0,0,1," + std::to_string(success[i]) + "\n";
  write(dir / "curve.csv", csv);
  std::string fs_json = first_success_rollouts < 0 ? "null" : "{\"iteration\": 1, \"rollouts\": " + std::to_string(first_success_rollouts) + ", \"wall_s\": 0.5}";
  write(dir / "summary.json", std::string("{\"finished\": ") + (finished ? "true" : "false") + ", \"first_success\": " + fs_json + "}");
}

TEST(Report, MeanAndSampleStdPerGroupAndCheckpoint) {
  const fs::path d = fresh_dir("report");
  fake_run(d / "a1", "peppcer", 1, {1.0, 4.0, 9.0}, {0, 1, 1}, true, 10.0);
  fake_run(d / "a2", "peppcer", 2, {2.0, 6.0, 12.0}, {0, 0, 1}, true, 20.0);
  fake_run(d / "a3", "peppcer", 3, {3.0, 8.0, 15.0}, {0, 0, 0}, true);
  fake_run(d / "b1", "power", 1, {5.0, 5.0}, {0, 0}, true);
  fake_run(d / "b2", "power", 2, {7.0, 9.0, 100.0}, {0, 0, 0}, false);  // unfinished: named, not merged
  std::vector<run::RunOutcome> runs;
  for (const char* id : {"a1", "a2", "a3", "b1", "b2", "c_missing"}) runs.push_back(run::read_run_outcome(d / id, id));
  EXPECT_EQ(runs[4].state, run::RunState::kUnfinished);
  EXPECT_EQ(runs[5].state, run::RunState::kMissing);
  run::group_by_settings(runs);
  EXPECT_EQ(runs[0].group, "algorithm=peppcer");
  EXPECT_EQ(runs[3].group, "algorithm=power");
  const run::Report rep = run::merge_runs(runs);
  ASSERT_EQ(rep.value_columns, (std::vector<std::string>{"eval_return", "eval_success"}));
  ASSERT_EQ(rep.groups.size(), 2u);
  ASSERT_EQ(rep.not_merged.size(), 2u);
  const run::ReportGroup& a = rep.groups[0];
  ASSERT_EQ(a.checkpoints.size(), 3u);
  // Checkpoint 2 (20 rollouts): returns 9, 12, 15 → mean 12, sample std 3; success 1, 1, 0 → 2/3, std 1/√3.
  EXPECT_DOUBLE_EQ(a.checkpoints[2].rollouts, 20.0);
  EXPECT_EQ(a.checkpoints[2].runs, 3);
  EXPECT_NEAR(a.checkpoints[2].mean[0], 12.0, 1e-12);
  EXPECT_NEAR(a.checkpoints[2].stddev[0], 3.0, 1e-12);
  EXPECT_NEAR(a.checkpoints[2].mean[1], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(a.checkpoints[2].stddev[1], 1.0 / std::sqrt(3.0), 1e-12);
  // Checkpoint 1: 4, 6, 8 → 6 ± 2.
  EXPECT_NEAR(a.checkpoints[1].mean[0], 6.0, 1e-12);
  EXPECT_NEAR(a.checkpoints[1].stddev[0], 2.0, 1e-12);
  EXPECT_EQ(a.first_success_rollouts, (std::vector<double>{10.0, 20.0}));
  EXPECT_EQ(a.runs_without_success, 1);
  // One finished power run: std 0, and the unfinished run's 100 is not in it.
  const run::ReportGroup& b = rep.groups[1];
  ASSERT_EQ(b.checkpoints.size(), 2u);
  EXPECT_EQ(b.checkpoints[1].runs, 1);
  EXPECT_DOUBLE_EQ(b.checkpoints[1].mean[0], 5.0);
  EXPECT_DOUBLE_EQ(b.checkpoints[1].stddev[0], 0.0);

  std::string plot_error;
  run::write_report(d / "report", rep, "test", plot_error);
  std::ifstream csv(d / "report" / "report.csv");
  std::string header, row0;
  std::getline(csv, header);
  std::getline(csv, row0);
  EXPECT_EQ(header, "group,rollouts,runs,eval_return_mean,eval_return_std,eval_success_mean,eval_success_std");
  EXPECT_EQ(row0, "algorithm=peppcer,0,3,2,1,0,0");
  std::ifstream md_in(d / "report" / "report.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| b2 | unfinished |"), std::string::npos) << md;
  EXPECT_NE(md.find("| c_missing | missing |"), std::string::npos) << md;
  EXPECT_NE(md.find("| algorithm=peppcer | 3 | 20 | 12 ± 3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("15, 20 | 1 |"), std::string::npos) << md;  // first success median 15, worst 20; one never
  fs::remove_all(d);
}

TEST(Report, BrokenFilesAreFailedRunsWithTheirProblem) {
  const fs::path d = fresh_dir("broken");
  fake_run(d / "r", "peppcer", 1, {1.0}, {0}, true);
  write(d / "r" / "curve.csv", "iteration,rollouts,eval_return\n0,0\n");
  const run::RunOutcome r = run::read_run_outcome(d / "r", "r");
  EXPECT_EQ(r.state, run::RunState::kFailed);
  EXPECT_NE(r.problem.find("line 2 has 2 fields"), std::string::npos) << r.problem;
  write(d / "s" / "settings.toml", "[run\n");
  EXPECT_EQ(run::read_run_outcome(d / "s", "s").state, run::RunState::kFailed);
  write(d / "t" / "settings.toml", "[run]\nseed = 1\n");
  write(d / "t" / "summary.json", "{ not json");
  const run::RunOutcome t = run::read_run_outcome(d / "t", "t");
  EXPECT_EQ(t.state, run::RunState::kFailed);
  EXPECT_NE(t.problem.find("summary.json"), std::string::npos);
  fs::remove_all(d);
}

TEST(SweepCommand, RunsOneRunByIndexSkipsAFinishedOneAndNamesABadRun) {
  const fs::path d = fresh_dir("index");
  write(d / "m.toml", R"(out = "runs"
seeds = [1, 2]
set = ["arm.joints=4", "arm.steps=10", "policy.features=5", "policy.latent=2", "run.iterations=2", "run.rollouts_per_iteration=6"]
[axes]
"run.algorithm" = ["peppcer", "power"]
)");
  apps::SweepOptions o;
  o.manifest = d / "m.toml";
  o.mode = apps::SweepMode::kIndex;
  o.index = 2;  // algorithm power, seed 1
  std::FILE* out = std::tmpfile();
  EXPECT_EQ(apps::sweep_command(o, out), 0);
  const fs::path folder = d / "runs" / "algorithm-power_seed-1";
  ASSERT_TRUE(fs::exists(folder / "summary.json"));
  EXPECT_EQ(run::read_run_outcome(folder, "x").state, run::RunState::kFinished);
  const auto mtime = fs::last_write_time(folder / "summary.json");
  EXPECT_EQ(apps::sweep_command(o, out), 0);  // finished: skipped, nothing rewritten
  EXPECT_EQ(fs::last_write_time(folder / "summary.json"), mtime);
  // The same settings trained directly (as the run's `lsps train` command line would) give the same policy.
  const run::Sweep sweep = run::load_sweep(d / "m.toml");
  apps::TrainOptions t;
  t.quiet = true;
  t.settings = apps::sweep_run_settings(sweep, sweep.runs[2]);
  t.settings.run.output = (d / "direct").string();
  apps::train(t);
  EXPECT_EQ(learner::store::read_whole_file(folder / "policy.lsps"),
            learner::store::read_whole_file(d / "direct" / "policy.lsps"));
  o.index = 9;
  EXPECT_THROW(apps::sweep_command(o, out), apps::CommandError);
  std::fclose(out);
  write(d / "bad.toml", "out = \"runs\"\nseeds = [1]\n[axes]\n\"policy.latent\" = [2, 99]\n");
  o.manifest = d / "bad.toml";
  o.mode = apps::SweepMode::kCount;
  try {
    apps::sweep_command(o, stdout);
    ADD_FAILURE() << "a run with policy.latent = 99 must be refused";
  } catch (const apps::CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("run 1 (latent-99_seed-1)"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

}  // namespace
