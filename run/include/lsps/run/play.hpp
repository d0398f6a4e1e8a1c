// Plays a fixed Θ (the mean policy of a policy file) for K noise-free episodes on a rig, with the
// same RT thread as a training run: the episodes' returns and the last one's metrics.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "lsps/run/options.hpp"
#include "lsps/run/rig.hpp"
#include "lsps/run/summary.hpp"

namespace lsps::run {

struct PlayReport {
  std::vector<double> returns;
  std::vector<std::pair<std::string, double>> metrics;  // of the last episode
  std::uint64_t episodes_aborted = 0;
  RtReport rt;
};

// Throws RunError: kSettings (bad sizes, K < 1), kBackend (silent bus), kRun (the episodes did not
// finish within `timeout_s` of wall time per episode, e.g. a drive that stays faulted).
PlayReport play(Rig& rig, const Eigen::MatrixXd& theta, std::uint64_t policy_version, int episodes,
                const LoopOptions& loop, double timeout_s_per_episode = 60.0);

}  // namespace lsps::run
