#include "lsps/learner/reward_weighted.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

#include "lsps/rt/finite.hpp"
#include "lsps/rt/sampling.hpp"

namespace lsps::learner {

namespace {

// The one ranking the elite and the guard share: a higher class outranks a lower one whatever the
// returns (elite_class() and guard_class(): a success 2, a stand 1, a fall 0, each only where its
// option ranks by it), and within a class the higher return wins. `ties_win`: an
// equal return replaces the record (the guard, so a re-measured record follows its latest
// evaluation); the elite keeps the first of equal returns.
bool outranks(int cls, double value, int record_cls, double record_value, bool ties_win) {
  if (cls != record_cls) return cls > record_cls;
  return ties_win ? value >= record_value : value > record_value;
}

}  // namespace

RewardWeightedLearner::RewardWeightedLearner(Eigen::MatrixXd features, LatentPolicy initial,
                                             RewardWeightedOptions options)
    : features_(std::move(features)),
      policy_(std::move(initial)),
      options_(options),
      variance_floor_in_force_(options.variance_floor),
      memory_(options.weighting.importance_best_k) {
  if (Result r = validate(policy_); !r) throw std::invalid_argument(r.error);
  if (Result r = validate(options_.weighting); !r) throw std::invalid_argument(r.error);
  if (features_.rows() != policy_.features() || features_.cols() < 1)
    throw std::invalid_argument("features must be P x T with P = columns of M");
  if (!features_.allFinite() || (features_.colwise().squaredNorm().array() <= 0.0).any())
    throw std::invalid_argument("features must be finite with no all-zero step");
  if (!(options_.variance_floor > 0.0) || !(options_.variance_ceiling >= options_.variance_floor))
    throw std::invalid_argument("need 0 < variance_floor <= variance_ceiling");
  if (!(options_.ridge_relative >= 0.0)) throw std::invalid_argument("ridge_relative must be >= 0");
  if (options_.rollouts_per_update < 1) throw std::invalid_argument("rollouts_per_update must be >= 1");
  if (!(options_.guard_fraction >= 0.0 && options_.guard_fraction <= 1.0))
    throw std::invalid_argument("guard_fraction must be in [0, 1]");
  if (std::isnan(options_.elitist_min_return) || options_.elitist_min_return == std::numeric_limits<double>::infinity())
    throw std::invalid_argument("elitist_min_return must be a number below +inf (-inf: from the first update)");
  if (!(options_.exploration_rate > 0.0 && options_.exploration_rate <= 1.0))
    throw std::invalid_argument("exploration_rate must be in (0, 1]");
  if (!(options_.elite_variance_floor == 0.0 ||
        (options_.elite_variance_floor > 0.0 && std::isfinite(options_.elite_variance_floor) &&
         options_.elite_variance_floor <= options_.variance_ceiling)))
    throw std::invalid_argument("elite_variance_floor must be 0 or in (0, variance_ceiling]");
  if (options_.elite_variance_floor > 0.0 && !options_.elitist_mean)
    throw std::invalid_argument("elite_variance_floor > 0 needs elitist_mean");
  if (!(options_.elite_miss_shrink > 0.0 && options_.elite_miss_shrink <= 1.0))
    throw std::invalid_argument("elite_miss_shrink must be in (0, 1]");
  if (options_.elite_from_evaluations && !(options_.elitist_mean && options_.elitist_prefers_success))
    throw std::invalid_argument("elite_from_evaluations needs elitist_mean and elitist_prefers_success");
  if (!std::isfinite(options_.fall_below)) throw std::invalid_argument("fall_below must be finite");
  if (options_.guard_prefers_standing && options_.fall_metric.empty())
    throw std::invalid_argument("guard_prefers_standing needs a fall_metric");
  if (options_.elitist_prefers_standing && !(options_.elitist_mean && !options_.fall_metric.empty()))
    throw std::invalid_argument("elitist_prefers_standing needs elitist_mean and a fall_metric");
  if (options_.elite_miss_shrink < 1.0 && !(options_.elitist_mean && options_.guard_fraction > 0.0))
    throw std::invalid_argument("elite_miss_shrink < 1 needs elitist_mean and guard_fraction > 0");
  if (!(options_.elite_hit_share >= 0.0 && options_.elite_hit_share <= 1.0))
    throw std::invalid_argument("elite_hit_share must be in [0, 1]");
  if (options_.elite_hit_share > 0.0 && options_.elite_miss_shrink == 1.0)
    throw std::invalid_argument("elite_hit_share > 0 needs elite_miss_shrink < 1");
  const rt::PolicySize size{policy_.joints(), policy_.features(), policy_.latent()};
  if (const rt::Status st = rt::check_size<Cap>(size); !rt::ok(st))
    throw std::invalid_argument(std::string("policy size: ") + rt::to_string(st));
  limit_variance(policy_.variance);
  refresh_rt_policy();
}

Eigen::VectorXd total_exploration_variance(const Eigen::MatrixXd& projection, const Eigen::VectorXd& variance) {
  Eigen::VectorXd v = variance;
  if (projection.cols() > 0) v += projection.rowwise().squaredNorm();
  return v;
}

void damp_exploration(const Eigen::VectorXd& old_total_variance, double rate, Eigen::MatrixXd& projection,
                      Eigen::VectorXd& variance) {
  if (rate >= 1.0) return;
  const Eigen::VectorXd em_total = total_exploration_variance(projection, variance);
  for (Eigen::Index j = 0; j < variance.size(); ++j) {
    // A joint whose estimate is 0 (all weight on one rollout at the mean) is left to the floor.
    if (!(em_total(j) > 0.0) || !(old_total_variance(j) > 0.0)) continue;
    const double f = std::pow(old_total_variance(j) / em_total(j), 1.0 - rate);
    variance(j) *= f;
    if (projection.cols() > 0) projection.row(j) *= std::sqrt(f);
  }
}

void RewardWeightedLearner::limit_variance(Eigen::VectorXd& v) const {
  apply_variance_limits(v, variance_floor_in_force_, options_.variance_ceiling);
}

void RewardWeightedLearner::refresh_rt_policy() {
  rt_policy_.resize({policy_.joints(), policy_.features(), policy_.latent()});
  rt_policy_.version = version_;
  rt_policy_.mean = policy_.mean;
  rt_policy_.projection = policy_.projection;
  rt_policy_.variance = policy_.variance;
}

Result RewardWeightedLearner::propose(rt::Rng& rng, EpisodeParams& out) {
  if (options_.mirrored_sampling && mirror_of_version_ == rt_policy_.version) {
    mirror_of_version_.reset();
    const rt::Status st = rt::mirror_episode(rt_policy_, mirror_z_, mirror_e_, next_episode_id_, out);
    if (!rt::ok(st)) return Result::failure(std::string("mirror_episode: ") + rt::to_string(st));
    ++next_episode_id_;
    return Result::success();
  }
  const rt::Status st = rt::sample_episode(rt_policy_, rng, next_episode_id_, out);
  if (!rt::ok(st)) return Result::failure(std::string("sample_episode: ") + rt::to_string(st));
  ++next_episode_id_;
  if (options_.mirrored_sampling) {
    mirror_z_ = out.latent_z;
    mirror_e_ = out.noise_e;
    mirror_of_version_ = rt_policy_.version;
  }
  return Result::success();
}

Result prepare_weighted_actions(const RolloutBatch& batch, const Eigen::MatrixXd& features,
                                int joints, const EliteMemory& memory, const WeightingOptions& weighting,
                                WeightedActions& data, std::vector<const Rollout*>& valid,
                                int& rejected) {
  rejected = 0;
  valid.clear();
  const Eigen::Index p = features.rows(), t_steps = features.cols();
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const Rollout& r = batch[i];
    // Built only for a message: formatting it for every rollout of every update cost more than
    // the checks themselves.
    const auto who = [&] { return "rollout " + std::to_string(i) + " (episode " + std::to_string(r.episode_id) + ")"; };
    if (r.aborted || !r.completed) {
      ++rejected;
      continue;
    }
    if (r.reward_nonfinite) return Result::failure(who() + ": flagged non-finite reward");
    if (r.theta.rows() != joints || r.theta.cols() != p)
      return Result::failure(who() + ": theta is " + std::to_string(r.theta.rows()) + "x" +
                             std::to_string(r.theta.cols()) + ", expected " +
                             std::to_string(joints) + "x" + std::to_string(p));
    if (!rt::all_finite(r.theta)) return Result::failure(who() + ": non-finite theta");
    if (r.actions.size() != 0 && (r.actions.rows() != joints || r.actions.cols() != t_steps))
      return Result::failure(who() + ": actions must be D x T");
    if (r.actions.size() != 0 && !rt::all_finite(r.actions))
      return Result::failure(who() + ": non-finite action");
    if (r.rewards.size() != t_steps)
      return Result::failure(who() + ": " + std::to_string(r.rewards.size()) + " rewards, expected " +
                             std::to_string(t_steps));
    if (!rt::all_finite(r.rewards) || !std::isfinite(r.terminal_reward))
      return Result::failure(who() + ": non-finite reward");
    valid.push_back(&r);
  }
  if (valid.empty())
    return Result::failure(batch.empty() ? "empty batch: no rollouts to learn from"
                                         : "no usable rollout in the batch (all aborted)");
  const std::vector<const Rollout*> used = memory.select(valid);
  // Written in place: a learner passes the same `data` every update (its workspace), so the
  // matrices keep their storage (assignment to a matrix of the same size does not allocate) and
  // the heap does not shrink and regrow by the batch's size each update.
  WeightedActions& d = data;
  if (Result r = compute_weights(used, weighting, d.weights); !r) return r;
  d.features = features;
  // Every rollout's actions are checked once: a batch's own ones above, the elite memory's when
  // they were a batch's, and a Θ φ product here (a finite Θ can still overflow). The data borrows
  // a rollout's own actions (the batch and the memory outlive the update's steps); only the Θ φ
  // products of rollouts without actions are stored, in d.actions, sized first so that the views
  // into it stay valid.
  std::size_t products = 0;
  for (const Rollout* r : used) products += r->actions.size() == 0 ? 1 : 0;
  d.actions.resize(products);
  d.action_views.resize(used.size());
  std::size_t next_product = 0;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const Rollout* r = used[i];
    if (r->actions.size() != 0) {
      d.action_views[i] = &r->actions;
    } else {
      Eigen::MatrixXd& product = d.actions[next_product++];
      product.noalias() = r->theta * features;
      if (!rt::all_finite(product))
        return Result::failure("episode " + std::to_string(r->episode_id) + ": theta phi is not finite");
      d.action_views[i] = &product;
    }
  }
  return validate(d, ActionValues::kChecked);
}

