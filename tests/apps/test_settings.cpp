// Settings: TOML file over the defaults, command-line overrides, the settings-in-force file
// round trip, and clear errors (file, line, key) for broken input.
#include <gtest/gtest.h>

#include <limits>

#include "lsps/apps/learner_factory.hpp"
#include "lsps/apps/rig.hpp"
#include "lsps/apps/settings.hpp"
#include "lsps/learner/cmaes_learner.hpp"
#include "lsps/learner/reward_weighted.hpp"

using namespace lsps::apps;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SettingsError& e) {
    return e.what();
  }
  return "";
}

// The common options of the reward-weighted learner that `lsps train` builds from these settings.
lsps::learner::RewardWeightedOptions reward_weighted_options_of(const Settings& s) {
  const std::unique_ptr<lsps::learner::Learner> l = make_learner(s, task_shape(s));
  return dynamic_cast<const lsps::learner::RewardWeightedLearner&>(*l).common_options();
}

}  // namespace

TEST(Settings, TomlOverridesDefaultsAndLeavesTheRestAlone) {
  const Settings s = parse_settings(
      "[run]\ntask = \"nao-stand\"\nrollouts_per_iteration = 20\nseed = 7\n"
      "[policy]\nlatent = 3\ninitial_variance = 2.5e-5\n[rt]\nlock_memory = true\n",
      "test.toml");
  EXPECT_EQ(s.run.task, "nao-stand");
  EXPECT_EQ(s.run.rollouts_per_iteration, 20);
  EXPECT_EQ(s.run.seed, 7);
  EXPECT_EQ(s.policy.latent, 3);
  EXPECT_DOUBLE_EQ(s.policy.initial_variance, 2.5e-5);
  EXPECT_TRUE(s.rt.lock_memory);
  const Settings d;
  EXPECT_EQ(s.run.algorithm, d.run.algorithm);
  EXPECT_EQ(s.run.iterations, d.run.iterations);
  EXPECT_EQ(s.policy.features, d.policy.features);
}

TEST(Settings, TheSettingsInForceRoundTripExactly) {
  Settings s;
  s.run.output = "runs/with \"quotes\" and \\ backslash";
  s.policy.initial_variance = 0.1 + 0.2;  // not representable in few digits
  s.learner.variance_ceiling = 3.0;        // an integral double stays a float
  s.run.seed = 1234567890123LL;
  s.nao.filmstrip = "";
  const std::string text = to_toml(s);
  const Settings back = parse_settings(text, "settings.toml", Settings{});
  EXPECT_EQ(to_toml(back), text);
  EXPECT_EQ(back.run.output, s.run.output);
  EXPECT_EQ(back.policy.initial_variance, s.policy.initial_variance);
  EXPECT_EQ(back.run.seed, s.run.seed);
  // Every documented key appears in the file.
  for (const auto& [key, doc] : setting_keys()) {
    const std::string leaf = key.substr(key.find('.') + 1);
    EXPECT_NE(text.find("\n" + leaf + " = "), std::string::npos) << key;
  }
}

TEST(Settings, CommandLineOverridesAreTyped) {
  Settings s;
  apply_override(s, "run.iterations=12");
  apply_override(s, "run.evaluate=false");
  apply_override(s, "rt.control_rate_hz=250.5");
  apply_override(s, "run.algorithm=cmaes");
  EXPECT_EQ(s.run.iterations, 12);
  EXPECT_FALSE(s.run.evaluate);
  EXPECT_DOUBLE_EQ(s.rt.control_rate_hz, 250.5);
  EXPECT_EQ(s.run.algorithm, "cmaes");
  EXPECT_NE(error_of([&] { apply_override(s, "run.iterations=12x"); }).find("integer"), std::string::npos);
  EXPECT_NE(error_of([&] { apply_override(s, "run.evaluate=yes"); }).find("true or false"), std::string::npos);
  EXPECT_NE(error_of([&] { apply_override(s, "run.nonsense=1"); }).find("unknown setting run.nonsense"),
            std::string::npos);
  EXPECT_NE(error_of([&] { apply_override(s, "novalue"); }).find("section.key=value"), std::string::npos);
  EXPECT_EQ(s.run.iterations, 12);  // a failed override changes nothing
}

