// One episode as the run folder keeps it (dynamic Eigen, learner side of the handoff): what was
// executed (Θ, the noise Z and E it was drawn with), what happened (rewards, commanded and measured
// joint positions, the task's end-of-episode metrics) and how the learner treated it.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lsps/learner/rollout.hpp"
#include "lsps/rt/capacity.hpp"
#include "lsps/rt/rollout_record.hpp"

namespace lsps::learner {

using Cap = rt::DefaultCapacity;

enum class EpisodeKind : std::uint32_t {
  kSample = 0,      // exploration episode of a batch
  kEvaluation = 1,  // the noise-free mean policy (the learning curve)
};

struct LoggedEpisode {
  EpisodeKind kind = EpisodeKind::kSample;
  bool completed = false;
  bool aborted = false;           // a bus fault cut it short
  bool reward_nonfinite = false;  // the task returned NaN/Inf
  bool rejected = false;          // not given to the learner (aborted or non-finite)
  std::uint64_t episode_id = 0;
  std::uint64_t policy_version = 0;
  std::uint64_t iteration = 0;    // the update this episode belongs to (0-based)
  double wall_s = 0.0;            // run time (over all sessions) when it was logged

  Eigen::MatrixXd theta;     // D × P
  Eigen::MatrixXd latent_z;  // P × N (0 columns for PoWER/CMA-ES/evaluation)
  Eigen::MatrixXd noise_e;   // D × P
  Eigen::VectorXd rewards;   // T
  double terminal_reward = 0.0;
  Eigen::MatrixXd actions;    // T × D, a_t = Θ φ_t
  Eigen::MatrixXd q_cmd_rad;  // T × D
  Eigen::MatrixXd q_meas_rad; // T × D
  Eigen::VectorXd start_q_cmd_rad;  // D
  std::uint32_t position_clamps = 0, velocity_clamps = 0, nonfinite_actions = 0;
  std::vector<std::pair<std::string, double>> metrics;  // task-defined (e.g. head_height_m)

  double total_return() const { return rewards.sum() + terminal_reward; }
  bool usable() const { return completed && !aborted && !reward_nonfinite && std::isfinite(total_return()); }
  double metric(const std::string& name, double fallback = 0.0) const {
    for (const auto& [n, v] : metrics)
      if (n == name) return v;
    return fallback;
  }
  Rollout to_rollout() const;
};

// Copies the fixed-capacity record the RT thread published (on the learner's side).
LoggedEpisode from_record(const rt::RolloutRecord<Cap>& rec, EpisodeKind kind);

}  // namespace lsps::learner