Result RewardWeightedLearner::update(const RolloutBatch& batch) {
  WeightedActions& data = workspace_;
  std::vector<const Rollout*> valid;
  int rejected = 0;
  // A rejected policy (guard): this update starts from the best evaluated policy and the
  // importance-sampling memory it had; the memory since then produced the rejected average.
  Result prepared = prepare_weighted_actions(batch, features_, policy_.joints(),
                                             restore_pending_ ? best_memory_ : memory_,
                                             options_.weighting, data, valid, rejected);
  if (!prepared) {
    data.action_views.clear();
    prepared.rejected_rollouts = rejected;
    return prepared;
  }
  // A rejected policy (guard): this update starts from the best evaluated one instead.
  const LatentPolicy& from = restore_pending_ ? best_policy_ : policy_;
  // Elitist mean: the best rollout so far (this batch's usable ones against the record; the first
  // of equal returns; by elite_class() first: a success, then a stand, then a fall), kept aside
  // until the update is known to succeed. Chosen before the EM step, whose variance limits depend
  // on it. A fall never becomes the record (the record starts in the stand's class), so it is
  // never the mean.
  double elite_return = elite_return_;
  int best_class = elite_class_;
  const Eigen::MatrixXd* elite_theta = &elite_theta_;
  bool mean_is_elite = false;  // the mean below is the elite (a successful one with elitist_prefers_success)
  bool use_elite_mean = false;  // the mean below is set to the elite's Θ
  bool missed = false;         // elite_miss_shrink narrowed this update's exploration
  if (options_.elitist_mean) {
    for (const Rollout* r : valid) {
      const int cls = elite_class(*r);
      if (outranks(cls, r->total_return(), best_class, elite_return, /*ties_win=*/false)) {
        elite_return = r->total_return();
        best_class = cls;
        elite_theta = &r->theta;
      }
    }
    const bool success = best_class == 2;
    if (elite_theta->size() != 0 && (success || (best_class == 1 && elite_return >= options_.elitist_min_return))) {
      use_elite_mean = true;
      mean_is_elite = success || !options_.elitist_prefers_success;
    }
  }
  variance_floor_in_force_ =
      mean_is_elite && options_.elite_variance_floor > 0.0 ? options_.elite_variance_floor : options_.variance_floor;
  LatentPolicy next;
  Result stepped = step(data, from, next);
  data.action_views.clear();  // they point into `batch` and the memory: not kept past the steps
  if (stepped && use_elite_mean) next.mean = *elite_theta;
  if (stepped) {
    // A miss about the elite replaces the EM's exploration outright, so it is not damped first.
    missed = mean_is_elite && options_.elite_miss_shrink < 1.0 && batch_missed_elite(valid, elite_return);
    if (missed) {
      next.variance = from.variance * options_.elite_miss_shrink;
      next.projection = from.projection * std::sqrt(options_.elite_miss_shrink);
    } else {
      damp_exploration(total_exploration_variance(from.projection, from.variance), options_.exploration_rate,
                       next.projection, next.variance);
    }
    limit_variance(next.variance);
    stepped = validate(next);
  }
  if (!stepped) {
    stepped.rejected_rollouts = rejected;
    return stepped;  // policy_ untouched
  }
  if (restore_pending_) restore_best();
  policy_ = std::move(next);
  if (options_.elitist_mean && elite_theta != &elite_theta_) {
    elite_theta_ = *elite_theta;
    elite_return_ = elite_return;
    elite_class_ = best_class;
  }
  memory_.commit(valid);
  if (missed) ++elite_misses_;
  ++version_;
  at_best_ = false;
  refresh_rt_policy();
  Result done = Result::success();
  done.rejected_rollouts = rejected;
  return done;
}

