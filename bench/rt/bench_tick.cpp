// Tick cost of the executor for D = 25, P = 19, N = 5 (the NAO with 5 latent dimensions), against a
// straightforward dynamic-size Eigen implementation of the same tick measured in the same run.
// One iteration = one tick of a running episode (episodes recycle when they end).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <memory>

#include "lsps/rt/rt.hpp"

namespace rt = lsps::rt;
using Cap = rt::DefaultCapacity;
using Exec = rt::Executor<Cap>;
using JV = Cap::JointVector;

namespace {
constexpr int kJoints = 25, kFeatures = 19, kLatent = 5, kSteps = 100;

struct Rig {
  std::unique_ptr<rt::ExecutorModel<Cap>> model = std::make_unique<rt::ExecutorModel<Cap>>();
  std::unique_ptr<Exec::ParamsChannel> params = std::make_unique<Exec::ParamsChannel>();
  std::unique_ptr<Exec::RolloutChannel> rollouts = std::make_unique<Exec::RolloutChannel>();
  std::unique_ptr<Exec> exec = std::make_unique<Exec>();
  std::unique_ptr<rt::EpisodeParams<Cap>> episode = std::make_unique<rt::EpisodeParams<Cap>>();
  Rig() {
    rt::FeatureSettings fs;
    fs.features = kFeatures;
    fs.steps = kSteps;
    model->init({kJoints, kFeatures, kLatent}, fs, 0.01);
    model->action_mode = rt::ActionMode::kIncrement;
    model->reset_mode = rt::ResetMode::kJumpToStart;
    model->position_min_rad.setConstant(-2.0);
    model->position_max_rad.setConstant(2.0);
    model->velocity_max_rad_s.setConstant(5.0);
    exec->init(*model, *params, *rollouts, JV::Zero(kJoints));
    rt::PolicyParams<Cap> policy;
    policy.resize({kJoints, kFeatures, kLatent});
    policy.variance.setConstant(1e-4);
    policy.projection.setConstant(0.01);
    rt::Rng rng(1);
    rt::sample_episode(policy, rng, 0, *episode);
  }
  // Keeps the executor fed (as the learner would) outside the timed region.
  void refill() {
    while (rollouts->try_peek() != nullptr) rollouts->release();
    while (params->size_approx() < 2) params->try_push(*episode);
  }
};

struct ZeroReward {
  double step_reward(int, const JV&, const JV&) noexcept { return 0.0; }
  double terminal_reward(const JV&) noexcept { return 0.0; }
};

void BM_ExecutorTick(benchmark::State& state) {
  Rig rig;
  ZeroReward reward;
  JV q_meas = JV::Zero(kJoints), q_cmd = JV::Zero(kJoints);
  rig.refill();
  for (auto _ : state) {
    const rt::TickStatus s = rig.exec->tick(q_meas, true, reward, q_cmd);
    benchmark::DoNotOptimize(q_cmd.data());
    if (s != rt::TickStatus::kRunning && s != rt::TickStatus::kEpisodeStarted) {
      state.PauseTiming();
      rig.refill();
      state.ResumeTiming();
    }
  }
  state.counters["running_ticks"] = static_cast<double>(rig.exec->counters().ticks);
}
BENCHMARK(BM_ExecutorTick);

// The same tick written the obvious way with heap-allocated dynamic Eigen types: a = Θ φ_t into a
// fresh VectorXd, increments, rate and position clamps, and the record rows as std::vector pushes.
void BM_DynamicEigenTick(benchmark::State& state) {
  Rig rig;
  const Eigen::MatrixXd theta = rig.episode->theta;
  const Eigen::MatrixXd features = rig.model->features.table();
  Eigen::VectorXd last = Eigen::VectorXd::Zero(kJoints);
  std::vector<Eigen::VectorXd> actions, commands, measured;
  const Eigen::VectorXd q_meas = Eigen::VectorXd::Zero(kJoints);
  int t = 0;
  for (auto _ : state) {
    Eigen::VectorXd phi = features.row(t).transpose();
    Eigen::VectorXd a = theta * phi;
    Eigen::VectorXd target = last + a;
    for (int j = 0; j < kJoints; ++j) {
      if (!std::isfinite(target(j))) target(j) = last(j);
      target(j) = std::clamp(target(j), last(j) - 0.05, last(j) + 0.05);
      target(j) = std::clamp(target(j), -2.0, 2.0);
    }
    last = target;
    actions.push_back(a);
    commands.push_back(target);
    measured.push_back(q_meas);
    benchmark::DoNotOptimize(last.data());
    if (++t == kSteps) {
      state.PauseTiming();
      t = 0;
      actions.clear();
      commands.clear();
      measured.clear();
      last.setZero();
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_DynamicEigenTick);

void BM_SampleEpisode(benchmark::State& state) {
  rt::PolicyParams<Cap> policy;
  policy.resize({kJoints, kFeatures, kLatent});
  policy.variance.setConstant(1e-4);
  rt::Rng rng(2);
  auto ep = std::make_unique<rt::EpisodeParams<Cap>>();
  for (auto _ : state) {
    rt::sample_episode(policy, rng, 0, *ep);
    benchmark::DoNotOptimize(ep->theta.data());
  }
}
BENCHMARK(BM_SampleEpisode);

}  // namespace

BENCHMARK_MAIN();
