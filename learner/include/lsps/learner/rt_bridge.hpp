// Conversions at the learner/RT handoff, on the learner's side: fixed-capacity rt records in,
// dynamic Eigen out. The RT side never sees these types.
//
// The RT side publishes only what happened (rt::RolloutRecord); what was asked — Θ, the noise
// Z, E it was drawn with, and the planned actions — stays here from the moment it is sent
// (EpisodesInFlight::sent) until its record comes back (take), and to_rollout joins the two by
// episode id.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <stdexcept>
#include <string>

#include "lsps/learner/rollout.hpp"
#include "lsps/rt/episode_params.hpp"
#include "lsps/rt/features.hpp"
#include "lsps/rt/rollout_record.hpp"

namespace lsps::learner {

// Φ as the learner uses it: P × T, column t is φ_t (the table stores one step per row).
template <class CapT>
Eigen::MatrixXd feature_matrix(const rt::FeatureTable<CapT>& table) {
  return table.table().template cast<double>().transpose();
}

// The learner's copy of one episode it handed to the RT side.
struct SentEpisode {
  std::uint64_t episode_id = 0;
  Eigen::MatrixXd theta;     // D × P
  Eigen::MatrixXd latent_z;  // P × N
  Eigen::MatrixXd noise_e;   // D × P
  Eigen::MatrixXd actions;   // the plan a_t = Θ φ_t, D × T (column t; empty if none was planned)
};

template <class CapT>
SentEpisode sent_episode(const rt::EpisodeParams<CapT>& p) {
  SentEpisode s;
  s.episode_id = p.episode_id;
  s.theta = p.theta.template cast<double>();
  s.latent_z = p.latent_z.template cast<double>();
  s.noise_e = p.noise_e.template cast<double>();
  s.actions = p.actions.template cast<double>().transpose();
  return s;
}

// Episodes sent and not yet back, oldest first. One executor runs them in the order sent, but it
// may drop one it rejects (params_rejected): take() skips those, and an id that was never sent is an
// error (a record from another run's channel), never a silent mismatch.
class EpisodesInFlight {
 public:
  template <class CapT>
  void sent(const rt::EpisodeParams<CapT>& p) { sent_.push_back(sent_episode(p)); }
  SentEpisode take(std::uint64_t episode_id) {
    while (!sent_.empty() && sent_.front().episode_id != episode_id) sent_.pop_front();
    if (sent_.empty())
      throw std::runtime_error("episode " + std::to_string(episode_id) +
                               ": a rollout for an episode this run did not send");
    SentEpisode s = std::move(sent_.front());
    sent_.pop_front();
    return s;
  }
  std::size_t size() const { return sent_.size(); }

 private:
  std::deque<SentEpisode> sent_;
};

template <class CapT>
Rollout to_rollout(SentEpisode sent, const rt::RolloutRecord<CapT>& rec) {
  if (sent.episode_id != rec.episode_id)
    throw std::invalid_argument("to_rollout: the record of episode " + std::to_string(rec.episode_id) +
                                " joined with episode " + std::to_string(sent.episode_id));
  Rollout r;
  r.theta = std::move(sent.theta);
  r.latent_z = std::move(sent.latent_z);
  r.noise_e = std::move(sent.noise_e);
  // The raw actions the executor ran, steps 0..steps−1 of the plan (before mode and limits).
  if (sent.actions.cols() < rec.steps)
    throw std::invalid_argument("to_rollout: episode " + std::to_string(rec.episode_id) + " ran " +
                                std::to_string(rec.steps) + " steps of a plan of " +
                                std::to_string(sent.actions.cols()));
  r.actions = sent.actions.leftCols(rec.steps);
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
