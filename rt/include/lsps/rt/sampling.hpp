// Episode sampling (paper eq. 9 and Alg. 1): Z ~ N_{P,N}(0, I), E_jk ~ N(0, σ_j²), Θ = M + W Zᵀ + E.
// One piece of code used by the learner on the robot and by the fast offline runners alike, so what
// a benchmark measures is what runs on the robot. Allocation-free (fixed-capacity temporaries).
// Draw order, fixed for reproducibility: Z column by column, then E column by column.
#pragma once

#include <cmath>

#include "lsps/rt/episode_params.hpp"
#include "lsps/rt/rng.hpp"

namespace lsps::rt {

namespace detail {
// Θ = M + E + W Zᵀ from the episode's own Z and E (in that order, so every sampler rounds alike).
template <class Cap>
void compose_theta(const PolicyParams<Cap>& policy, EpisodeParams<Cap>& out) noexcept {
  out.theta = policy.mean + out.noise_e;
  if (policy.size.latent > 0) out.theta.noalias() += policy.projection * out.latent_z.transpose();
}
}  // namespace detail

template <class Cap>
Status sample_episode(const PolicyParams<Cap>& policy, Rng& rng, std::uint64_t episode_id,
                      EpisodeParams<Cap>& out) noexcept {
  using Scalar = typename Cap::Scalar;
  const Status st = policy.validate();
  if (!ok(st)) return st;
  const PolicySize& s = policy.size;
  out.resize(s);
  out.episode_id = episode_id;
  out.policy_version = policy.version;
  out.evaluation = false;
  for (int c = 0; c < s.latent; ++c)
    for (int r = 0; r < s.features; ++r) out.latent_z(r, c) = static_cast<Scalar>(rng.normal());
  for (int c = 0; c < s.features; ++c)
    for (int r = 0; r < s.joints; ++r)
      out.noise_e(r, c) = static_cast<Scalar>(std::sqrt(static_cast<double>(policy.variance(r))) *
                                              rng.normal());
  detail::compose_theta(policy, out);
  return Status::kOk;
}

// The mirror of an episode drawn from the same policy (antithetic sampling): Z' = −Z, E' = −E, so
// Θ' = M − W Zᵀ − E. Each of the pair is a draw of eq. 9's Gaussian (it is symmetric about M);
// together they hold the mean's position exactly, so a batch of pairs spends its selection on the
// directions the reward tells apart, not on where the noise happened to centre. `drawn_z` (P × n)
// and `drawn_e` (D × P) are the drawn episode's latents and noise, of `policy`'s sizes (checked),
// and must not be `out`'s own.
template <class Cap>
Status mirror_episode(const PolicyParams<Cap>& policy, const typename Cap::FeatureByLatent& drawn_z,
                      const typename Cap::JointByFeature& drawn_e, std::uint64_t episode_id,
                      EpisodeParams<Cap>& out) noexcept {
  const Status st = policy.validate();
  if (!ok(st)) return st;
  const PolicySize& s = policy.size;
  if (&drawn_z == &out.latent_z || &drawn_e == &out.noise_e || drawn_z.rows() != s.features ||
      drawn_z.cols() != s.latent || drawn_e.rows() != s.joints || drawn_e.cols() != s.features)
    return Status::kInvalidSize;
  out.resize(s);
  out.episode_id = episode_id;
  out.policy_version = policy.version;
  out.evaluation = false;
  out.latent_z = -drawn_z;
  out.noise_e = -drawn_e;
  detail::compose_theta(policy, out);
  return Status::kOk;
}

// The noise-free mean policy Θ = M, for evaluation episodes.
template <class Cap>
Status mean_episode(const PolicyParams<Cap>& policy, std::uint64_t episode_id,
                    EpisodeParams<Cap>& out) noexcept {
  const Status st = policy.validate();
  if (!ok(st)) return st;
  out.resize(policy.size);
  out.episode_id = episode_id;
  out.policy_version = policy.version;
  out.evaluation = true;
  out.theta = policy.mean;
  return Status::kOk;
}

}  // namespace lsps::rt
