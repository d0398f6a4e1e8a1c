// One episode as the run folder keeps it (dynamic Eigen, learner side of the handoff): the
// learner's own record of it (learner::Rollout: Θ, the noise Z and E it was drawn with, the
// actions, the rewards, the flags) and what only the run folder needs besides (the commanded and
// measured joints, how the schedule treated it). One record type on the
// learner's side: a LoggedEpisode is a Rollout with more, so what the learner learns from is the
// very object the log holds (rollout()), not a copy made by a second conversion.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lsps/learner/rollout.hpp"
#include "lsps/learner/rt_bridge.hpp"
#include "lsps/rt/capacity.hpp"
#include "lsps/rt/rollout_record.hpp"

namespace lsps::learner {

using Cap = rt::DefaultCapacity;

enum class EpisodeKind : std::uint32_t {
  kSample = 0,      // exploration episode of a batch
  kEvaluation = 1,  // the noise-free mean policy (the learning curve)
};

struct LoggedEpisode : Rollout {
  // From Rollout: theta (D × P), latent_z (P × N; 0 columns for PoWER/CMA-ES/evaluation), noise_e
  // (D × P), actions (D × T, column t is a_t = Θ φ_t; the log file stores it T × D), rewards (T),
  // terminal_reward, episode_id, policy_version, completed, aborted, reward_nonfinite, task_success,
  // metrics (task-defined, e.g. head_height_m), total_return(), metric().
  EpisodeKind kind = EpisodeKind::kSample;
  bool rejected = false;          // not given to the learner (aborted or non-finite)
  std::uint64_t iteration = 0;    // the update this episode belongs to (0-based)
  double wall_s = 0.0;            // run time (over all sessions) when it was logged

  Eigen::MatrixXd q_cmd_rad;  // T × D
  Eigen::MatrixXd q_meas_rad; // T × D
  Eigen::VectorXd start_q_cmd_rad;  // D
  std::uint32_t position_clamps = 0, velocity_clamps = 0, nonfinite_actions = 0;

  LoggedEpisode() { completed = false; }  // a default LoggedEpisode ran nothing yet

  bool usable() const { return completed && !aborted && !reward_nonfinite && std::isfinite(total_return()); }
  // Rollout::task_success from the metrics (call after they are filled in: the session does on
  // accept, the rollout log's reader on decode).
  void derive_task_success() { task_success = metrics_say_success(metrics); }
  // The learner's part, as the learner takes it (a batch is a vector of Rollouts).
  const Rollout& rollout() const { return *this; }
};

// Copies the fixed-capacity record the RT thread published (on the learner's side), joined with the
// learner's copy of what it sent; the Rollout part is rt_bridge's to_rollout(), the one conversion
// of a record into what the learner learns from.
LoggedEpisode from_record(SentEpisode sent, const rt::RolloutRecord<Cap>& rec, EpisodeKind kind);

}  // namespace lsps::learner
