#include "lsps/learner/experiments/episode_runner.hpp"

#include <stdexcept>

namespace lsps::learner::experiments {

double trajectory_cost(const OfflineTask& task, const Eigen::MatrixXd& features, const Eigen::MatrixXd& theta) {
  return task.cost(theta * features);
}

std::vector<double> run_learning(learner::Learner& learner, const OfflineTask& task, const Eigen::MatrixXd& features,
                                 rt::Rng& rng, int iterations, int rollouts_per_iteration, RunStats* stats) {
  if (!task.rewards || !task.cost || task.steps < 1) throw std::invalid_argument("run_learning: an incomplete task");
  std::vector<double> curve;
  curve.reserve(static_cast<std::size_t>(iterations) + 1);
  curve.push_back(trajectory_cost(task, features, learner.mean_theta()));
  const long batch_size = learner.rollouts_per_update();
  const long budget = rollouts_per_iteration > 0 ? rollouts_per_iteration : batch_size;
  learner::RolloutBatch batch(static_cast<std::size_t>(batch_size));
  learner::EpisodeParams episode;
  Eigen::VectorXd rewards(task.steps);
  long used = 0;  // rollouts spent so far
  int updates = 0;
  for (int it = 1; it <= iterations; ++it) {
    while (used + batch_size <= it * budget) {
      for (learner::Rollout& r : batch) {
        if (learner::Result p = learner.propose(rng, episode); !p)
          throw std::runtime_error(learner.name() + " propose: " + p.error);
        r.theta = episode.theta;
        r.latent_z = episode.latent_z;
        r.noise_e = episode.noise_e;
        r.episode_id = episode.episode_id;
        r.policy_version = episode.policy_version;
        // a_t = Θ φ_t, formed once: the task scores it and the learner gets it as the executed
        // actions (as a run's record delivers them), instead of forming Θ φ again in its update.
        r.actions.noalias() = r.theta * features;
        task.rewards(r.actions, rewards);
        r.rewards = rewards;
        r.terminal_reward = 0.0;
      }
      if (learner::Result u = learner.update(batch); !u) {
        if (stats == nullptr)
          throw std::runtime_error(learner.name() + " update " + std::to_string(updates) + ": " + u.error);
        // The learner's policy stayed as it was; the rollouts were spent all the same.
        if (stats->update_failures++ == 0) stats->first_failure = "update " + std::to_string(updates + 1) + ": " + u.error;
      }
      used += batch_size;
      ++updates;
    }
    curve.push_back(trajectory_cost(task, features, learner.mean_theta()));
  }
  return curve;
}

}  // namespace lsps::learner::experiments
