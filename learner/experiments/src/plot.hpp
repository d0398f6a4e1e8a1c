// CSV and gnuplot output of the experiments.
#pragma once

#include <string>
#include <vector>

#include "lsps/learner/experiments/figures.hpp"

namespace lsps::learner::experiments {

// Mean ± std over seeds for each iteration (columns iteration, <name>_mean, <name>_std, ...).
void write_curves_csv(const std::string& path, const std::vector<Curve>& curves, const std::vector<std::string>& columns);
// Runs gnuplot on `script` (written next to the PNG). Returns false if gnuplot failed.
bool run_gnuplot(const std::string& script_path, const std::string& script);

}  // namespace lsps::learner::experiments
