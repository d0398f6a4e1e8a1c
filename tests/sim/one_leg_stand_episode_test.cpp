// One meaning of an episode: OneLegStandRunner (offline: the runner's own plant stepped between
// executor ticks) against the training run's RT side on the same Θ — the rig's executor model
// (run::make_executor_model + sim::set_one_leg_stand_actions, as apps/src/nao_rig.cpp builds it),
// sim::OneLegStandTask, hal::ControlStep::cycle over sim::PlantBus in lockstep (the plant in its
// own thread, reset by the bus at the episode's start). Same reward, same commanded trajectory, same
// measurements, same metrics, bit for bit.
#include <gtest/gtest.h>

#include <memory>

#include "lsps/hal/control_step.hpp"
#include "lsps/rt/clock.hpp"
#include "lsps/rt/rng.hpp"
#include "lsps/run/rig.hpp"
#include "lsps/sim/one_leg_stand.hpp"
#include "lsps/sim/one_leg_stand_task.hpp"
#include "lsps/sim/plant_bus.hpp"

namespace lsps::sim {
namespace {

NaoTheta random_theta(rt::Rng& rng, int features, double sigma) {
  NaoTheta t(kNaoJoints, features);
  for (int j = 0; j < kNaoJoints; ++j)
    for (int k = 0; k < features; ++k) t(j, k) = sigma * rng.normal();
  return t;
}

// The RT side of `lsps train --task nao-stand --backend sim`, fed Θ by hand instead of a learner.
class TrainingPath {
 public:
  explicit TrainingPath(const OneLegStandSettings& s)
      : bus_(PlantBusConfig{PlantBusMode::kLockstep, NaoPlantConfig{}}),
        task_(bus_, s.reward, bus_.constants().gains, bus_.constants().standinit_head_m),
        model_(run::make_executor_model(kNaoJoints, s.features, 0, s.steps, s.feature_width, 0.01)),
        params_(std::make_unique<hal::RunExecutor::ParamsChannel>()),
        rollouts_(std::make_unique<hal::RunExecutor::RolloutChannel>()),
        exec_(std::make_unique<hal::RunExecutor>()),
        step_(task_, *exec_, metrics_) {
    EXPECT_EQ(set_one_leg_stand_actions(*model_, bus_.constants()), rt::Status::kOk);
    EXPECT_EQ(bus_.activate(), hal::BusStatus::kOk);
    hal::JointState now;
    EXPECT_EQ(bus_.read(now, deadline()), hal::BusStatus::kOk);
    hal::JointVector q0(kNaoJoints);
    for (int j = 0; j < kNaoJoints; ++j) q0(j) = now.position_rad[static_cast<std::size_t>(j)];
    EXPECT_EQ(exec_->init(*model_, *params_, *rollouts_, q0), rt::Status::kOk);
  }

  // Queues Θ and cycles the loop until the executor closes that episode; its record and metrics.
  void run(const NaoTheta& theta, rt::RolloutRecord<NaoCap>& record, hal::EpisodeMetrics& metrics) {
    rt::EpisodeParams<NaoCap>* p = params_->try_claim();
    ASSERT_NE(p, nullptr);
    p->resize({kNaoJoints, static_cast<int>(theta.cols()), 0});
    p->theta = theta;
    p->episode_id = ++episodes_;
    ASSERT_EQ(p->plan_actions(model_->features), rt::Status::kOk);
    params_->publish();
    bool done = false;
    for (int tick = 0; tick < model_->features.steps() + 10 && !done; ++tick)
      done = step_.cycle(bus_, deadline()) == rt::TickStatus::kEpisodeDone;
    ASSERT_TRUE(done) << "the episode did not end";
    const rt::RolloutRecord<NaoCap>* r = rollouts_->try_peek();
    ASSERT_NE(r, nullptr);
    record = *r;
    rollouts_->release();
    const hal::EpisodeMetrics* m = metrics_.try_peek();
    ASSERT_NE(m, nullptr);
    metrics = *m;
    metrics_.release();
    EXPECT_EQ(bus_.plant_failures(), 0u);
    EXPECT_EQ(step_.counters().bus_timeouts, 0u);
  }

 private:
  static std::int64_t deadline() { return rt::SteadyClock::now_ns() + 5'000'000'000; }

  PlantBus bus_;
  OneLegStandTask task_;
  std::unique_ptr<run::ExecutorModel> model_;
  std::unique_ptr<hal::RunExecutor::ParamsChannel> params_;
  std::unique_ptr<hal::RunExecutor::RolloutChannel> rollouts_;
  std::unique_ptr<hal::RunExecutor> exec_;
  hal::MetricsChannel metrics_;
  hal::ControlStep step_;
  std::uint64_t episodes_ = 0;
};

TEST(OneLegStandEpisode, TheRunnersEpisodeIsTheTrainingRunsEpisode) {
  const OneLegStandSettings settings;
  OneLegStandRunner runner(settings);
  TrainingPath training(settings);
  rt::Rng rng(3);
  // A motion that stays up and one that clamps position and speed (and falls), back to back: the
  // second training episode begins where the first ended, so the reset at its start is checked too.
  const NaoTheta thetas[] = {random_theta(rng, settings.features, 0.003), random_theta(rng, settings.features, 0.05)};
  for (int e = 0; e < 2; ++e) {
    SCOPED_TRACE(e);
    rt::RolloutRecord<NaoCap> trained;
    hal::EpisodeMetrics metrics;
    training.run(thetas[e], trained, metrics);
    const OneLegStandResult offline = runner.run(thetas[e]);
    const rt::RolloutRecord<NaoCap>& record = runner.last_record();
    ASSERT_TRUE(trained.completed);
    ASSERT_EQ(record.steps, settings.steps);
    ASSERT_EQ(trained.steps, settings.steps);
    EXPECT_EQ(offline.reward, trained.terminal_reward);
    EXPECT_EQ(record.terminal_reward, trained.terminal_reward);
    EXPECT_TRUE(record.q_cmd_rad == trained.q_cmd_rad) << "the commanded joint trajectory";
    // Row 0 is measured in the tick that begins the episode, before the plant's reset: on the bus
    // that is the state after the hold before the episode (or the last one's end), offline the
    // runner's plant as it was. From row 1 on, both are the reset plant under the same commands.
    const int T = settings.steps;
    EXPECT_TRUE(record.q_meas_rad.bottomRows(T - 1) == trained.q_meas_rad.bottomRows(T - 1));
    EXPECT_EQ(offline.position_clamps, static_cast<std::int64_t>(trained.position_clamps));
    EXPECT_EQ(offline.velocity_clamps, static_cast<std::int64_t>(trained.velocity_clamps));
    ASSERT_EQ(metrics.count, kOneLegStandMetrics);
    EXPECT_EQ(offline.head_height_m, metrics.values[0]);
    EXPECT_EQ(offline.right_foot_m, metrics.values[1]);
    EXPECT_EQ(offline.left_foot_m, metrics.values[2]);
    EXPECT_EQ(offline.right_foot_min_m, metrics.values[3]);
    if (e == 1) {
      EXPECT_GT(trained.position_clamps, 0u) << "the clamping case clamps";
      EXPECT_GT(trained.velocity_clamps, 0u) << "the clamping case clamps";
    }
  }
}

}  // namespace
}  // namespace lsps::sim