TEST(Settings, BrokenFilesGiveTheFileLineAndKey) {
  std::string e = error_of([] { parse_settings("[run]\niterations = 10\ntask = \"arm-ik\n", "bad.toml"); });
  EXPECT_NE(e.find("bad.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("broken TOML"), std::string::npos) << e;
  e = error_of([] { parse_settings("[run]\n\niterationz = 10\n", "typo.toml"); });
  EXPECT_NE(e.find("typo.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("run.iterationz"), std::string::npos) << e;
  e = error_of([] { parse_settings("[run]\niterations = \"ten\"\n", "type.toml"); });
  EXPECT_NE(e.find("type.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("must be an integer"), std::string::npos) << e;
  e = error_of([] { parse_settings("iterations = 3\n", "flat.toml"); });
  EXPECT_NE(e.find("section"), std::string::npos) << e;
  e = error_of([] { load_settings_file("/nonexistent/lsps.toml"); });
  EXPECT_NE(e.find("/nonexistent/lsps.toml"), std::string::npos) << e;
}

TEST(Settings, ValidationNamesTheBadSetting) {
  Settings s;
  EXPECT_NO_THROW(validate(s));
  s.run.algorithm = "sgd";
  EXPECT_NE(error_of([&] { validate(s); }).find("run.algorithm"), std::string::npos);
  s = Settings{};
  s.policy.latent = 13;
  EXPECT_NE(error_of([&] { validate(s); }).find("policy.latent"), std::string::npos);
  s = Settings{};
  s.rt.control_rate_hz = -1.0;
  EXPECT_NE(error_of([&] { validate(s); }).find("rt.control_rate_hz"), std::string::npos);
  s = Settings{};
  s.learner.variance_floor = 2.0;
  s.learner.variance_ceiling = 1.0;
  EXPECT_NE(error_of([&] { validate(s); }).find("variance_floor"), std::string::npos);
}

// CMA-ES's decomposition gap κ: checked, pycma's 0.1 by default, and it reaches the learner.
TEST(Settings, TheCmaesDecompositionGapIsCheckedAndReachesTheLearner) {
  Settings s;
  s.run.algorithm = "cmaes";
  for (const char* bad : {"-0.5", "nan", "inf"}) {
    apply_override(s, std::string("learner.cmaes_decomposition_gap=") + bad);
    EXPECT_NE(error_of([&] { validate(s); }).find("learner.cmaes_decomposition_gap"), std::string::npos) << bad;
  }
  const lsps::learner::TaskShape shape = task_shape(Settings{});
  auto gap_of = [&](const Settings& settings) {
    const std::unique_ptr<lsps::learner::Learner> l = make_learner(settings, shape);
    return dynamic_cast<const lsps::learner::CmaesLearner&>(*l).cmaes().options().decomposition_gap;
  };
  s = Settings{};
  s.run.algorithm = "cmaes";
  validate(s);
  EXPECT_EQ(gap_of(s), lsps::learner::kPycmaDecompositionGap);
  apply_override(s, "learner.cmaes_decomposition_gap=0.5");
  validate(s);
  EXPECT_EQ(gap_of(s), 0.5);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").learner.cmaes_decomposition_gap, 0.5);
}

// The elitist mean: off by default, refused where the learner has none, and it reaches the learner.
TEST(Settings, TheElitistMeanIsCheckedAndReachesTheLearner) {
  Settings s;
  EXPECT_FALSE(reward_weighted_options_of(s).elitist_mean);
  apply_override(s, "learner.elitist_mean=true");
  validate(s);
  EXPECT_TRUE(reward_weighted_options_of(s).elitist_mean);
  EXPECT_TRUE(parse_settings(to_toml(s), "settings.toml").learner.elitist_mean);
  for (const char* a : {"power-adaptive", "cmaes"}) {
    s.run.algorithm = a;
    EXPECT_NE(error_of([&] { validate(s); }).find("learner.elitist_mean"), std::string::npos) << a;
  }
}

// The elitist mean's threshold: -inf by default (elitist from the first update), written and read
// back as -inf, refused without the elitist mean or as NaN / +inf, and it reaches the learner.
TEST(Settings, TheElitistMinReturnIsCheckedAndReachesTheLearner) {
  Settings s;
  EXPECT_EQ(reward_weighted_options_of(s).elitist_min_return, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").learner.elitist_min_return,
            -std::numeric_limits<double>::infinity());
  apply_override(s, "learner.elitist_min_return=0.03");
  EXPECT_NE(error_of([&] { validate(s); }).find("needs learner.elitist_mean"), std::string::npos);
  apply_override(s, "learner.elitist_mean=true");
  validate(s);
  EXPECT_EQ(reward_weighted_options_of(s).elitist_min_return, 0.03);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").learner.elitist_min_return, 0.03);
  for (const char* bad : {"learner.elitist_min_return=nan", "learner.elitist_min_return=inf"}) {
    Settings b = s;
    apply_override(b, bad);
    EXPECT_NE(error_of([&] { validate(b); }).find("learner.elitist_min_return"), std::string::npos) << bad;
  }
}

// learner.elitist_prefers_success: off by default, refused without the elitist mean, and what it is
// reaches the learner and round-trips through settings.toml.
TEST(Settings, TheElitistPrefersSuccessSettingIsCheckedAndReachesTheLearner) {
  Settings s;
  EXPECT_FALSE(reward_weighted_options_of(s).elitist_prefers_success);
  apply_override(s, "learner.elitist_prefers_success=true");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.elitist_prefers_success needs learner.elitist_mean"),
            std::string::npos);
  apply_override(s, "learner.elitist_mean=true");
  validate(s);
  EXPECT_TRUE(reward_weighted_options_of(s).elitist_prefers_success);
  EXPECT_TRUE(parse_settings(to_toml(s), "settings.toml").learner.elitist_prefers_success);
}

// learner.guard_prefers_success: off by default, refused without the guard, and what it is reaches
// the learner and round-trips through settings.toml.
TEST(Settings, TheGuardPrefersSuccessSettingIsCheckedAndReachesTheLearner) {
  Settings s;
  EXPECT_FALSE(reward_weighted_options_of(s).guard_prefers_success);
  apply_override(s, "learner.guard_prefers_success=true");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.guard_prefers_success needs learner.guard_fraction"),
            std::string::npos);
  apply_override(s, "learner.guard_fraction=0.5");
  validate(s);
  EXPECT_TRUE(reward_weighted_options_of(s).guard_prefers_success);
  EXPECT_TRUE(parse_settings(to_toml(s), "settings.toml").learner.guard_prefers_success);
}

// learner.fall_metric / fall_below with guard_prefers_standing and elitist_prefers_standing: off by
// default; the bar refused without the metric or when not a number, the metric without a rule
// that reads it, each rule without its mechanism or the metric; what they are reach the learner
// and round-trip through settings.toml.
TEST(Settings, TheFallSettingsAreCheckedAndReachTheLearner) {
  Settings s;
  EXPECT_TRUE(reward_weighted_options_of(s).fall_metric.empty());
  EXPECT_FALSE(reward_weighted_options_of(s).guard_prefers_standing);
  EXPECT_FALSE(reward_weighted_options_of(s).elitist_prefers_standing);
  apply_override(s, "learner.fall_below=0.9");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.fall_below needs learner.fall_metric"), std::string::npos);
  apply_override(s, "learner.fall_metric=head_fraction");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.fall_metric is read only by"), std::string::npos);
  apply_override(s, "learner.guard_prefers_standing=true");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.guard_prefers_standing needs learner.guard_fraction"),
            std::string::npos);
  apply_override(s, "learner.guard_fraction=0.5");
  validate(s);
  apply_override(s, "learner.elitist_prefers_standing=true");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.elitist_prefers_standing needs learner.elitist_mean"),
            std::string::npos);
  apply_override(s, "learner.elitist_mean=true");
  validate(s);
  const auto o = reward_weighted_options_of(s);
  EXPECT_EQ(o.fall_metric, "head_fraction");
  EXPECT_EQ(o.fall_below, 0.9);
  EXPECT_TRUE(o.guard_prefers_standing);
  EXPECT_TRUE(o.elitist_prefers_standing);
  const Settings back = parse_settings(to_toml(s), "settings.toml");
  EXPECT_EQ(back.learner.fall_metric, "head_fraction");
  EXPECT_EQ(back.learner.fall_below, 0.9);
  EXPECT_TRUE(back.learner.guard_prefers_standing);
  EXPECT_TRUE(back.learner.elitist_prefers_standing);
  apply_override(s, "learner.fall_below=nan");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.fall_below must be a finite number"), std::string::npos);
}

// learner.elite_from_evaluations: off by default, refused without the elitist mean that prefers
// success, and what it is reaches the learner and round-trips through settings.toml.
TEST(Settings, TheEliteFromEvaluationsSettingIsCheckedAndReachesTheLearner) {
  Settings s;
  EXPECT_FALSE(reward_weighted_options_of(s).elite_from_evaluations);
  apply_override(s, "learner.elite_from_evaluations=true");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.elite_from_evaluations needs learner.elitist_prefers_success"),
            std::string::npos);
  apply_override(s, "learner.elitist_mean=true");
  apply_override(s, "learner.elitist_prefers_success=true");
  validate(s);
  EXPECT_TRUE(reward_weighted_options_of(s).elite_from_evaluations);
  EXPECT_TRUE(parse_settings(to_toml(s), "settings.toml").learner.elite_from_evaluations);
}

// learner.elite_miss_shrink: off (1) by default, refused outside (0, 1] and without the elitist mean
// and the guard's fraction (its bar), and what it is reaches the learner and round-trips.
TEST(Settings, TheEliteMissShrinkSettingIsCheckedAndReachesTheLearner) {
  Settings s;
  EXPECT_EQ(reward_weighted_options_of(s).elite_miss_shrink, 1.0);
  for (const char* bad : {"learner.elite_miss_shrink=0", "learner.elite_miss_shrink=1.5", "learner.elite_miss_shrink=nan"}) {
    Settings b = s;
    apply_override(b, bad);
    EXPECT_NE(error_of([&] { validate(b); }).find("learner.elite_miss_shrink must be in (0, 1]"), std::string::npos) << bad;
  }
  apply_override(s, "learner.elite_miss_shrink=0.5");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.elite_miss_shrink < 1 needs"), std::string::npos);
  apply_override(s, "learner.elitist_mean=true");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.elite_miss_shrink < 1 needs"), std::string::npos);
  apply_override(s, "learner.guard_fraction=0.5");
  validate(s);
  EXPECT_EQ(reward_weighted_options_of(s).elite_miss_shrink, 0.5);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").learner.elite_miss_shrink, 0.5);
}

// learner.elite_hit_share: 0 (one rollout near the elite is enough) by default, refused outside
// [0, 1] and without elite_miss_shrink (it says what a miss is), and what it is reaches the learner
// and round-trips.
TEST(Settings, TheEliteHitShareSettingIsCheckedAndReachesTheLearner) {
  Settings s;
  EXPECT_EQ(reward_weighted_options_of(s).elite_hit_share, 0.0);
  apply_override(s, "learner.elitist_mean=true");
  apply_override(s, "learner.guard_fraction=0.5");
  for (const char* bad : {"learner.elite_hit_share=-0.1", "learner.elite_hit_share=1.5", "learner.elite_hit_share=nan"}) {
    Settings b = s;
    apply_override(b, bad);
    apply_override(b, "learner.elite_miss_shrink=0.5");
    EXPECT_NE(error_of([&] { validate(b); }).find("learner.elite_hit_share must be in [0, 1]"), std::string::npos) << bad;
  }
  apply_override(s, "learner.elite_hit_share=0.25");
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.elite_hit_share > 0 needs learner.elite_miss_shrink < 1"),
            std::string::npos);
  apply_override(s, "learner.elite_miss_shrink=0.5");
  validate(s);
  EXPECT_EQ(reward_weighted_options_of(s).elite_hit_share, 0.25);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").learner.elite_hit_share, 0.25);
}

