// The learning curve of a run: curve.csv (one row per evaluated policy: after 0, 1, … updates) and
// curve.png drawn by gnuplot (the evaluation return, the batch mean return and the task's primary
// metric over the rollouts spent).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lsps/learner/learning_session.hpp"

namespace lsps::learner::store {

std::string curve_csv(const std::vector<IterationPoint>& history, const std::vector<std::string>& metric_names);

// Writes curve.csv atomically into `dir`.
void write_curve_csv(const std::filesystem::path& dir, const std::vector<IterationPoint>& history,
                     const std::vector<std::string>& metric_names);

// Runs gnuplot on `csv` to draw `png`. Returns false (and why in `error`) when gnuplot is missing
// or fails; the CSV is the record, the plot a convenience.
bool plot_curve(const std::filesystem::path& csv, const std::filesystem::path& png, const std::string& title,
                const std::vector<std::string>& metric_names, const std::string& primary_metric,
                std::string& error);

}  // namespace lsps::learner::store
