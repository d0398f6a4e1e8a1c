// One finished episode as the learner sees it (dynamic-size Eigen, not real-time). The RT side
// publishes rt::RolloutRecord; rt_bridge.hpp converts it here, on the learner's side of the handoff.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace lsps::learner {

// The episode metric by which a task says an episode did the task (1) or not (0); the same name as
// hal::kSuccessMetric, which the run library checks at compile time (the learner does not include
// the hal).
inline constexpr const char* kSuccessMetricName = "success";

using EpisodeMetrics = std::vector<std::pair<std::string, double>>;  // (name, value), as the task reports them

// The metric `name` of `metrics`, or `fallback` when the task did not report it.
inline double metric_or(const EpisodeMetrics& metrics, const std::string& name, double fallback) {
  for (const auto& [n, v] : metrics)
    if (n == name) return v;
  return fallback;
}

// Whether a task's episode metrics call the episode a success: kSuccessMetricName at >= 0.5 (false
// for a task without that metric). The one rule for the learner's Rollout::task_success and the
// run's time to skill.
inline bool metrics_say_success(const EpisodeMetrics& metrics) {
  for (const auto& [name, value] : metrics)
    if (name == kSuccessMetricName && value >= 0.5) return true;
  return false;
}

// Whether the task's metric `name` says the episode fell: below `below`, or NaN (a missing metric
// is no fall; an empty name, none at all). RewardWeightedOptions::fall_metric's one rule.
inline bool metrics_say_fall(const EpisodeMetrics& metrics, const std::string& name, double below) {
  if (name.empty()) return false;
  const double v = metric_or(metrics, name, below);
  return !(v >= below);
}

struct Rollout {
  Eigen::MatrixXd theta;     // Θ (D × P) the episode executed: a_t = Θ φ_t
  Eigen::MatrixXd latent_z;  // Z (P × N) it was drawn with; may be empty (CMA-ES, PoWER)
  Eigen::MatrixXd noise_e;   // E (D × P) it was drawn with; may be empty
  // Actions as executed, D × T (column t is a_t). Optional: when empty the learner uses Θ φ_t.
  // On a robot they differ from Θ φ_t only if the executor clamped or rejected something.
  Eigen::MatrixXd actions;
  Eigen::VectorXd rewards;   // r_t, t = 1..T (length T)
  double terminal_reward = 0.0;  // r_{T+1}
  std::uint64_t episode_id = 0;
  std::uint64_t policy_version = 0;
  bool completed = true;        // all T steps ran
  bool aborted = false;         // cut short by a fault: never used for learning
  bool reward_nonfinite = false;
  // The task called the episode a success (its "success" metric, kSuccessMetricName, was >= 0.5).
  // False for a task without one. Only RewardWeightedOptions::elitist_prefers_success reads it.
  bool task_success = false;
  // The task's episode metrics (e.g. head_fraction), for the rules that read one
  // (RewardWeightedOptions::fall_metric); may be empty.
  EpisodeMetrics metrics;

  double metric(const std::string& name, double fallback = 0.0) const { return metric_or(metrics, name, fallback); }
  // R = Σ_t r_t + r_{T+1} (paper eq. 2).
  double total_return() const { return rewards.sum() + terminal_reward; }
};

using RolloutBatch = std::vector<Rollout>;

}  // namespace lsps::learner
