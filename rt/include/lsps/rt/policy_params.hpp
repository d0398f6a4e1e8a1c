// Policy parameters of PePPcEr (paper eq. 9): a = W (Zᵀφ) + M φ + E φ, for D joints, P features and
// N latent dimensions. M is the mean (D × P), W the synergy projection (D × N), and the exploration
// variance is per joint (σ_j², all equal for the isotropic model). PoWER is the special case N = 0
// contributions (W = 0); CMA-ES proposes Θ directly and does not use this type on the RT side.
#pragma once

#include <cstdint>

#include "lsps/rt/capacity.hpp"
#include "lsps/rt/finite.hpp"
#include "lsps/rt/status.hpp"

namespace lsps::rt {

struct PolicySize {
  int joints = 0;    // D
  int features = 0;  // P
  int latent = 0;    // N (0 allowed: no latent exploration)
};

template <class Cap>
Status check_size(const PolicySize& size) noexcept {
  if (size.joints <= 0 || size.features <= 0 || size.latent < 0) return Status::kInvalidSize;
  if (size.joints > Cap::kMaxJoints || size.features > Cap::kMaxFeatures ||
      size.latent > Cap::kMaxLatent)
    return Status::kExceedsCapacity;
  return Status::kOk;
}

template <class Cap>
struct PolicyParams {
  using Scalar = typename Cap::Scalar;
  PolicySize size{};
  std::uint64_t version = 0;                  // bumped by the learner on every update
  typename Cap::JointByFeature mean;          // M, D × P
  typename Cap::JointByLatent projection;     // W, D × N
  typename Cap::JointVector variance;         // σ_j², D (exploration variance of E's rows)

  // Sizes the matrices (zero-filled) for D, P, N; fails without touching anything if they do not fit.
  Status resize(const PolicySize& s) noexcept {
    const Status st = check_size<Cap>(s);
    if (!ok(st)) return st;
    size = s;
    mean.setZero(s.joints, s.features);
    projection.setZero(s.joints, s.latent);
    variance.setZero(s.joints);
    return Status::kOk;
  }

  // Sizes consistent, everything finite, variances non-negative.
  Status validate() const noexcept {
    const Status st = check_size<Cap>(size);
    if (!ok(st)) return st;
    if (mean.rows() != size.joints || mean.cols() != size.features ||
        projection.rows() != size.joints || projection.cols() != size.latent ||
        variance.size() != size.joints)
      return Status::kInvalidSize;
    if (!all_finite(mean) || !all_finite(projection) || !all_finite(variance))
      return Status::kNonFinite;
    if ((variance.array() < Scalar(0)).any()) return Status::kInvalidSetting;
    return Status::kOk;
  }
};

}  // namespace lsps::rt
