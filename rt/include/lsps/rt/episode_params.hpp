// What one episode executes: Θ (D × P, so that a_t = Θ φ_t) with the noise it was drawn with
// (Z, P × N and E, D × P), and the action trajectory a_0 … a_{T-1} planned from it.
// The learner fills it (by rt::sample_episode, or directly for CMA-ES), plans the actions against
// the executor's feature table (plan_actions, on the learner's side: T × D × P multiply-adds that
// no tick pays for) and hands it to the RT thread through a lock-free channel. The executor runs
// the planned rows and checks only what costs nothing per episode (the sizes); plan_actions
// refuses a non-finite Θ, and a non-finite action is still held joint by joint in the tick.
// Θ, Z and E stay with the learner: the rollout record carries only what happened, and the learner
// side joins the two by episode id (learner/rt_bridge.hpp).
#pragma once

#include <cstdint>

#include "lsps/rt/features.hpp"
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
  typename Cap::StepByJoint actions;      // row t = (Θ φ_t)ᵀ, T × D; empty until plan_actions

  // Sizes Θ, Z, E (zeroed) and empties the plan: a resized episode must be planned again.
  Status resize(const PolicySize& s) noexcept {
    const Status st = check_size<Cap>(s);
    if (!ok(st)) return st;
    size = s;
    theta.setZero(s.joints, s.features);
    latent_z.setZero(s.features, s.latent);
    noise_e.setZero(s.joints, s.features);
    actions.resize(0, s.joints);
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
  // a_t = Θ φ_t for every step of `features` (the executor model's table), written into `actions`.
  // Each row is the very product the tick used to form (one Θ φ_t per step, in the same order), so
  // the actions are bit-identical to computing them per tick. Allocation-free; on failure (invalid
  // or non-finite Θ, a table of another P) the plan is left empty and the executor rejects it.
  Status plan_actions(const FeatureTable<Cap>& features) noexcept {
    actions.resize(0, size.joints);
    const Status st = validate();
    if (!ok(st)) return st;
    if (features.features() != size.features) return Status::kInvalidSize;
    const int steps = features.steps();
    actions.resize(steps, size.joints);
    typename Cap::JointVector a(size.joints);
    for (int t = 0; t < steps; ++t) {
      a.noalias() = theta * features.row(t).transpose();
      actions.row(t) = a.transpose();
    }
    return Status::kOk;
  }
  // What the executor checks before it runs an episode: sizes only (no per-element pass in the RT
  // thread; plan_actions did the finiteness check on the learner's side).
  bool planned_for(int joints, int features, int steps) const noexcept {
    return size.joints == joints && size.features == features && actions.rows() == steps &&
           actions.cols() == joints;
  }
};

}  // namespace lsps::rt
