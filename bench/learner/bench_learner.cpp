// Learner update costs at the paper's Fig. 3 size: H = 30 rollouts, T = 50 steps, D = 20 joints,
// P = 19 features, n = 5 latent dimensions (goal for one PePPcEr update: <= 0.5 ms).
#include <benchmark/benchmark.h>

#include <string>

#include "lsps/learner/cmaes_learner.hpp"
#include "lsps/learner/peppcer.hpp"
#include "lsps/learner/power.hpp"
#include "lsps/learner/rt_bridge.hpp"
#include "lsps/rt/features.hpp"

namespace {
using namespace lsps;

constexpr int kH = 30, kT = 50, kD = 20, kP = 19, kN = 5;

Eigen::MatrixXd fig3_features(int steps = kT) {
  rt::FeatureSettings fs;
  fs.features = kP;
  fs.steps = steps;
  rt::FeatureTable<learner::Cap> table;
  table.init(fs);
  return learner::feature_matrix(table);
}

// Θ-only rollouts (the learner forms a_t = Θ φ_t itself), or with the actions the episode ran, as a
// run delivers them (lsps train: the plan the executor ran; lsps-experiment: the runner's Θ Φ).
learner::RolloutBatch make_batch(learner::Learner& l, rt::Rng& rng, int h, const Eigen::MatrixXd* phi = nullptr) {
  learner::RolloutBatch b(static_cast<std::size_t>(h));
  learner::EpisodeParams ep;
  for (learner::Rollout& r : b) {
    l.propose(rng, ep);
    r.theta = ep.theta;
    if (phi != nullptr) r.actions = r.theta * *phi;
    r.rewards = Eigen::VectorXd::NullaryExpr(kT, [&](Eigen::Index) { return rng.uniform01(); });
  }
  return b;
}

// PePPcEr at Fig. 3's size with the exp transform, diagonal or isotropic noise, and its start.
learner::PeppcerOptions fig3_peppcer_options(bool diagonal) {
  learner::PeppcerOptions o;
  o.noise = diagonal ? learner::NoiseModel::kDiagonal : learner::NoiseModel::kIsotropic;
  o.common.weighting.transform = learner::RewardTransform::kExponential;
  return o;
}
learner::LatentPolicy fig3_initial_policy() {
  return learner::random_initial_policy(Eigen::MatrixXd::Zero(kD, kP), kN, 0.01, 0.1, 1);
}

void BM_PeppcerUpdate(benchmark::State& state) {
  const Eigen::MatrixXd phi = fig3_features();
  const learner::PeppcerOptions o = fig3_peppcer_options(state.range(0) != 0);
  const learner::LatentPolicy init = fig3_initial_policy();
  learner::Peppcer l(phi, init, o);
  rt::Rng rng(2);
  const bool with_actions = state.range(1) != 0;
  const learner::RolloutBatch b = make_batch(l, rng, kH, with_actions ? &phi : nullptr);
  for (auto _ : state) {
    learner::Peppcer fresh(phi, init, o);  // same starting point every time
    benchmark::DoNotOptimize(fresh.update(b));
  }
  state.SetLabel(std::string(state.range(0) ? "diagonal" : "isotropic") +
                 (with_actions ? ", rollouts with their actions" : ", theta-only rollouts"));
}
BENCHMARK(BM_PeppcerUpdate)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);

// The update as a run makes it: one learner, update after update (here of the same batch: the
// update's work depends on the sizes, not the values, and the learner does not refuse a batch for
// its policy version — LearningSession does). Its workspace is then allocated once, as in a run,
// instead of afresh for every update as above, where malloc gives the freed workspace back to the
// system (heap trim) and faults its pages in again for the next one.
void BM_PeppcerUpdateSteady(benchmark::State& state) {
  const Eigen::MatrixXd phi = fig3_features();
  learner::Peppcer l(phi, fig3_initial_policy(), fig3_peppcer_options(state.range(0) != 0));
  rt::Rng rng(2);
  const learner::RolloutBatch b = make_batch(l, rng, kH, &phi);
  for (auto _ : state) {
    const learner::Result r = l.update(b);
    if (!r.ok) {
      state.SkipWithError(r.error.c_str());
      break;
    }
  }
  state.SetLabel(std::string(state.range(0) ? "diagonal" : "isotropic") + ", one learner, rollouts with their actions");
}
BENCHMARK(BM_PeppcerUpdateSteady)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// How the update's cost grows: one of H, T, D, n changed from the Fig. 3 size (30, 50, 20, 5) at a
// time, diagonal noise, rollouts with their actions (Args: H, T, D, n).
void BM_PeppcerUpdateScaling(benchmark::State& state) {
  const int h = static_cast<int>(state.range(0)), t = static_cast<int>(state.range(1));
  const int d = static_cast<int>(state.range(2)), n = static_cast<int>(state.range(3));
  const Eigen::MatrixXd phi = fig3_features(t);
  learner::PeppcerOptions o;
  o.noise = learner::NoiseModel::kDiagonal;
  o.common.weighting.transform = learner::RewardTransform::kExponential;
  o.common.rollouts_per_update = h;
  const learner::LatentPolicy init =
      learner::random_initial_policy(Eigen::MatrixXd::Zero(d, kP), n, 0.01, 0.1, 1);
  learner::Peppcer l(phi, init, o);
  rt::Rng rng(2);
  learner::RolloutBatch b(static_cast<std::size_t>(h));
  learner::EpisodeParams ep;
  for (learner::Rollout& r : b) {
    l.propose(rng, ep);
    r.theta = ep.theta;
    r.actions = r.theta * phi;
    r.rewards = Eigen::VectorXd::NullaryExpr(t, [&](Eigen::Index) { return rng.uniform01(); });
  }
  for (auto _ : state) {
    learner::Peppcer fresh(phi, init, o);
    benchmark::DoNotOptimize(fresh.update(b));
  }
}
BENCHMARK(BM_PeppcerUpdateScaling)
    ->ArgNames({"H", "T", "D", "n"})
    ->Args({30, 50, 20, 5})
    ->Args({15, 50, 20, 5})
    ->Args({60, 50, 20, 5})
    ->Args({30, 25, 20, 5})
    ->Args({30, 100, 20, 5})
    ->Args({30, 50, 10, 5})
    ->Args({30, 50, 30, 5})  // D up to the RT capacity (32 joints)
    ->Args({30, 50, 20, 2})
    ->Args({30, 50, 20, 10})
    ->Unit(benchmark::kMicrosecond);

