// Whether every entry of a matrix is finite, in one branch-free pass that vectorises: Σ (x − x).
// x − x is +0 exactly when x is finite and NaN when it is ±inf or NaN, and a NaN survives any sum
// (no term can overflow: they are all 0), so the sum is 0 exactly when every entry is finite.
// Why not an early-exit loop (or Eigen's allFinite(), which is one): GCC keeps such a loop scalar,
// one compare and branch per entry. The learner checks every action of every rollout (30 000 at
// Fig. 3's size), and that scalar pass was a tenth of an update (bench/learner). The same template
// serves the RT side (float on the Cortex-M7 firmware, double on hosts): one rule, one place.
// Never built with -ffast-math (which would fold x − x to 0); lsps does not use it.
#pragma once

#include <Eigen/Core>

namespace lsps::rt {

template <class Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) noexcept {
  using Scalar = typename Derived::Scalar;
  // The reduction's order does not matter: every term is ±0 or NaN.
  return (m.derived().array() - m.derived().array()).sum() == Scalar(0);
}

}  // namespace lsps::rt
