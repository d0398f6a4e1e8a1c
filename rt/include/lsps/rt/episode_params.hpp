// What one episode executes: Θ (D × P, so that a_t = Θ φ_t) with the noise it was drawn with
// (Z, P × N and E, D × P), which travels with the rollout so the learner can run its E-step.
// The learner fills it (by rt::sample_episode, or directly for CMA-ES) and hands it to the RT
// thread through a lock-free channel; the executor checks it before it runs it.
#pragma once

#include <cstdint>

#include "lsps/rt/policy_params.hpp"

namespace lsps::rt {

template <class Cap>
struct EpisodeParams {
  PolicySize size{};
  std::uint64_t episode_id = 0;      // unique per run, chosen by the learner
  std::uint64_t policy_version = 0;  // the PolicyParams::version it was drawn from
  bool evaluation = false;           // noise-free mean policy (Z = 0, E = 0)
  typename Cap::JointByFeature theta;     // Θ = M + W Zᵀ + E
  typename Cap::FeatureByLatent latent_z; // Z
  typename Cap::JointByFeature noise_e;   // E

  Status resize(const PolicySize& s) noexcept {
    const Status st = check_size<Cap>(s);
    if (!ok(st)) return st;
    size = s;
    theta.setZero(s.joints, s.features);
    latent_z.setZero(s.features, s.latent);
    noise_e.setZero(s.joints, s.features);
    return Status::kOk;
  }

  Status validate() const noexcept {
    const Status st = check_size<Cap>(size);
    if (!ok(st)) return st;
    if (theta.rows() != size.joints || theta.cols() != size.features ||
        latent_z.rows() != size.features || latent_z.cols() != size.latent ||
        noise_e.rows() != size.joints || noise_e.cols() != size.features)
      return Status::kInvalidSize;
    if (!all_finite(theta)) return Status::kNonFinite;
    return Status::kOk;
  }
};

}  // namespace lsps::rt
