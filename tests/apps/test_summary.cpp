// The run summary's time to skill (lsps::run::find_first_success and summary.json's first_success):
// the first evaluation whose task metric `success` is set, with that point's rollouts and run wall
// time; null when it never happens or the task has no such metric.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "lsps/run/summary.hpp"

using lsps::learner::IterationPoint;
using lsps::run::find_first_success;

namespace {

IterationPoint point(int iteration, int rollouts, double wall_s, double success) {
  IterationPoint p;
  p.iteration = iteration;
  p.rollouts = rollouts;
  p.wall_s = wall_s;
  p.eval_return = 0.5;
  p.eval_metrics = {{"head_fraction", 1.0}, {"success", success}};
  return p;
}

}  // namespace

TEST(TimeToSkill, IsTheFirstSuccessfulEvaluationNotALaterOrTheBest) {
  const std::vector<IterationPoint> h = {point(0, 0, 0.1, 0.0), point(1, 20, 3.0, 0.0), point(2, 40, 6.5, 1.0),
                                         point(3, 60, 9.0, 0.0), point(4, 80, 12.0, 1.0)};
  const auto f = find_first_success(h);
  ASSERT_TRUE(f.reached);
  EXPECT_EQ(f.iteration, 2);
  EXPECT_EQ(f.rollouts, 40);
  EXPECT_EQ(f.wall_s, 6.5);
}

TEST(TimeToSkill, IsNotReachedWithoutSuccessOrWithoutTheMetric) {
  EXPECT_FALSE(find_first_success({point(0, 0, 0.1, 0.0), point(1, 20, 3.0, 0.0)}).reached);
  IterationPoint arm;  // arm-ik reports sum_distance_m only
  arm.eval_metrics = {{"sum_distance_m", 0.1}};
  EXPECT_FALSE(find_first_success({arm}).reached);
  EXPECT_FALSE(find_first_success({}).reached);
}

TEST(TimeToSkill, IsWrittenToSummaryJsonAndText) {
  lsps::run::RunSummary s;
  s.first_success = find_first_success({point(0, 0, 0.1, 0.0), point(5, 100, 42.0, 1.0)});
  const auto j = nlohmann::json::parse(lsps::run::summary_json(s));
  ASSERT_TRUE(j["first_success"].is_object()) << j.dump();
  EXPECT_EQ(j["first_success"]["rollouts"].get<int>(), 100);
  EXPECT_EQ(j["first_success"]["iteration"].get<int>(), 5);
  EXPECT_EQ(j["first_success"]["wall_s"].get<double>(), 42.0);
  EXPECT_NE(lsps::run::summary_text(s).find("after 100 rollouts (update 5), 42.0 s"), std::string::npos)
      << lsps::run::summary_text(s);
  lsps::run::RunSummary none;
  EXPECT_TRUE(nlohmann::json::parse(lsps::run::summary_json(none))["first_success"].is_null());
}

TEST(RunSummaryJson, CarriesTheLearnersOwnCountersBesideTheSessions) {
  lsps::run::RunSummary s;
  s.counters.guard_rejections = 3;
  s.learner_counters = {{"guard_restores", 3}, {"elite_misses", 7}};
  const auto j = nlohmann::json::parse(lsps::run::summary_json(s));
  EXPECT_EQ(j["learner"]["guard_rejections"].get<std::uint64_t>(), 3u) << j.dump();
  EXPECT_EQ(j["learner"]["guard_restores"].get<std::uint64_t>(), 3u) << j.dump();
  EXPECT_EQ(j["learner"]["elite_misses"].get<std::uint64_t>(), 7u) << j.dump();
  EXPECT_FALSE(nlohmann::json::parse(lsps::run::summary_json(lsps::run::RunSummary{}))["learner"].contains("elite_misses"));
}
