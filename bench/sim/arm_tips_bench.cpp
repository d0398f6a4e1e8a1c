// The planar arm's kinematics at Fig. 3's size (20 links, T = 50): one episode's 1,000 tips through
// PlanarArm::end_effectors_m (SLEEF's vectorised sincos where built: see the label) against the
// plain loop over the links with std::sin and std::cos (glibc's scalar sincos), in the same run.
#include <benchmark/benchmark.h>

#include <cmath>

#include "lsps/sim/planar_arm.hpp"

namespace {

constexpr int kLinks = 20, kSteps = 50;

Eigen::MatrixXd episode_angles() {
  Eigen::MatrixXd q(kLinks, kSteps);
  for (Eigen::Index i = 0; i < q.size(); ++i) q.data()[i] = 0.3 * std::sin(0.37 * static_cast<double>(i));
  return q;
}

void BM_ArmTipsBatched(benchmark::State& state) {
  const lsps::sim::PlanarArm arm(kLinks);
  const Eigen::MatrixXd q = episode_angles();
  Eigen::MatrixXd tips(2, kSteps);
  for (auto _ : state) {
    arm.end_effectors_m(q, tips);
    benchmark::DoNotOptimize(tips.data());
  }
  state.counters["ns_per_angle"] = benchmark::Counter(static_cast<double>(kLinks * kSteps),
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
  state.SetLabel(lsps::sim::PlanarArm::sincos_implementation());
}
BENCHMARK(BM_ArmTipsBatched);

// The baseline: the loop PlanarArm::end_effector_m ran before (stop 22).
void BM_ArmTipsLibmLoop(benchmark::State& state) {
  const double link_m = 1.0 / kLinks;
  const Eigen::MatrixXd q = episode_angles();
  Eigen::MatrixXd tips(2, kSteps);
  for (auto _ : state) {
    for (int t = 0; t < kSteps; ++t) {
      double angle = 0.0, x = 0.0, y = 0.0;
      for (int j = 0; j < kLinks; ++j) {
        angle += q(j, t);
        x += link_m * std::cos(angle);
        y += link_m * std::sin(angle);
      }
      tips(0, t) = x;
      tips(1, t) = y;
    }
    benchmark::DoNotOptimize(tips.data());
  }
  state.counters["ns_per_angle"] = benchmark::Counter(static_cast<double>(kLinks * kSteps),
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
}
BENCHMARK(BM_ArmTipsLibmLoop);

}  // namespace

BENCHMARK_MAIN();
