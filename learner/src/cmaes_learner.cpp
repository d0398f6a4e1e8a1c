#include "lsps/learner/cmaes_learner.hpp"

#include <stdexcept>
#include <string>

#include "lsps/rt/policy_params.hpp"

namespace lsps::learner {
namespace {
Eigen::VectorXd flatten(const Eigen::MatrixXd& theta) {
  return Eigen::Map<const Eigen::VectorXd>(theta.data(), theta.size());
}
}  // namespace

CmaesLearner::CmaesLearner(const Eigen::MatrixXd& initial_theta, CmaesOptions options)
    : rows_(initial_theta.rows()), cols_(initial_theta.cols()), cmaes_(flatten(initial_theta), options) {
  const rt::PolicySize size{static_cast<int>(rows_), static_cast<int>(cols_), 0};
  if (const rt::Status st = rt::check_size<Cap>(size); !rt::ok(st))
    throw std::invalid_argument(std::string("CMA-ES policy size: ") + rt::to_string(st));
}

std::string CmaesLearner::name() const { return cmaes_.separable() ? "sep-CMA-ES" : "CMA-ES"; }

Eigen::MatrixXd CmaesLearner::mean_theta() const {
  return Eigen::Map<const Eigen::MatrixXd>(cmaes_.mean().data(), rows_, cols_);
}

Result CmaesLearner::propose(rt::Rng& rng, EpisodeParams& out) {
  if (next_candidate_ >= pending_.cols()) {
    pending_ = cmaes_.ask(rng);
    next_candidate_ = 0;
  }
  const rt::Status st = out.resize({static_cast<int>(rows_), static_cast<int>(cols_), 0});
  if (!rt::ok(st)) return Result::failure(std::string("CMA-ES propose: ") + rt::to_string(st));
  out.theta = Eigen::Map<const Eigen::MatrixXd>(pending_.col(next_candidate_).data(), rows_, cols_);
  out.episode_id = next_episode_id_++;
  out.policy_version = cmaes_.generation();
  out.evaluation = false;
  ++next_candidate_;
  return Result::success();
}

Result CmaesLearner::update(const RolloutBatch& batch) {
  const Eigen::Index lambda = cmaes_.lambda();
  if (batch.empty()) return Result::failure("empty batch: no rollouts to learn from");
  if (static_cast<Eigen::Index>(batch.size()) != lambda)
    return Result::failure("CMA-ES needs exactly lambda = " + std::to_string(lambda) + " rollouts, got " +
                           std::to_string(batch.size()));
  Eigen::MatrixXd x(rows_ * cols_, lambda);
  Eigen::VectorXd fitness(lambda);
  for (Eigen::Index k = 0; k < lambda; ++k) {
    const Rollout& r = batch[static_cast<std::size_t>(k)];
    const std::string who = "rollout " + std::to_string(k) + " (episode " + std::to_string(r.episode_id) + ")";
    if (r.aborted || !r.completed) return Result::failure(who + ": aborted; CMA-ES needs all lambda");
    if (r.theta.rows() != rows_ || r.theta.cols() != cols_) return Result::failure(who + ": theta has the wrong size");
    if (!r.theta.allFinite()) return Result::failure(who + ": non-finite theta");
    const double ret = r.total_return();
    if (r.reward_nonfinite || !std::isfinite(ret)) return Result::failure(who + ": non-finite reward");
    x.col(k) = flatten(r.theta);
    fitness(k) = -ret;
  }
  Result told = cmaes_.tell(x, fitness);
  if (told) next_candidate_ = pending_.cols();  // the next propose() starts a new generation
  return told;
}

}  // namespace lsps::learner
