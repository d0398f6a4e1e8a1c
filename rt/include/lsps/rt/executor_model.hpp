// The constant half of the executor (Model/Data split): sizes, action mode, joint limits, the
// start posture and the precomputed feature table. Built and validated once at set-up; a model
// that fails validate() never reaches the tick.
#pragma once

#include <cmath>
#include <limits>

#include "lsps/rt/features.hpp"
#include "lsps/rt/policy_params.hpp"

namespace lsps::rt {

enum class ActionMode : std::uint8_t {
  kAbsolute,   // a_t is the joint target: q_t = a_t
  kIncrement,  // a_t is the change of the target: q_t = q_{t-1} + a_t (the paper's NAO experiment)
};

// What the executor commands between episodes, before it starts the next one.
enum class ResetMode : std::uint8_t {
  kRampToStart,  // move back to the start posture at the velocity limit (a real robot)
  kJumpToStart,  // the plant resets itself (simulation): command the start posture at once
  kHoldLast,     // stay where the episode ended
};

// A bound on ExecutorModel::hold_steps that keeps the step count far from overflow (an hour at 1 kHz).
inline constexpr int kMaxHoldSteps = 3'600'000;

template <class Cap>
struct ExecutorModel {
  using Scalar = typename Cap::Scalar;
  using JointVector = typename Cap::JointVector;

  PolicySize size{};
  ActionMode action_mode = ActionMode::kAbsolute;
  ResetMode reset_mode = ResetMode::kRampToStart;
  Scalar period_s = Scalar(0.01);
  JointVector position_min_rad;
  JointVector position_max_rad;
  JointVector velocity_max_rad_s;  // +inf: no rate limit on that joint
  JointVector start_posture_rad;
  FeatureTable<Cap> features;
  // Ticks after the episode's T actions that hold its last command before the terminal reward is
  // taken (0: at once). Why: a skill that has to stay (a one-leg stand) is scored where it ends up,
  // not on the way through; a posture the robot is falling out of at tick T is caught by the hold.
  // Nothing of the hold is recorded (the rollout keeps its T rows), so no capacity is involved.
  int hold_steps = 0;

  // Sizes the joint vectors (limits ±π, no rate limit, start at zero) and builds the feature table.
  Status init(const PolicySize& s, const FeatureSettings& feature_settings, double period) noexcept {
    Status st = check_size<Cap>(s);
    if (!ok(st)) return st;
    if (feature_settings.features != s.features) return Status::kInvalidSize;
    if (!(period > 0.0) || !std::isfinite(period)) return Status::kInvalidSetting;
    st = features.init(feature_settings);
    if (!ok(st)) return st;
    size = s;
    period_s = static_cast<Scalar>(period);
    position_min_rad.setConstant(s.joints, Scalar(-3.141592653589793));
    position_max_rad.setConstant(s.joints, Scalar(3.141592653589793));
    velocity_max_rad_s.setConstant(s.joints, std::numeric_limits<Scalar>::infinity());
    start_posture_rad.setZero(s.joints);
    return Status::kOk;
  }

  Status validate() const noexcept {
    Status st = check_size<Cap>(size);
    if (!ok(st)) return st;
    const int d = size.joints;
    if (position_min_rad.size() != d || position_max_rad.size() != d ||
        velocity_max_rad_s.size() != d || start_posture_rad.size() != d ||
        features.features() != size.features)
      return Status::kInvalidSize;
    if (!(period_s > Scalar(0)) || !std::isfinite(static_cast<double>(period_s)))
      return Status::kInvalidSetting;
    if (hold_steps < 0 || hold_steps > kMaxHoldSteps) return Status::kInvalidSetting;
    for (int j = 0; j < d; ++j) {
      if (!std::isfinite(static_cast<double>(position_min_rad(j))) ||
          !std::isfinite(static_cast<double>(position_max_rad(j))) ||
          !std::isfinite(static_cast<double>(start_posture_rad(j))))
        return Status::kNonFinite;
      if (position_min_rad(j) > position_max_rad(j)) return Status::kInvalidSetting;
      if (!(velocity_max_rad_s(j) > Scalar(0))) return Status::kInvalidSetting;  // also rejects NaN
      if (start_posture_rad(j) < position_min_rad(j) || start_posture_rad(j) > position_max_rad(j))
        return Status::kInvalidSetting;
    }
    return Status::kOk;
  }
};

}  // namespace lsps::rt