bool RewardWeightedLearner::batch_missed_elite(const std::vector<const Rollout*>& batch_rollouts,
                                               double elite_return) const {
  const double bar = options_.guard_fraction * elite_return;
  // At least one hit, however small the share: a share of 0 is "any rollout near the elite".
  const auto needed = std::max<std::ptrdiff_t>(
      1, static_cast<std::ptrdiff_t>(std::ceil(options_.elite_hit_share * static_cast<double>(batch_rollouts.size()))));
  const auto hits = std::count_if(batch_rollouts.begin(), batch_rollouts.end(),
                                  [bar](const Rollout* r) { return r->total_return() >= bar; });
  return hits < needed;
}

void RewardWeightedLearner::restore_best() {
  policy_ = best_policy_;
  memory_ = best_memory_;
  at_best_ = true;
  restore_pending_ = false;
  ++guard_restores_;
}

int RewardWeightedLearner::guard_class(const EvaluationOutcome& evaluation) const {
  if (options_.guard_prefers_success && evaluation.task_success) return 2;
  if (options_.guard_prefers_standing && metrics_say_fall(evaluation.metrics, options_.fall_metric, options_.fall_below))
    return 0;
  return 1;
}

int RewardWeightedLearner::elite_class(const Rollout& r) const {
  if (options_.elitist_prefers_success && r.task_success) return 2;
  if (options_.elitist_prefers_standing && metrics_say_fall(r.metrics, options_.fall_metric, options_.fall_below))
    return 0;
  return 1;
}

