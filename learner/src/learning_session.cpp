#include "lsps/learner/learning_session.hpp"

#include <algorithm>
#include <stdexcept>

namespace lsps::learner {
namespace {

constexpr int kMaxEvalAttempts = 3;
// A task that rejects this many episodes in one round (× H) is broken, not noisy.
constexpr int kMaxRejectedPerRoundFactor = 10;

bool same_theta(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a - b).cwiseAbs().maxCoeff() <= 1e-12;
}

}  // namespace

LearningSession::LearningSession(std::unique_ptr<Learner> l, int iterations, bool evaluate,
                                 std::uint64_t seed, SampleOrder order)
    : learner_(std::move(l)),
      iterations_(iterations),
      evaluate_(evaluate),
      order_(order),
      batch_size_(learner_->rollouts_per_update()),
      rng_(seed),
      eval_needed_(evaluate) {
  if (iterations_ < 1) throw std::invalid_argument("iterations must be >= 1");
  history_.emplace_back();
  history_.back().policy_version = learner_->version();
}

IterationPoint& LearningSession::point(int r) {
  while (static_cast<int>(history_.size()) <= r) {
    history_.emplace_back();
    history_.back().iteration = static_cast<int>(history_.size()) - 1;
  }
  return history_[static_cast<std::size_t>(r)];
}

bool LearningSession::done() const {
  return round_ >= iterations_ && !eval_needed_ && !eval_outstanding_ && outstanding_samples_.empty();
}

bool LearningSession::propose_evaluation(EpisodeParams& out) {
  if (!eval_needed_ || eval_outstanding_) return false;
  const Eigen::MatrixXd mean = learner_->mean_theta();
  if (!rt::ok(out.resize({static_cast<int>(mean.rows()), static_cast<int>(mean.cols()), 0})))
    throw std::runtime_error("the mean policy does not fit the RT capacity");
  out.theta = mean;
  out.episode_id = next_id_++;
  out.policy_version = learner_->version();
  out.evaluation = true;
  outstanding_eval_ = mean;
  eval_outstanding_ = true;
  return true;
}

bool LearningSession::propose_sample(EpisodeParams& out) {
  if (round_ >= iterations_) return false;
  if (order_ == SampleOrder::kAfterEvaluation && (eval_needed_ || eval_outstanding_)) return false;
  if (static_cast<int>(batch_.size() + outstanding_samples_.size()) >= batch_size_) return false;
  const Result r = learner_->propose(rng_, out);
  if (!r) throw std::runtime_error("the learner could not propose an episode: " + r.error);
  out.episode_id = next_id_++;
  out.evaluation = false;
  outstanding_samples_.push_back(out.theta.cast<double>());
  return true;
}

bool LearningSession::next_episode(EpisodeParams& out) {
  return propose_evaluation(out) || propose_sample(out);
}

LearningSession::Event LearningSession::replay(LoggedEpisode& e) {
  auto scratch = std::make_unique<EpisodeParams>();
  bool continued = false;
  if (e.kind == EpisodeKind::kEvaluation) {
    if (!eval_outstanding_ && !propose_evaluation(*scratch)) {
      // The end of a shorter run whose guard rejected its last update's policy: it went back at
      // once and evaluated the restored policy. With more iterations the rejection would have
      // waited for the next update, so that evaluation is not expected here; it is replayed as the
      // shorter run did it (the restore now; with samples after the evaluation the learner already
      // went back), and its Θ is checked against the restored mean in accept().
      const bool ended_on_restore = guard_rejected_round_ == round_ && round_ > 0 && batch_.empty() &&
                                    outstanding_samples_.empty();
      if (!ended_on_restore)
        throw std::runtime_error("rollout log: episode " + std::to_string(e.episode_id) +
                                 " is an evaluation where these settings expect none");
      learner_->restore_now();
      eval_needed_ = true;
      propose_evaluation(*scratch);
      continued = true;
    }
  } else if (outstanding_samples_.empty() && !propose_sample(*scratch)) {
    throw std::runtime_error("rollout log: episode " + std::to_string(e.episode_id) +
                             " is a sample beyond what these settings run (more iterations in the log?)");
  }
  next_id_ = std::max(next_id_, e.episode_id + 1);  // ids stay unique after the resume
  Event ev = accept(e);
  if (continued) {
    ev.continued_after_restore = true;
    ev.message = "the run had ended after update " + std::to_string(round_) +
                 " on the guard's restore (episode " + std::to_string(e.episode_id) +
                 " evaluated the restored policy); it goes on from that policy";
  }
  return ev;
}

