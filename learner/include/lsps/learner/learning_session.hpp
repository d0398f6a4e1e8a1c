// The learner thread's bookkeeping: which episode runs next, which finished episodes form a batch,
// when to update. A deterministic state machine driven by the sequence of finished episodes, so
// replaying a rollout log through a fresh session (same settings) rebuilds exactly the state of the
// interrupted run — learner, random stream and learning curve — which is how `--resume` works.
//
// Rounds r = 0..iterations: round r first evaluates the policy after r updates (a noise-free mean
// episode, if evaluation is on), then, for r < iterations, samples H episodes and updates. Episodes
// that come back aborted or with a non-finite reward are rejected (counted, logged, never given to
// the learner) and replaced, so every update sees H usable rollouts; the policy stays as it was.
//
// When a round's samples are proposed (SampleOrder): alongside its evaluation (the default, so the
// RT side never waits), or only once the evaluation is in. With a guard, the second order samples
// a rejected policy's round around the best evaluated policy instead: the learner goes back at once,
// not at the next update, and no batch is spent around a policy already known to be worse.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "lsps/learner/logged_episode.hpp"
#include "lsps/learner/learner.hpp"
#include "lsps/rt/episode_params.hpp"
#include "lsps/rt/rng.hpp"

namespace lsps::learner {

struct IterationPoint {
  int iteration = 0;                 // updates done when the policy was evaluated
  std::uint64_t policy_version = 0;
  int rollouts = 0;                  // usable sample rollouts spent so far
  double eval_return = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<std::string, double>> eval_metrics;
  double batch_mean_return = std::numeric_limits<double>::quiet_NaN();  // of the batch that led here
  double batch_max_return = std::numeric_limits<double>::quiet_NaN();
  double best_return = std::numeric_limits<double>::quiet_NaN();        // best so far, any episode
  double wall_s = 0.0;
  bool update_ok = true;
  std::string update_error;
};

struct SessionCounters {
  std::uint64_t episodes = 0;           // accepted (run) episodes, all kinds
  std::uint64_t samples_used = 0;       // given to the learner
  std::uint64_t rejected_nonfinite = 0; // NaN/Inf reward
  std::uint64_t rejected_aborted = 0;   // bus fault / not completed
  std::uint64_t update_failures = 0;    // the learner refused a batch (policy kept)
  std::uint64_t guard_rejections = 0;   // evaluations worse than the guard allows (next update from the best policy)
};

enum class SampleOrder {
  kWithEvaluation,   // a round's samples are proposed while its evaluation runs
  kAfterEvaluation,  // a round's samples wait for its evaluation (and the guard's verdict on it)
};

class LearningSession {
 public:
  using EpisodeParams = rt::EpisodeParams<Cap>;

  LearningSession(std::unique_ptr<Learner> learner, int iterations, bool evaluate,
                  std::uint64_t seed, SampleOrder order = SampleOrder::kWithEvaluation);

  // The next episode to run, if one can be decided now (an evaluation first, then samples while the
  // batch is short). Returns false when the session waits for results or is done.
  bool next_episode(EpisodeParams& out);

  struct Event {
    bool updated = false;        // an update ran (successfully or not) after this episode
    bool update_ok = false;
    bool rejected = false;
    bool evaluation_recorded = false;
    bool guard_rejected = false; // the guard rejected the evaluated policy (message says so)
    bool guard_restored = false; // ... and the learner went back to the best policy at once (a new
                                 // version, to be saved): after the last update (then evaluated
                                 // again), or with SampleOrder::kAfterEvaluation
    bool continued_after_restore = false;  // replay: a run that ended on the guard's restore goes on
                                 // (more iterations than it was run with; message says so)
    std::string message;         // rejection or update error, for the log
  };
  // A finished episode, in the order episodes ran. Sets e.iteration and e.rejected. Throws
  // std::runtime_error when it is not the episode the session proposed (a log that does not belong
  // to these settings, or a bug).
  Event accept(LoggedEpisode& e);
  // Replaying a logged episode: proposes what the live run proposed at that point, checks that the
  // log holds exactly that, and accepts it. A run that ended on the guard's restore (it rejected
  // what was then the last update's policy, went back at once and evaluated the restored policy)
  // can be replayed with more iterations: the restore is carried out where the shorter run did it,
  // and the run goes on from the policy it ended with (not the run a larger N from the start gives:
  // there the rejection waits for the next update).
  Event replay(LoggedEpisode& e);

  bool done() const;
  int round() const { return round_; }
  int iterations() const { return iterations_; }
  int batch_size() const { return batch_size_; }
  const Learner& learner() const { return *learner_; }
  const std::vector<IterationPoint>& history() const { return history_; }
  const SessionCounters& counters() const { return counters_; }
  double best_return() const { return best_return_; }
  std::uint64_t next_episode_id() const { return next_id_; }

 private:
  bool propose_evaluation(EpisodeParams& out);
  bool propose_sample(EpisodeParams& out);
  void run_update(Event& ev, double wall_s);
  IterationPoint& point(int round);

  std::unique_ptr<Learner> learner_;
  int iterations_;
  bool evaluate_;
  SampleOrder order_;
  int batch_size_;
  rt::Rng rng_;
  int round_ = 0;
  bool eval_needed_;
  bool eval_outstanding_ = false;
  bool update_waits_for_evaluation_ = false;  // the batch is full, the round's evaluation is not in
  int eval_attempts_ = 0;
  std::deque<Eigen::MatrixXd> outstanding_samples_;  // Θ of proposed, not yet finished samples
  Eigen::MatrixXd outstanding_eval_;
  RolloutBatch batch_;
  int rejected_this_round_ = 0;
  int guard_rejected_round_ = -1;  // the round whose evaluation the guard last rejected
  std::vector<IterationPoint> history_;
  SessionCounters counters_;
  double best_return_ = -std::numeric_limits<double>::infinity();
  std::uint64_t next_id_ = 1;
};

}  // namespace lsps::learner