// The one-leg-stand reward's bar: off by default, alpha_low refused without a bar, negative or
// non-finite values refused, both written and read back.
TEST(Settings, TheLowHeadSettingsAreChecked) {
  Settings s;
  validate(s);
  apply_override(s, "nao.alpha_low=200");
  EXPECT_NE(error_of([&] { validate(s); }).find("nao.alpha_low needs nao.head_low_m"), std::string::npos);
  apply_override(s, "nao.head_low_m=0.4231");
  validate(s);
  const Settings back = parse_settings(to_toml(s), "settings.toml");
  EXPECT_EQ(back.nao.head_low_m, 0.4231);
  EXPECT_EQ(back.nao.alpha_low, 200.0);
  for (const char* bad : {"nao.alpha_low=-1", "nao.alpha_low=inf", "nao.head_low_m=nan"}) {
    Settings b = s;
    apply_override(b, bad);
    EXPECT_NE(error_of([&] { validate(b); }).find("nao.alpha_low"), std::string::npos) << bad;
  }
}

// learner.elite_variance_floor: off (0) by default, refused when negative, non-finite, above the
// ceiling or without the elitist mean; written, read back and handed to the learner.
TEST(Settings, TheEliteVarianceFloorSettingIsCheckedAndReachesTheLearner) {
  Settings s;
  EXPECT_EQ(s.learner.elite_variance_floor, 0.0);
  EXPECT_EQ(reward_weighted_options_of(s).elite_variance_floor, 0.0);
  s.learner.elitist_mean = true;
  s.learner.variance_ceiling = 1e-3;
  for (const char* bad : {"learner.elite_variance_floor=-1e-7", "learner.elite_variance_floor=nan",
                          "learner.elite_variance_floor=1e-2"}) {
    Settings b = s;
    apply_override(b, bad);
    EXPECT_NE(error_of([&] { validate(b); }).find("learner.elite_variance_floor must be 0 or in"), std::string::npos) << bad;
  }
  apply_override(s, "learner.elite_variance_floor=1e-7");
  validate(s);
  EXPECT_EQ(reward_weighted_options_of(s).elite_variance_floor, 1e-7);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").learner.elite_variance_floor, 1e-7);
  s.learner.elitist_mean = false;
  EXPECT_NE(error_of([&] { validate(s); }).find("needs learner.elitist_mean"), std::string::npos);
}