LearningSession::Event LearningSession::accept(LoggedEpisode& e) {
  Event ev;
  ++counters_.episodes;
  const bool usable = e.usable();
  e.rejected = !usable;
  e.derive_task_success();
  if (!usable) {
    ev.rejected = true;
    if (e.aborted || !e.completed) {
      ++counters_.rejected_aborted;
      ev.message = "episode " + std::to_string(e.episode_id) + " rejected: aborted (bus fault)";
    } else {
      ++counters_.rejected_nonfinite;
      ev.message = "episode " + std::to_string(e.episode_id) + " rejected: non-finite reward";
    }
  }
  if (e.kind == EpisodeKind::kEvaluation) {
    if (!eval_outstanding_)
      throw std::runtime_error("episode " + std::to_string(e.episode_id) + ": an evaluation nobody proposed");
    if (!same_theta(e.theta, outstanding_eval_))
      throw std::runtime_error("episode " + std::to_string(e.episode_id) +
                               ": its theta is not the mean policy of this run (a log of other settings?)");
    e.iteration = static_cast<std::uint64_t>(round_);
    eval_outstanding_ = false;
    ++eval_attempts_;
    if (usable || eval_attempts_ >= kMaxEvalAttempts) {
      eval_needed_ = false;
      eval_attempts_ = 0;
      IterationPoint& p = point(round_);
      p.policy_version = learner_->version();
      if (usable) {
        p.eval_return = e.total_return();
        p.eval_metrics = e.metrics;
        best_return_ = std::max(best_return_, p.eval_return);
        ev.evaluation_recorded = true;
      }
      p.best_return = best_return_;
      p.wall_s = e.wall_s;
      // The guard: after the last update the learner goes back at once and the restored policy is
      // evaluated again, so that the run's result is the policy it ends with (policy.lsps). Before
      // that, with samples alongside the evaluation, the next update starts from the best policy
      // (the batch proposed with this evaluation keeps coming from the rejected one, however far
      // sampling ran ahead, so runs and resumes stay bit-exact); with samples after it, the learner
      // goes back at once and this round's batch is sampled around the best policy (whose
      // evaluation is already known, so it is not run again). The curve keeps the rejected
      // policy's evaluation: it is a measurement.
      const bool last = round_ >= iterations_;
      const bool now = last || order_ == SampleOrder::kAfterEvaluation;
      if (usable && learner_->observe_evaluation(EvaluationOutcome{p.eval_return, e.task_success, e.metrics}, now)) {
        ++counters_.guard_rejections;
        guard_rejected_round_ = round_;
        ev.guard_rejected = true;
        ev.guard_restored = now;
        ev.message = "guard: the mean policy of update " + std::to_string(round_) + " (episode " +
                     std::to_string(e.episode_id) + ") returned " + std::to_string(p.eval_return);
        for (const auto& [name, value] : e.metrics) ev.message += " " + name + "=" + std::to_string(value);
        const std::string back = "; back to the best evaluated policy (version " + std::to_string(learner_->version()) + ")";
        ev.message += last  ? back
                      : now ? back + ", which this round's samples come from"
                            : "; rejected: the next update starts from the best evaluated policy";
        if (last) eval_needed_ = true;
      }
    }
    if (update_waits_for_evaluation_ && !eval_needed_) {
      update_waits_for_evaluation_ = false;
      run_update(ev, e.wall_s);
    }
    return ev;
  }
  // A sample.
  if (outstanding_samples_.empty())
    throw std::runtime_error("episode " + std::to_string(e.episode_id) + ": a sample nobody proposed");
  if (!same_theta(e.theta, outstanding_samples_.front()))
    throw std::runtime_error("episode " + std::to_string(e.episode_id) +
                             ": its theta is not the one this run proposed (a log of other settings or seed?)");
  outstanding_samples_.pop_front();
  e.iteration = static_cast<std::uint64_t>(round_);
  if (!usable) {
    if (++rejected_this_round_ > kMaxRejectedPerRoundFactor * batch_size_)
      throw std::runtime_error("the task rejected " + std::to_string(rejected_this_round_) +
                               " episodes in one iteration (non-finite rewards or bus faults): stopping");
    return ev;
  }
  best_return_ = std::max(best_return_, e.total_return());
  batch_.push_back(e.rollout());
  ++counters_.samples_used;
  if (static_cast<int>(batch_.size()) == batch_size_) {
    // The round's evaluation is not in yet (it was aborted and its retry runs after the samples
    // already handed out): the update waits for it. So policy k is always evaluated before update
    // k + 1, whatever the timing, and a replay, which proposes episodes only as the log asks for
    // them, takes the same decisions as the live run.
    if (eval_needed_) update_waits_for_evaluation_ = true;
    else run_update(ev, e.wall_s);
  }
  return ev;
}

void LearningSession::run_update(Event& ev, double wall_s) {
  Eigen::VectorXd returns(static_cast<Eigen::Index>(batch_.size()));
  for (std::size_t i = 0; i < batch_.size(); ++i) returns(static_cast<Eigen::Index>(i)) = batch_[i].total_return();
  const Result r = learner_->update(batch_);
  ev.updated = true;
  ev.update_ok = r.ok;
  if (!r) {
    ++counters_.update_failures;
    ev.message = "update " + std::to_string(round_ + 1) + " failed, the policy stays: " + r.error;
  }
  batch_.clear();
  rejected_this_round_ = 0;
  ++round_;
  IterationPoint& p = point(round_);
  p.iteration = round_;
  p.policy_version = learner_->version();
  p.rollouts = static_cast<int>(counters_.samples_used);
  p.batch_mean_return = returns.mean();
  p.batch_max_return = returns.maxCoeff();
  p.best_return = best_return_;
  p.wall_s = wall_s;
  p.update_ok = r.ok;
  p.update_error = r.error;
  eval_needed_ = evaluate_;
}

}  // namespace lsps::learner
