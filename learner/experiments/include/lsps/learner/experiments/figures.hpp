// The paper's Fig. 3 and Fig. 4 experiments as library calls (the lsps CLI and lsps-experiment
// both call these). Each writes CSV and a gnuplot PNG into `out_dir` and returns its numbers.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lsps/learner/experiments/algorithms.hpp"
#include "lsps/learner/experiments/episode_runner.hpp"

namespace lsps::learner::experiments {

// The task of a run: the `links`-link arm tracking its circle over `steps` steps (the wiring
// supplies it from sim/arm: apps/include/lsps/apps/circle_task.hpp).
using TaskFactory = std::function<OfflineTask(int links, int steps)>;

struct ArmConfig {
  TaskFactory make_task;  // required
  int links = 20;
  int steps = 50;           // T
  int features = 19;        // P
  double feature_width = 0.0;  // phase units; 0 = centre spacing (rt::FeatureSettings)
  int iterations = 500;
  int seeds = 10;
  int threads = 2;
  std::uint64_t first_seed = 1;
  AlgorithmSettings algorithm{};
};

struct Curve {
  std::string name;
  std::vector<double> mean, stddev;       // per iteration 0..iterations, over seeds
  std::vector<std::vector<double>> runs;  // [seed][iteration]
  std::vector<int> effective_latent;      // [seed] PePPcEr's latent directions in use at the end (-1: not PePPcEr)
  std::vector<int> update_failures;       // [seed] updates refused (the policy stayed)
};

struct Fig3Result {
  std::vector<Curve> curves;
  double wall_s = 0.0;
};

// Fig. 3: all `algorithms` on the `links`-link arm.
Fig3Result run_fig3(const ArmConfig& config, const std::vector<Algorithm>& algorithms, const std::string& out_dir);

struct Fig4Point {
  int latent = 0;
  double mean = 0.0, stddev = 0.0;  // over seeds of the metric averaged over the last `window` iterations
  double effective_latent_mean = 0.0;  // over seeds, at the end (= latent without ARD)
  int effective_latent_min = 0, effective_latent_max = 0;
  int update_failures = 0;             // over seeds
};
struct Fig4Baseline {
  std::string name, short_name;
  double mean = 0.0, stddev = 0.0;  // the same window metric as Fig4Point
  int update_failures = 0;          // over seeds
};
struct Fig4Result {
  std::vector<Fig4Point> points;
  std::vector<Fig4Baseline> baselines;
  double wall_s = 0.0;
};

// Fig. 4: PePPcEr (noise model from `noise`) for n = min_latent..max_latent, metric averaged over
// iterations [iterations − window, iterations]; each of `baselines` (no latent n) with the same
// metric, written to fig4_baselines.csv and drawn as a horizontal line with its ± std band.
// With config.algorithm.ard, n is PePPcEr's start n_max.
Fig4Result run_fig4(const ArmConfig& config, Algorithm peppcer_variant, int max_latent, int window,
                    const std::string& out_dir, const std::vector<Algorithm>& baselines = {}, int min_latent = 1);

// Runs fn(job) for job = 0..jobs−1 on `threads` std::threads (work queue); results are per job, so
// the outcome does not depend on scheduling.
void parallel_for(int jobs, int threads, const std::function<void(int)>& fn);

}  // namespace lsps::learner::experiments

namespace lsps::learner::experiments {
// The documented settings of the committed results (docs/results/README.md).
ArmConfig default_fig3_config();
ArmConfig default_fig4_config();
}  // namespace lsps::learner::experiments