TEST(Settings, TheIssue10LearnerSettingsAreCheckedAndReachTheLearner) {
  Settings s;
  s.learner.residual_mean = "middle";
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.residual_mean"), std::string::npos);
  s = Settings{};
  s.learner.guard_fraction = 1.5;
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.guard_fraction"), std::string::npos);
  s = Settings{};
  s.learner.rank_mu = -1;
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.rank_mu"), std::string::npos);
  s = Settings{};
  s.learner.transform = "ranks";
  EXPECT_NE(error_of([&] { validate(s); }).find("learner.transform"), std::string::npos);
  // The defaults keep the earlier behaviour; the settings reach the learner's options.
  s = Settings{};
  const lsps::learner::TaskShape shape = task_shape(s);
  auto as_rw = [](const std::unique_ptr<lsps::learner::Learner>& l) {
    return dynamic_cast<const lsps::learner::RewardWeightedLearner&>(*l).common_options();
  };
  lsps::learner::RewardWeightedOptions o = as_rw(make_learner(s, shape));
  EXPECT_EQ(o.residual_mean, lsps::learner::ResidualMean::kUpdated);
  EXPECT_EQ(o.guard_fraction, 0.0);
  EXPECT_EQ(o.weighting.transform, lsps::learner::RewardTransform::kNone);
  apply_override(s, "learner.residual_mean=old");
  apply_override(s, "learner.guard_fraction=0.5");
  apply_override(s, "learner.transform=rank");
  apply_override(s, "learner.rank_mu=4");
  validate(s);
  o = as_rw(make_learner(s, shape));
  EXPECT_EQ(o.residual_mean, lsps::learner::ResidualMean::kSampling);
  EXPECT_EQ(o.guard_fraction, 0.5);
  EXPECT_EQ(o.weighting.transform, lsps::learner::RewardTransform::kRank);
  EXPECT_EQ(o.weighting.rank_mu, 4);
  const Settings back = parse_settings(to_toml(s), "settings.toml");
  EXPECT_EQ(back.learner.residual_mean, "old");
  EXPECT_EQ(back.learner.guard_fraction, 0.5);
  EXPECT_EQ(back.learner.rank_mu, 4);
  // The other spelling of each residual mean (issue10-ard's) is the same learner option.
  apply_override(s, "learner.residual_mean=updated");
  validate(s);
  EXPECT_EQ(as_rw(make_learner(s, shape)).residual_mean, lsps::learner::ResidualMean::kUpdated);
  apply_override(s, "learner.residual_mean=sampling");
  validate(s);
  EXPECT_EQ(as_rw(make_learner(s, shape)).residual_mean, lsps::learner::ResidualMean::kSampling);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").learner.residual_mean, "sampling");
  // The guard is refused for the learners without one (it would be ignored), kept for the others.
  for (const char* a : {"peppcer-diag", "power", "power-adaptive-joint"}) {
    s.run.algorithm = a;
    EXPECT_NO_THROW(validate(s)) << a;
  }
  for (const char* a : {"power-adaptive", "cmaes"}) {
    s.run.algorithm = a;
    EXPECT_NE(error_of([&] { validate(s); }).find("learner.guard_fraction"), std::string::npos) << a;
  }
}

