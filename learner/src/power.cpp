#include "lsps/learner/power.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lsps/rt/policy_params.hpp"

namespace lsps::learner {
namespace {
LatentPolicy no_latent(const Eigen::MatrixXd& mean, const Eigen::VectorXd& variance) {
  LatentPolicy p;
  p.mean = mean;
  p.projection.resize(mean.rows(), 0);
  p.variance = variance;
  return p;
}

Result check_step_inputs(const std::vector<Eigen::MatrixXd>& thetas, const Eigen::MatrixXd& q,
                         const Eigen::MatrixXd& old_mean) {
  if (thetas.empty()) return Result::failure("PoWER: no rollouts");
  if (q.rows() != static_cast<Eigen::Index>(thetas.size()) || q.cols() < 1)
    return Result::failure("PoWER: weights must be H x T");
  for (const Eigen::MatrixXd& th : thetas)
    if (th.rows() != old_mean.rows() || th.cols() != old_mean.cols() || !th.allFinite())
      return Result::failure("PoWER: every theta must be finite and D x P");
  if (!q.allFinite() || (q.array() < 0.0).any() || !(q.sum() > 0.0))
    return Result::failure("PoWER: weights must be finite, >= 0 and not all zero");
  return Result::success();
}
}  // namespace

Power::Power(Eigen::MatrixXd features, const Eigen::MatrixXd& initial_mean,
             const Eigen::VectorXd& initial_variance, PowerOptions options)
    : RewardWeightedLearner(std::move(features), no_latent(initial_mean, initial_variance),
                            options.common),
      options_(options) {}

std::string Power::name() const {
  return options_.adaptive_variance ? "PoWER (adaptive per joint)" : "PoWER (static)";
}

Result Power::step(const WeightedActions& data, const LatentPolicy& current, LatentPolicy& next) {
  LatentPolicy work = current;
  Eigen::MatrixXd new_mean;
  if (Result r = update_mean(data, current.mean, common_options().ridge_relative, new_mean, DataCheck::kTrusted); !r)
    return r;
  if (options_.adaptive_variance) {
    if (common_options().residual_mean == ResidualMean::kUpdated) work.mean = new_mean;
    LatentPolicy out;
    if (Result r = update_projection_and_variance(data, NoiseModel::kDiagonal, work, out, DataCheck::kTrusted); !r)
      return r;
    work = std::move(out);
  }
  work.mean = std::move(new_mean);
  next = std::move(work);
  return Result::success();
}

Result power_parameter_mean_step(const Eigen::MatrixXd& phi, const std::vector<Eigen::MatrixXd>& thetas,
                                 const Eigen::MatrixXd& q, const Eigen::MatrixXd& old_mean,
                                 const Eigen::MatrixXd& variance, Eigen::MatrixXd& new_mean) {
  if (Result r = check_step_inputs(thetas, q, old_mean); !r) return r;
  const Eigen::Index d = old_mean.rows(), p = old_mean.cols(), t_steps = q.cols();
  if (phi.rows() != p || phi.cols() != t_steps || !phi.allFinite())
    return Result::failure("PoWER: features must be P x T");
  if (variance.rows() != d || variance.cols() != p || !variance.allFinite() || !(variance.minCoeff() > 0.0))
    return Result::failure("PoWER: variances must be D x P, finite and > 0");
  const Eigen::Index h_count = static_cast<Eigen::Index>(thetas.size());
  const Eigen::VectorXd q_step = q.colwise().sum().transpose();  // Σ_h q_ht, length T
  // g(j, t) = Σ_h q_ht ε_hj·φ_t: the weighted exploration of joint j seen through φ_t.
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(d, t_steps);
  for (Eigen::Index h = 0; h < h_count; ++h)
    g.noalias() += ((thetas[static_cast<std::size_t>(h)] - old_mean) * phi) *
                   q.row(h).transpose().asDiagonal();
  // s(j, t) = φ_tᵀ Σ̂_j φ_t: the exploration variance of joint j's action at step t.
  const Eigen::MatrixXd s = variance * phi.cwiseAbs2();
  Eigen::MatrixXd out(d, p);
  for (Eigen::Index j = 0; j < d; ++j) {
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(p, p);
    Eigen::VectorXd a = Eigen::VectorXd::Zero(p);
    for (Eigen::Index t = 0; t < t_steps; ++t) {
      const double inv_s = 1.0 / s(j, t);
      b.selfadjointView<Eigen::Lower>().rankUpdate(phi.col(t), q_step(t) * inv_s);
      a.noalias() += (g(j, t) * inv_s) * phi.col(t);
    }
    // ΔM_j B_j = a_jᵀ, B_j symmetric: solve B_j ΔM_jᵀ = a_j.
    Eigen::LDLT<Eigen::MatrixXd> ldlt(b);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() >= 1e-12)) {
      const double ridge = 1e-9 * b.trace() / static_cast<double>(p);
      if (!(ridge > 0.0)) return Result::failure("PoWER mean step: no weight on joint " + std::to_string(j));
      ldlt.compute(b + ridge * Eigen::MatrixXd::Identity(p, p));
      if (ldlt.info() != Eigen::Success) return Result::failure("PoWER mean step: singular system");
    }
    out.row(j) = old_mean.row(j) + ldlt.solve(a).transpose();
  }
  if (!out.allFinite()) return Result::failure("PoWER mean step: non-finite mean");
  new_mean = std::move(out);
  return Result::success();
}

