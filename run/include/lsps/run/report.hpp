// Merging run folders into one report, as the paper's Fig. 3 / Fig. 4 do with seeds: runs are
// grouped (by a sweep's axes, or by the settings in which they differ apart from the seed), and for
// each group and checkpoint (rollouts spent) the mean ± standard deviation over its runs of the
// mean policy's return and of every metric the task logs. Runs that are missing, unfinished or
// unreadable are named, never silently left out of a figure without saying so.
//
// Files written into the report folder: report.csv (group, rollouts, runs, return mean/std,
// <metric> mean/std …), report.md (a table per group at the last checkpoint, and the runs that
// are missing or failed), report.png (gnuplot: return mean ± std over rollouts per group).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "lsps/run/sweep.hpp"

namespace lsps::run {

enum class RunState {
  kFinished,    // summary.json says finished
  kUnfinished,  // started, not finished (running, stopped, killed): resumable
  kMissing,     // no run in the folder
  kFailed,      // a run folder whose files cannot be read
};
const char* to_string(RunState s);

struct RunOutcome {
  std::string id;
  std::filesystem::path folder;
  std::string group;   // filled by the caller (sweep) or by group_by_settings
  RunState state = RunState::kMissing;
  std::string problem;  // why not finished / failed
  std::map<std::string, std::string> settings;  // settings.toml flattened ("run.algorithm" → "peppcer")
  std::vector<std::string> columns;             // curve.csv's header
  std::vector<std::vector<double>> curve;       // its rows (nan where empty)
  double first_success_rollouts = -1.0;         // summary.json's first_success (-1: none)
  bool has_success_metric = false;              // the task reports one (curve.csv has eval_success)
};

// Reads one run folder (settings.toml, curve.csv, summary.json). Never throws for a bad folder:
// the state and the problem say what was wrong.
RunOutcome read_run_outcome(const std::filesystem::path& folder, const std::string& id);

// The runs of a sweep, each grouped by its assignment.
std::vector<RunOutcome> read_sweep_outcomes(const Sweep& sweep);

// Groups arbitrary run folders by the settings in which they differ, except the seed and the
// output folder ("algorithm=power latent=5"; "all" when they differ in nothing else).
void group_by_settings(std::vector<RunOutcome>& runs);

struct Checkpoint {
  double rollouts = 0.0;
  int runs = 0;  // finished runs of the group that reached it
  std::vector<double> mean, stddev;  // per value column (Report::value_columns); std over runs (n − 1; 0 for one run)
};

struct ReportGroup {
  std::string name;
  std::vector<std::string> run_ids;  // the finished runs merged
  std::vector<Checkpoint> checkpoints;
  std::vector<double> first_success_rollouts;  // of the runs that had one
  int runs_without_success = 0;                // runs of a task with a success metric that never succeeded
};

struct Report {
  std::vector<std::string> value_columns;  // "eval_return" and the curve's "eval_<metric>" columns
  std::vector<ReportGroup> groups;          // in order of first appearance
  std::vector<RunOutcome> not_merged;       // missing, unfinished, failed
  std::size_t runs_total = 0;
};

// Merges the finished runs (a group's runs must share their checkpoints' rollouts: the same schedule).
Report merge_runs(const std::vector<RunOutcome>& runs);

// Writes report.csv, report.md and (with gnuplot; `plot_error` says why not) report.png.
void write_report(const std::filesystem::path& dir, const Report& report, const std::string& title,
                  std::string& plot_error);

}  // namespace lsps::run