// nao.hold_s: off by default, negative, non-finite or absurd values refused, written and read back.
TEST(Settings, TheHoldSettingIsChecked) {
  Settings s;
  EXPECT_EQ(s.nao.hold_s, 0.0);
  validate(s);
  for (const char* bad : {"nao.hold_s=-0.1", "nao.hold_s=nan", "nao.hold_s=inf", "nao.hold_s=4000"}) {
    Settings b = s;
    apply_override(b, bad);
    EXPECT_NE(error_of([&] { validate(b); }).find("nao.hold_s must be in [0, 3600] s"), std::string::npos) << bad;
  }
  apply_override(s, "nao.hold_s=1.5");
  validate(s);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").nao.hold_s, 1.5);
}

// nao.hold_mean_share: off by default, outside [0, 1] or non-finite refused, refused without a hold
// (there would be nothing to average), written and read back.
TEST(Settings, TheHoldMeanShareSettingIsChecked) {
  Settings s;
  EXPECT_EQ(s.nao.hold_mean_share, 0.0);
  apply_override(s, "nao.hold_s=1");
  for (const char* bad : {"nao.hold_mean_share=-0.1", "nao.hold_mean_share=1.5", "nao.hold_mean_share=nan"}) {
    Settings b = s;
    apply_override(b, bad);
    EXPECT_NE(error_of([&] { validate(b); }).find("nao.hold_mean_share must be in [0, 1]"), std::string::npos) << bad;
  }
  Settings no_hold;
  apply_override(no_hold, "nao.hold_mean_share=1");
  EXPECT_NE(error_of([&] { validate(no_hold); }).find("nao.hold_mean_share > 0 needs nao.hold_s > 0"), std::string::npos);
  apply_override(s, "nao.hold_mean_share=0.5");
  validate(s);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").nao.hold_mean_share, 0.5);
}