Result power_parameter_variance_step(const std::vector<Eigen::MatrixXd>& thetas, const Eigen::MatrixXd& q,
                                     const Eigen::MatrixXd& old_mean, Eigen::MatrixXd& new_variance) {
  if (Result r = check_step_inputs(thetas, q, old_mean); !r) return r;
  // ε is constant over the episode, so Σ_t ε² q_t = ε² Σ_t q_t: each rollout weighs Σ_t q_ht.
  const Eigen::VectorXd w = q.rowwise().sum();
  Eigen::MatrixXd num = Eigen::MatrixXd::Zero(old_mean.rows(), old_mean.cols());
  for (std::size_t h = 0; h < thetas.size(); ++h)
    num += w(static_cast<Eigen::Index>(h)) * (thetas[h] - old_mean).cwiseAbs2();
  Eigen::MatrixXd out = num / w.sum();
  if (!out.allFinite()) return Result::failure("PoWER variance step: non-finite variance");
  new_variance = std::move(out);
  return Result::success();
}

PowerParameterVariance::PowerParameterVariance(Eigen::MatrixXd features, Eigen::MatrixXd initial_mean,
                                               Eigen::MatrixXd initial_variance,
                                               PowerParameterVarianceOptions options)
    : features_(std::move(features)),
      mean_(std::move(initial_mean)),
      variance_(std::move(initial_variance)),
      options_(options),
      memory_(options.weighting.importance_best_k) {
  if (Result r = validate(options_.weighting); !r) throw std::invalid_argument(r.error);
  if (mean_.size() == 0 || !mean_.allFinite()) throw std::invalid_argument("PoWER: mean must be finite, non-empty");
  if (variance_.rows() != mean_.rows() || variance_.cols() != mean_.cols() || !variance_.allFinite() ||
      !(variance_.minCoeff() > 0.0))
    throw std::invalid_argument("PoWER: variance must be D x P (as M), finite and > 0");
  if (features_.rows() != mean_.cols() || features_.cols() < 1 || !features_.allFinite())
    throw std::invalid_argument("features must be P x T with P = columns of M");
  if ((features_.colwise().squaredNorm().array() <= 0.0).any())
    throw std::invalid_argument("features must have no all-zero step");
  if (!(options_.variance_floor > 0.0) || !(options_.variance_ceiling >= options_.variance_floor))
    throw std::invalid_argument("need 0 < variance_floor <= variance_ceiling");
  if (options_.rollouts_per_update < 1) throw std::invalid_argument("rollouts_per_update must be >= 1");
  const rt::PolicySize size{static_cast<int>(mean_.rows()), static_cast<int>(mean_.cols()), 0};
  if (const rt::Status st = rt::check_size<Cap>(size); !rt::ok(st))
    throw std::invalid_argument(std::string("policy size: ") + rt::to_string(st));
  variance_ = variance_.cwiseMax(options_.variance_floor).cwiseMin(options_.variance_ceiling);
}

std::string PowerParameterVariance::name() const {
  return options_.adaptive_variance ? "PoWER (adaptive per parameter)" : "PoWER (static per parameter)";
}

Result PowerParameterVariance::propose(rt::Rng& rng, EpisodeParams& out) {
  const rt::PolicySize size{static_cast<int>(mean_.rows()), static_cast<int>(mean_.cols()), 0};
  if (const rt::Status st = out.resize(size); !rt::ok(st))
    return Result::failure(std::string("PoWER propose: ") + rt::to_string(st));
  for (Eigen::Index c = 0; c < mean_.cols(); ++c)
    for (Eigen::Index r = 0; r < mean_.rows(); ++r) out.noise_e(r, c) = std::sqrt(variance_(r, c)) * rng.normal();
  out.theta = mean_ + out.noise_e;
  out.episode_id = next_episode_id_++;
  out.policy_version = version_;
  out.evaluation = false;
  return Result::success();
}

Result PowerParameterVariance::update(const RolloutBatch& batch) {
  WeightedActions& data = workspace_;
  std::vector<const Rollout*> valid;
  int rejected = 0;
  Result r = prepare_weighted_actions(batch, features_, static_cast<int>(mean_.rows()), memory_,
                                      options_.weighting, data, valid, rejected);
  data.action_views.clear();  // only the weights are used here; the views point into `batch`
  if (r) {
    // The same selection prepare_weighted_actions weighted (deterministic), for the Θ_h.
    std::vector<Eigen::MatrixXd> thetas;
    for (const Rollout* used : memory_.select(valid)) thetas.push_back(used->theta);
    Eigen::MatrixXd mean, variance = variance_;
    r = power_parameter_mean_step(features_, thetas, data.weights, mean_, variance_, mean);
    if (r && options_.adaptive_variance) r = power_parameter_variance_step(thetas, data.weights, mean_, variance);
    if (r) {
      mean_ = std::move(mean);
      variance_ = variance.cwiseMax(options_.variance_floor).cwiseMin(options_.variance_ceiling);
      memory_.commit(valid);
      ++version_;
    }
  }
  r.rejected_rollouts = rejected;
  return r;
}

}  // namespace lsps::learner
