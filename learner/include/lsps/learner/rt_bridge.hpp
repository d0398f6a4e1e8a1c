// Conversions at the learner/RT handoff, on the learner's side: fixed-capacity rt records in,
// dynamic Eigen out. The RT side never sees these types.
#pragma once

#include <Eigen/Core>

#include "lsps/learner/rollout.hpp"
#include "lsps/rt/features.hpp"
#include "lsps/rt/rollout_record.hpp"

namespace lsps::learner {

// Φ as the learner uses it: P × T, column t is φ_t (the table stores one step per row).
template <class CapT>
Eigen::MatrixXd feature_matrix(const rt::FeatureTable<CapT>& table) {
  return table.table().template cast<double>().transpose();
}

template <class CapT>
Rollout to_rollout(const rt::RolloutRecord<CapT>& rec) {
  Rollout r;
  r.theta = rec.theta.template cast<double>();
  r.latent_z = rec.latent_z.template cast<double>();
  r.noise_e = rec.noise_e.template cast<double>();
  r.actions = rec.actions.topRows(rec.steps).template cast<double>().transpose();  // D × T
  r.rewards = rec.rewards.head(rec.steps).template cast<double>();
  r.terminal_reward = static_cast<double>(rec.terminal_reward);
  r.episode_id = rec.episode_id;
  r.policy_version = rec.policy_version;
  r.completed = rec.completed;
  r.aborted = rec.aborted;
  r.reward_nonfinite = rec.reward_nonfinite;
  return r;
}

}  // namespace lsps::learner
