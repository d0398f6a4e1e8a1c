// `lsps sweep` and `lsps report`: a sweep manifest (lsps::run::Sweep) expanded into deterministic
// `lsps train` runs for GNU parallel, Slurm or a loop, one of them run here by its index, and the
// run folders merged into one report (lsps::run::Report). Wiring only: the expansion and the merge
// are the run library's.
#pragma once

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "lsps/apps/rig.hpp"
#include "lsps/run/sweep.hpp"

namespace lsps::apps {

enum class SweepMode { kSummary, kList, kCommands, kCount, kIndex, kSlurmScript };

struct SweepOptions {
  std::filesystem::path manifest;
  SweepMode mode = SweepMode::kSummary;
  long long index = -1;                 // kIndex
  std::filesystem::path slurm_script;   // kSlurmScript: where to write it
  std::string lsps_executable;          // named in the commands and the script (default: this program)
  RigFactory rig_factory;               // kIndex (tests); empty: make_rig
  const std::atomic<bool>* stop_request = nullptr;
  bool quiet = true;
};

// Every run's settings (the manifest's config, its set, the assignment, the seed, the folder),
// validated. Throws CommandError (kExitUsage) naming the run.
Settings sweep_run_settings(const run::Sweep& sweep, const run::SweepRun& r);

// Prints to `out` (list, commands, count, summary), writes the Slurm script, or runs one run
// (resumed if it was started, skipped if it finished). Returns the exit code; throws CommandError.
int sweep_command(const SweepOptions& o, std::FILE* out);

struct ReportOptions {
  std::filesystem::path manifest;            // a sweep's runs (expected: missing ones are named) …
  std::vector<std::filesystem::path> folders;  // … or these run folders, grouped by their settings
  std::filesystem::path out;                 // default: <sweep out>/report, or ./report
};
// Writes report.csv / .md / .png and prints the table. Returns 0 when every run was merged, 4
// (kExitRun) when some are missing, unfinished or failed (the report is written all the same).
int report_command(const ReportOptions& o, std::FILE* out);

}  // namespace lsps::apps