// nao.load_share_weight: off by default, negative, non-finite or absurd refused, reaches the task's
// reward, written and read back.
TEST(Settings, TheLoadShareWeightSettingIsChecked) {
  Settings s;
  EXPECT_EQ(s.nao.load_share_weight, 0.0);
  for (const char* bad : {"nao.load_share_weight=-1", "nao.load_share_weight=nan", "nao.load_share_weight=inf",
                          "nao.load_share_weight=1e6"}) {
    Settings b = s;
    apply_override(b, bad);
    EXPECT_NE(error_of([&] { validate(b); }).find("nao.load_share_weight must be in [0, 1000]"), std::string::npos) << bad;
  }
  apply_override(s, "nao.load_share_weight=5");
  validate(s);
  EXPECT_EQ(parse_settings(to_toml(s), "settings.toml").nao.load_share_weight, 5.0);
}

TEST(Settings, TheSampleAfterEvaluationSettingIsChecked) {
  Settings s;
  EXPECT_FALSE(s.run.sample_after_evaluation);
  apply_override(s, "run.sample_after_evaluation=true");
  validate(s);
  EXPECT_TRUE(parse_settings(to_toml(s), "settings.toml").run.sample_after_evaluation);
  apply_override(s, "run.evaluate=false");
  EXPECT_NE(error_of([&] { validate(s); }).find("run.sample_after_evaluation needs run.evaluate = true"),
            std::string::npos);
}

TEST(Settings, TheInitialSynergySettingIsChecked) {
  Settings s;
  EXPECT_EQ(s.policy.initial_synergy, "none");
  apply_override(s, "policy.initial_synergy=lateral-sway");
  EXPECT_NE(error_of([&] { validate(s); }).find("needs run.task = nao-stand and a peppcer algorithm"), std::string::npos);
  apply_override(s, "run.task=nao-stand");
  apply_override(s, "run.algorithm=cmaes");
  EXPECT_NE(error_of([&] { validate(s); }).find("needs run.task = nao-stand and a peppcer algorithm"), std::string::npos);
  apply_override(s, "run.algorithm=peppcer-diag");
  validate(s);
  for (const char* bad : {"policy.synergy_scale=0", "policy.synergy_scale=-1", "policy.synergy_scale=inf"}) {
    Settings b = s;
    apply_override(b, bad);
    EXPECT_NE(error_of([&] { validate(b); }).find("policy.synergy_scale must be > 0"), std::string::npos) << bad;
  }
  Settings unknown = s;
  apply_override(unknown, "policy.initial_synergy=forward-lean");
  EXPECT_NE(error_of([&] { validate(unknown); }).find("policy.initial_synergy"), std::string::npos);
  apply_override(s, "policy.synergy_scale=0.003");
  const Settings back = parse_settings(to_toml(s), "settings.toml");
  EXPECT_EQ(back.policy.initial_synergy, "lateral-sway");
  EXPECT_EQ(back.policy.synergy_scale, 0.003);
}
