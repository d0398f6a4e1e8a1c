// The algorithms of Fig. 3/4 and every setting they run with, in one place (the experiment's
// documented choices; see docs/results/README.md).
#pragma once

#include "lsps/learner/cmaes.hpp"

#include <memory>
#include <string>
#include <vector>

#include "lsps/learner/learner.hpp"
#include "lsps/learner/reward_weighted.hpp"
#include "lsps/learner/weighting.hpp"

namespace lsps::learner::experiments {

// kPowerAdaptive is Kober & Peters' adaptive PoWER (a variance per parameter); kPowerAdaptiveJoint
// the per-joint action-space variant (PePPcEr diagonal with W = 0). kCmaes is CMA-ES with all of
// Hansen's defaults including λ = 4 + ⌊3 ln N⌋; kCmaesLambda uses λ = cmaes_lambda instead.
enum class Algorithm {
  kPeppcerIsotropic,
  kPeppcerDiagonal,
  kPowerStatic,
  kPowerAdaptive,
  kPowerAdaptiveJoint,
  kCmaes,
  kCmaesLambda,
  kSepCmaes
};

std::string to_string(Algorithm a);       // display name
std::string short_name(Algorithm a);      // CSV column name
bool parse_algorithm(const std::string& s, Algorithm& out);

struct AlgorithmSettings {
  int latent = 5;                    // n (PePPcEr)
  double initial_sigma = 0.3;        // σ₀ of E's entries (all reward-weighted methods, = CMA-ES σ₀·... see below)
  double power_static_sigma = 0.3;   // σ of static PoWER
  double w_scale = 0.3;              // W_ij ~ N(0, w_scale²) at start (PePPcEr)
  double cmaes_sigma0 = 0.3;         // CMA-ES σ₀ on vec(Θ)
  int cmaes_lambda = 30;             // λ of kCmaesLambda and sep-CMA-ES (kCmaes: Hansen's default)
  learner::Eigensolver cmaes_eigensolver = learner::default_eigensolver();  // LAPACK's where built, else Eigen's
  // κ of CMA-ES's lazy decomposition (cmaes.hpp): Hansen's purecma.py's 0.5 here, not the library's
  // pycma 0.1 — Fig. 3 twice as fast, its CMA-ES rows the same within their spread
  // (docs/results/arm_experiments.md); --cmaes-decomposition-gap 0.1 runs pycma's.
  double cmaes_decomposition_gap = learner::kPurecmaDecompositionGap;
  int power_best_k = 0;              // importance sampling of adaptive PoWER (per parameter): best k
  double variance_floor = 1e-8;
  double variance_ceiling = 1.0;
  learner::ResidualMean residual_mean = learner::ResidualMean::kUpdated;  // W/σ² steps about M_new or M_old
  learner::WeightingOptions weighting{};  // shared by PePPcEr and PoWER
  bool ard = false;                  // PePPcEr: ARD prior on W's columns (learner/ard.hpp), from n = latent
  double ard_prune = 1e4;            // prune a direction when α_k · mean(σ²) exceeds this
  double ard_data_scale = 1.0;       // N multiplier (< 1: stronger prior)
  int rollouts = 30;                 // per iteration: the budget every algorithm gets
};

// A learner for `joints` × `features` parameters starting at M = 0; `seed` seeds W's initialisation.
std::unique_ptr<learner::Learner> make_learner(Algorithm a, const AlgorithmSettings& s,
                                               const Eigen::MatrixXd& features, int joints,
                                               std::uint64_t seed);

}  // namespace lsps::learner::experiments