// The constructor alone, to subtract from the number above.
void BM_PeppcerConstruct(benchmark::State& state) {
  const Eigen::MatrixXd phi = fig3_features();
  const learner::LatentPolicy init =
      learner::random_initial_policy(Eigen::MatrixXd::Zero(kD, kP), kN, 0.01, 0.1, 1);
  for (auto _ : state) {
    learner::Peppcer fresh(phi, init, learner::PeppcerOptions{});
    benchmark::DoNotOptimize(fresh.version());
  }
}
BENCHMARK(BM_PeppcerConstruct)->Unit(benchmark::kMicrosecond);

void BM_PowerUpdate(benchmark::State& state) {
  const Eigen::MatrixXd phi = fig3_features();
  learner::PowerOptions o;
  o.adaptive_variance = true;
  o.common.weighting.transform = learner::RewardTransform::kExponential;
  learner::Power l(phi, Eigen::MatrixXd::Zero(kD, kP), Eigen::VectorXd::Constant(kD, 0.01), o);
  rt::Rng rng(3);
  const learner::RolloutBatch b = make_batch(l, rng, kH);
  for (auto _ : state) benchmark::DoNotOptimize(l.update(b));
}
BENCHMARK(BM_PowerUpdate)->Unit(benchmark::kMicrosecond);

// One CMA-ES generation (λ = 30) on the 380 parameters of Fig. 3: ask + tell (amortised eigen).
void BM_CmaesGeneration(benchmark::State& state) {
  learner::CmaesOptions o;
  o.sigma0 = 0.1;
  o.lambda = kH;
  o.separable = state.range(0) != 0;
  o.eigensolver = state.range(1) != 0 ? learner::Eigensolver::kLapack : learner::Eigensolver::kEigen;
  o.decomposition_gap = static_cast<double>(state.range(2)) / 10.0;
  if (o.eigensolver == learner::Eigensolver::kLapack && !learner::lapack_eigensolver_available()) {
    state.SkipWithError("this build has no LAPACKE");
    return;
  }
  learner::Cmaes es(Eigen::VectorXd::Zero(kD * kP), o);
  rt::Rng rng(4);
  for (auto _ : state) {
    const Eigen::MatrixXd x = es.ask(rng);
    const Eigen::VectorXd f = x.colwise().squaredNorm().transpose();
    benchmark::DoNotOptimize(es.tell(x, f));
  }
  state.SetLabel(std::string(o.separable ? "separable" : "full") +
                 (o.separable ? "" : o.eigensolver == learner::Eigensolver::kLapack ? ", LAPACK dsyevd" : ", Eigen solver") +
                 (o.separable ? "" : ", kappa " + std::to_string(o.decomposition_gap).substr(0, 3)));
}
// Args: separable, eigensolver (0 Eigen, 1 LAPACK), 10 κ (the lazy decomposition's gap; the
// generation's cost averaged over the benchmark's many generations): both solvers at pycma's
// κ = 0.1 (a decomposition every 3 generations at N = 380, λ = 30), purecma.py's κ = 0.5 (every
// 13th), and κ = 0 (every generation: the cost of one decomposition, less a generation without).
BENCHMARK(BM_CmaesGeneration)
    ->Args({0, 0, 1})
    ->Args({0, 1, 1})
    ->Args({0, 1, 5})
    ->Args({0, 1, 0})
    ->Args({1, 0, 1})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
