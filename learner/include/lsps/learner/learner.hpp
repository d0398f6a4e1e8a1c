// The one interface every learning algorithm implements: propose the next episode's parameters,
// update from a batch of finished rollouts. EM learners (PePPcEr, PoWER) sample Θ = M + W Zᵀ + E
// with rt::sample_episode, the same code the robot side uses; CMA-ES proposes its own candidates.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lsps/learner/result.hpp"
#include "lsps/learner/rollout.hpp"
#include "lsps/rt/capacity.hpp"
#include "lsps/rt/episode_params.hpp"
#include "lsps/rt/rng.hpp"

namespace lsps::learner {

// The fixed capacity of the handoff types the learner fills (32 joints, 32 features, 12 latent).
using Cap = rt::DefaultCapacity;
using EpisodeParams = rt::EpisodeParams<Cap>;

// One noise-free evaluation of the mean policy, as the learner's guard sees it.
struct EvaluationOutcome {
  double eval_return = 0.0;
  bool task_success = false;  // the task's success metric (kSuccessMetricName) said so
  EpisodeMetrics metrics;      // the task's episode metrics (may be empty)
};

class Learner {
 public:
  virtual ~Learner() = default;

  // Fills `out` with the next episode to run (Θ and the noise it was drawn with), drawing from `rng`.
  virtual Result propose(rt::Rng& rng, EpisodeParams& out) = 0;

  // One policy update from finished rollouts. On failure nothing changes and `error` says why;
  // aborted rollouts are dropped and counted in `rejected_rollouts`.
  virtual Result update(const RolloutBatch& batch) = 0;

  // Θ of the noise-free policy (D × P): what an evaluation episode runs.
  virtual Eigen::MatrixXd mean_theta() const = 0;

  // Rollouts the algorithm expects per update (CMA-ES: exactly λ).
  virtual int rollouts_per_update() const = 0;

  virtual std::string name() const = 0;

  // Number of policy changes so far: successful updates (and guard restores, below).
  virtual std::uint64_t version() const = 0;

  // The return of a noise-free evaluation of the current mean policy (Θ = mean_theta()). A learner
  // with a guard against updates that make the mean policy worse answers true when it rejects this
  // policy: the next update() then starts from the best policy it has seen evaluated instead (the
  // rollouts already sampled around the rejected one still count). With `now` the learner goes back
  // at once (the version advances): for the end of a run, when no update follows. Deferring to the
  // update keeps the policy fixed while a batch is sampled, however far sampling runs ahead.
  virtual bool observe_evaluation(double eval_return, bool now) {
    (void)eval_return;
    (void)now;
    return false;
  }
  // The same, with whether the task called the evaluation a success (its "success" metric), for a
  // guard that ranks a success above any return. What the session calls; by default the
  // success is ignored, so a learner written against the two-argument form keeps working.
  virtual bool observe_evaluation(double eval_return, bool task_success, bool now) {
    (void)task_success;
    return observe_evaluation(eval_return, now);
  }
  // The same, with the evaluation's episode metrics as the task reported them (name, value), for a
  // guard that reads one (RewardWeightedOptions::fall_metric). What the session calls; by
  // default the metrics are ignored (the three-argument form above).
  virtual bool observe_evaluation(const EvaluationOutcome& evaluation, bool now) {
    return observe_evaluation(evaluation.eval_return, evaluation.task_success, now);
  }

  // A restore the guard decided while deferring it (observe_evaluation with `now` false answered
  // true), carried out at once as `now` would have done it: the version advances. Returns false
  // when none is pending (the default: a learner without a guard). The session calls it when a run
  // that ended on such a restore is continued with more iterations (--resume --iterations N): the
  // run goes on from the policy it ended with.
  virtual bool restore_now() { return false; }

  // What the algorithm itself counts (name, count), beyond the session's counters: written into
  // the run's summary.json under "learner", so that a setting that acts only now and then can be
  // seen to have acted. Rebuilt with the learner's state when a run resumes (the episodes replay).
  virtual std::vector<std::pair<std::string, std::uint64_t>> counters() const { return {}; }
};

}  // namespace lsps::learner
