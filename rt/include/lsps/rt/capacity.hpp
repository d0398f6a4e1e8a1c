// Compile-time capacities of the real-time core. Every rt/ container is sized by one of these, so
// run-time sizes (D joints, P features, N latent dimensions, T steps) may vary up to the capacity
// without a rebuild and without touching the heap: Eigen's
// Matrix<Scalar, Dynamic, Dynamic, Options, MaxRows, MaxCols> keeps its storage inline.
#pragma once

#include <Eigen/Core>
#include <cstddef>

namespace lsps::rt {

template <typename ScalarT, int MaxJoints, int MaxFeatures, int MaxLatent, int MaxSteps,
          std::size_t ParamSlots = 64, std::size_t RolloutSlots = 32>
struct Capacity {
  static_assert(MaxJoints >= 2, "Capacity: need at least 2 joints (Eigen row-major rows)");
  static_assert(MaxFeatures >= 2, "Capacity: need at least 2 features");
  static_assert(MaxLatent >= 1, "Capacity: need at least 1 latent dimension");
  static_assert(MaxSteps >= 2, "Capacity: need at least 2 steps per episode");
  static_assert(ParamSlots >= 1 && RolloutSlots >= 1, "Capacity: channels need a slot");

  using Scalar = ScalarT;
  static constexpr int kMaxJoints = MaxJoints;
  static constexpr int kMaxFeatures = MaxFeatures;
  static constexpr int kMaxLatent = MaxLatent;
  static constexpr int kMaxSteps = MaxSteps;
  static constexpr std::size_t kParamSlots = ParamSlots;
  static constexpr std::size_t kRolloutSlots = RolloutSlots;

  // Fixed-capacity Eigen types. Column vectors are column-major; per-step tables are row-major so
  // that one step's row is contiguous.
  using JointVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, MaxJoints, 1>;
  using FeatureVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, MaxFeatures, 1>;
  using LatentVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, MaxLatent, 1>;
  using StepVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, Eigen::ColMajor, MaxSteps, 1>;
  // M, Θ, E: D × P.
  using JointByFeature =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxJoints, MaxFeatures>;
  // W: D × N.
  using JointByLatent =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxJoints, MaxLatent>;
  // Z: P × N.
  using FeatureByLatent =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxFeatures, MaxLatent>;
  // Per-step tables: T × D and T × P, one row per step.
  using StepByJoint =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, MaxSteps, MaxJoints>;
  using StepByFeature =
      Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, MaxSteps, MaxFeatures>;
};

// Serves the 20-link arm (D=20, P=19, N=1..12, T=50) and the NAO (D=25, T up to 512) without a rebuild.
using DefaultCapacity = Capacity<double, 32, 32, 12, 512>;

}  // namespace lsps::rt
