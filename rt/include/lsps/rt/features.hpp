// Time-dependent features: P normalised Gaussians over an episode of T steps, precomputed into a
// table at set-up so that a tick is a row lookup. Phase s_t = t / (T - 1) in [0, 1]; centres c_k
// evenly spaced in [first_centre, last_centre]; φ_k(t) = g_k(t) / Σ_i g_i(t), g_k = exp(-(s_t - c_k)² / (2 w²)).
#pragma once

#include <cmath>

#include "lsps/rt/capacity.hpp"
#include "lsps/rt/status.hpp"

namespace lsps::rt {

struct FeatureSettings {
  int features = 19;          // P
  int steps = 50;             // T
  double width = 0.0;         // w in phase units; <= 0 means "the centre spacing" (neighbours overlap at e^-1/2)
  double first_centre = 0.0;  // phase of the first centre
  double last_centre = 1.0;   // phase of the last centre
  bool normalise = true;      // normalised Gaussians (rows sum to 1), as in the paper
};

template <class Cap>
class FeatureTable {
 public:
  using Scalar = typename Cap::Scalar;

  Status init(const FeatureSettings& s) noexcept {
    if (s.features <= 0 || s.steps < 2) return Status::kInvalidSize;
    if (s.features > Cap::kMaxFeatures || s.steps > Cap::kMaxSteps) return Status::kExceedsCapacity;
    if (!std::isfinite(s.width) || !std::isfinite(s.first_centre) || !std::isfinite(s.last_centre) ||
        s.last_centre < s.first_centre)
      return Status::kInvalidSetting;
    const double spacing =
        s.features > 1 ? (s.last_centre - s.first_centre) / (s.features - 1) : 1.0;
    const double width = s.width > 0.0 ? s.width : spacing;
    if (!(width > 0.0)) return Status::kInvalidSetting;
    table_.resize(s.steps, s.features);
    for (int t = 0; t < s.steps; ++t) {
      const double phase = static_cast<double>(t) / (s.steps - 1);
      double sum = 0.0;
      for (int k = 0; k < s.features; ++k) {
        const double d = (phase - (s.first_centre + k * spacing)) / width;
        const double g = std::exp(-0.5 * d * d);
        table_(t, k) = static_cast<Scalar>(g);
        sum += g;
      }
      // A row that underflowed to all zeros would make every action zero: a setting error.
      if (!(sum > 1e-300)) return Status::kInvalidSetting;
      if (s.normalise) table_.row(t) /= static_cast<Scalar>(sum);
    }
    settings_ = s;
    settings_.width = width;
    return Status::kOk;
  }

  int features() const noexcept { return static_cast<int>(table_.cols()); }
  int steps() const noexcept { return static_cast<int>(table_.rows()); }
  const FeatureSettings& settings() const noexcept { return settings_; }
  // φ_t as a contiguous row (1 × P).
  auto row(int t) const noexcept { return table_.row(t); }
  const typename Cap::StepByFeature& table() const noexcept { return table_; }

 private:
  typename Cap::StepByFeature table_;
  FeatureSettings settings_{};
};

}  // namespace lsps::rt
