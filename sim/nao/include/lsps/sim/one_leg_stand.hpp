// sim::OneLegStand: the paper's stand-on-one-leg task (section V-B, eq. 25) on the Simbody NAO.
//
//   R = exp(α·h + β·rf − γ·lf − λ_MAX),  λ_MAX = α·h_max + β·rf_max  (so R ≤ 1)
//
// h: head height (HeadPitch axis) at the episode's end, clipped to [0, h_max];
// rf, lf: right / left sole clearance at the end (mean of the four sole-corner heights, each clipped
// at 0), rf clipped to [0, rf_max]. Values and their reasons: sim/README.md.
//
// Actions (the paper's choice): the change of the 25 joint targets per 10 ms step,
// q_t = q_{t−1} + Θ·φ_t, from StandInit, rate-limited to the joint speed limits and clamped to the
// joint limits, exactly as rt::Executor does in ActionMode::kIncrement.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "lsps/rt/capacity.hpp"
#include "lsps/rt/features.hpp"
#include "lsps/sim/nao_plant.hpp"

namespace lsps::sim {

struct OneLegStandReward {
  double alpha_per_m = 30.0;  // head height weight
  double beta_per_m = 50.0;   // right-foot clearance weight
  double gamma_per_m = 50.0;  // left-foot clearance penalty
  double head_max_m = 0.46;   // head height with straight legs (zero pose, 459.5 mm)
  double right_foot_max_m = 0.08;

  double lambda_max() const { return alpha_per_m * head_max_m + beta_per_m * right_foot_max_m; }
  // Non-finite inputs give NaN (the caller counts and rejects the episode).
  double operator()(double head_m, double right_foot_m, double left_foot_m) const noexcept;
  double operator()(const NaoSensors& s) const noexcept;
};

// Sole clearance used by the reward: mean of the foot's four corner heights, each clipped at 0.
double right_foot_clearance_m(const NaoSensors& s) noexcept;
double left_foot_clearance_m(const NaoSensors& s) noexcept;

struct OneLegStandSettings {
  int steps = 200;     // T: 2 s at 100 Hz
  int features = 10;   // P time-dependent normalised Gaussians over the episode
  OneLegStandReward reward;
  double fallen_head_fraction = 0.5;  // "fallen": head below this fraction of StandInit height
};

// What one episode gives.
struct OneLegStandResult {
  double reward = 0.0;
  double head_height_m = 0.0;
  double right_foot_m = 0.0;      // reward clearance (mean of corners)
  double left_foot_m = 0.0;
  double right_foot_min_m = 0.0;  // lowest right sole corner (the "foot above the ground")
  double min_head_height_m = 0.0;  // lowest head height during the episode
  bool fallen = false;
  std::int64_t position_clamps = 0;
  std::int64_t velocity_clamps = 0;
};

using NaoCap = rt::DefaultCapacity;
using NaoTheta = NaoCap::JointByFeature;  // D × P

// Runs episodes offline (no RT loop) on its own NaoPlant: one runner per thread.
class OneLegStandRunner {
 public:
  explicit OneLegStandRunner(const OneLegStandSettings& settings = OneLegStandSettings{},
                             const NaoPlantConfig& plant = NaoPlantConfig{});

  // One episode of Θ (25 × P): reset to StandInit, T steps of increments, score the end.
  OneLegStandResult run(const NaoTheta& theta);
  // One episode of explicit absolute targets (target(t) for t = 0..steps−1), same scoring.
  OneLegStandResult run_targets(int steps,
                                const std::function<std::array<double, kNaoJoints>(int)>& target);
  // Optional per-step observer (e.g. the filmstrip, or a test logging the trajectory).
  void set_observer(std::function<void(int step, const NaoPlant&)> observer) {
    observer_ = std::move(observer);
  }

  const rt::FeatureTable<NaoCap>& features() const { return features_; }
  const OneLegStandSettings& settings() const { return settings_; }
  NaoPlant& plant() { return plant_; }
  double standinit_head_height_m() const { return standinit_head_m_; }

 private:
  OneLegStandResult score(double min_head_m) const;

  OneLegStandSettings settings_;
  NaoPlant plant_;
  rt::FeatureTable<NaoCap> features_;
  double standinit_head_m_ = 0.0;
  std::function<void(int, const NaoPlant&)> observer_;
};

// Evaluates batches of Θ on `workers` threads, each with its own runner (one System per thread).
class OneLegStandPool {
 public:
  OneLegStandPool(int workers, const OneLegStandSettings& settings = OneLegStandSettings{},
                  const NaoPlantConfig& plant = NaoPlantConfig{});
  ~OneLegStandPool();
  OneLegStandPool(const OneLegStandPool&) = delete;
  OneLegStandPool& operator=(const OneLegStandPool&) = delete;

  // Blocks until every episode has run; results in input order. Deterministic: each episode's
  // result does not depend on which worker ran it (every episode starts from the same State).
  std::vector<OneLegStandResult> evaluate(const std::vector<NaoTheta>& thetas);
  int workers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The hand-written reference motion (weight shift to the left foot, then lift the right foot),
// as absolute targets per 10 ms step over `steps` steps: proof that the task is feasible.
// Timeline: 0–0.8 s shift (hip/ankle rolls to ∓/±roll_rad), 0.8–1.6 s lift (right hip, knee, ankle
// pitch), then hold.
std::array<double, kNaoJoints> reference_one_leg_targets(int step, int steps = 200);

}  // namespace lsps::sim
