#include "lsps/learner/logged_episode.hpp"

#include "lsps/learner/rt_bridge.hpp"

namespace lsps::learner {

Rollout LoggedEpisode::to_rollout() const {
  Rollout r;
  r.theta = theta;
  r.latent_z = latent_z;
  r.noise_e = noise_e;
  r.actions = actions.transpose();  // D × T
  r.rewards = rewards;
  r.terminal_reward = terminal_reward;
  r.episode_id = episode_id;
  r.policy_version = policy_version;
  r.completed = completed;
  r.aborted = aborted;
  r.reward_nonfinite = reward_nonfinite;
  return r;
}

LoggedEpisode from_record(const rt::RolloutRecord<Cap>& rec, EpisodeKind kind) {
  LoggedEpisode e;
  e.kind = kind;
  e.completed = rec.completed;
  e.aborted = rec.aborted;
  e.reward_nonfinite = rec.reward_nonfinite;
  e.episode_id = rec.episode_id;
  e.policy_version = rec.policy_version;
  e.theta = rec.theta.cast<double>();
  e.latent_z = rec.latent_z.cast<double>();
  e.noise_e = rec.noise_e.cast<double>();
  e.rewards = rec.rewards.head(rec.steps).cast<double>();
  e.terminal_reward = static_cast<double>(rec.terminal_reward);
  e.actions = rec.actions.topRows(rec.steps).cast<double>();
  e.q_cmd_rad = rec.q_cmd_rad.topRows(rec.steps).cast<double>();
  e.q_meas_rad = rec.q_meas_rad.topRows(rec.steps).cast<double>();
  e.start_q_cmd_rad = rec.start_q_cmd_rad.cast<double>();
  e.position_clamps = rec.position_clamps;
  e.velocity_clamps = rec.velocity_clamps;
  e.nonfinite_actions = rec.nonfinite_actions;
  if (!std::isfinite(e.total_return())) e.reward_nonfinite = true;
  e.rejected = !e.usable();
  return e;
}

}  // namespace lsps::learner