bool RewardWeightedLearner::observe_evaluation(const EvaluationOutcome& evaluation, bool now) {
  const double eval_return = evaluation.eval_return;
  const bool task_success = evaluation.task_success;
  if (!std::isfinite(eval_return)) return false;
  // A successful evaluation as the elite (the ranking of update(): a success first, then by return).
  if (options_.elite_from_evaluations && task_success &&
      outranks(2, eval_return, elite_class_, elite_return_, /*ties_win=*/false)) {
    elite_theta_ = policy_.mean;
    elite_return_ = eval_return;
    elite_class_ = 2;
  }
  if (!(options_.guard_fraction > 0.0)) return false;
  // Against the record: a better class (a success over a failure, a stand over a fall) wins
  // outright, a worse one loses outright; within a class, by return.
  const int cls = guard_class(evaluation);
  const bool better = outranks(cls, eval_return, best_eval_class_, best_eval_return_, /*ties_win=*/true);
  if (!has_best_ || better || at_best_) {
    has_best_ = true;
    at_best_ = true;
    restore_pending_ = false;
    best_eval_return_ = eval_return;
    best_eval_class_ = cls;
    best_policy_ = policy_;
    best_memory_ = memory_;
    return false;
  }
  const bool worse_class = cls < best_eval_class_;
  if (!worse_class && eval_return >= options_.guard_fraction * best_eval_return_) return false;
  restore_pending_ = true;
  if (now) restore_now();
  return true;
}

bool RewardWeightedLearner::restore_now() {
  if (!restore_pending_) return false;
  restore_best();
  ++version_;
  refresh_rt_policy();
  return true;
}

}  // namespace lsps::learner
