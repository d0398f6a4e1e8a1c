// A sweep: many deterministic runs from one manifest (TOML), each `lsps train --seed S --out
// OUT/ID` with its own settings, so that any engine can execute them in any order and on any host:
// GNU parallel on one machine or over ssh, a Slurm job array (SLURM_ARRAY_TASK_ID indexes the
// runs), or a plain loop. The run library only expands the manifest; executing a run is the
// caller's (the lsps command: `lsps sweep M --index I`), merging the results is report.hpp's.
//
// Manifest (paths relative to the manifest's folder):
//   out    = "runs/fig3"                 # the sweep's folder: run ID is written to OUT/ID
//   config = "arm-ik.toml"               # the base settings file of every run (optional)
//   seeds  = [1, 2, 3]                   # or { from = 1, to = 10 }
//   set    = ["run.iterations=50"]       # overrides every run gets (optional)
//   [axes]                               # the runs are the product of these values (× seeds);
//   "run.algorithm" = ["peppcer", "power"]   # a key is a setting, its values strings, numbers or bools;
//   "policy.latent" = [2, 5]                 # nested tables ([axes.policy] latent = …) mean the same
// Runs are numbered 0..N-1: axes in key order (the last axis fastest), the seed innermost, so the
// numbering never depends on the engine.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lsps::run {

struct SweepError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SweepRun {
  std::size_t index = 0;
  std::string id;                 // folder name under the sweep's out, e.g. "algorithm-power_latent-5_seed-3"
  std::int64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> assignment;  // (axis key, value) of this run
  std::vector<std::string> overrides;  // "key=value": the manifest's set, then the assignment
  std::filesystem::path folder;   // out / id
  // The group the run belongs to (its assignment without the seed), e.g. "algorithm=power latent=5".
  std::string group() const;
};

struct Sweep {
  std::filesystem::path manifest;
  std::filesystem::path out;
  std::filesystem::path config;   // empty: the defaults
  std::vector<std::string> sets;
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  std::vector<std::int64_t> seeds;
  std::vector<SweepRun> runs;
};

// Throws SweepError naming the origin and the problem (and the line, for TOML errors).
Sweep parse_sweep(const std::string& toml_text, const std::string& origin, const std::filesystem::path& base_dir);
Sweep load_sweep(const std::filesystem::path& manifest);

// The command line of one run: `<lsps> train [--config C] --set k=v … --seed S --out DIR --quiet`,
// each word quoted for a POSIX shell.
std::string train_command(const Sweep& sweep, const SweepRun& run, const std::string& lsps_executable);

// A Slurm batch script for the whole sweep as a job array: each task runs
// `<lsps> sweep <manifest> --index $SLURM_ARRAY_TASK_ID`. Submit with `sbatch --array=0-<N-1>`
// (the script sets it too).
std::string slurm_script(const Sweep& sweep, const std::string& lsps_executable);

}  // namespace lsps::run
