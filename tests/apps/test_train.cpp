// Whole runs of `lsps train` on task arm-ik with the real RT thread and learner thread: the curve
// falls, the RT thread allocates nothing, every file of the run folder is there and consistent;
// every algorithm runs; NaN rewards are rejected and counted; bad input gives a clear message and
// a non-zero exit code; the offline update reproduces the online one exactly.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <filesystem>
#include <map>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/apps/commands.hpp"
#include "lsps/apps/rig.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/learner/store/rollout_log.hpp"
#include "lsps/learner/store/run_folder.hpp"
#include "lsps/apps/train.hpp"
#ifdef LSPS_APPS_HAVE_HAL
#include "lsps/hal/can/frame_socket.hpp"
#endif
#include "lsps/run/rollout_worker.hpp"

#include <chrono>
#include <thread>

namespace fs = std::filesystem;
using namespace lsps::apps;
using namespace lsps::learner;
using namespace lsps::learner::store;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("lsps_run_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

Settings arm_settings(const fs::path& out, const std::string& algorithm = "peppcer") {
  Settings s;
  s.run.task = "arm-ik";
  s.run.algorithm = algorithm;
  s.run.iterations = 12;
  s.run.rollouts_per_iteration = 15;
  s.run.seed = 5;
  s.run.output = out.string();
  s.arm.joints = 10;
  s.arm.steps = 30;
  s.policy.features = 8;
  s.policy.latent = 3;
  s.policy.initial_variance = 0.05;
  s.learner.transform = "exp";
  s.learner.cmaes_sigma0 = 0.2;
  return s;
}

// The session test's small arm (tests/apps/test_session.cpp), whose unguarded run ends below its
// best, with learner.guard_fraction = 1 and large exploration steps: some updates make the mean
// policy worse, and the guard rejects them.
TrainOptions guarded_small_arm(const fs::path& dir) {
  TrainOptions o;
  o.settings = arm_settings(dir);
  o.settings.run.rollouts_per_iteration = 8;
  o.settings.run.seed = 42;
  o.settings.arm.joints = 6;
  o.settings.arm.steps = 20;
  o.settings.policy.features = 5;
  o.settings.policy.latent = 2;
  o.settings.learner.transform = "none";
  o.settings.policy.initial_variance = 0.2;
  o.settings.learner.guard_fraction = 1.0;
  o.quiet = true;
  return o;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      cells.push_back(line.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    rows.push_back(cells);
  }
  return rows;
}

// A bus that never answers.
class SilentBus final : public lsps::hal::JointBus {
 public:
  explicit SilentBus(int joints) : joints_(joints) {}
  int joints() const noexcept override { return joints_; }
  lsps::hal::BusStatus write(const lsps::hal::JointCommand&) noexcept override { return lsps::hal::BusStatus::kOk; }
  lsps::hal::BusStatus read(lsps::hal::JointState&, std::int64_t) noexcept override {
    return lsps::hal::BusStatus::kTimeout;
  }

 private:
  int joints_;
};

// Wraps the arm task: every 4th episode's reward at step 7 is NaN (as a broken sensor would give).
class NanEveryFourth final : public lsps::hal::ControlTask {
 public:
  explicit NanEveryFourth(std::shared_ptr<lsps::hal::ControlTask> inner) : inner_(std::move(inner)) {}
  double step_reward(int t, const lsps::hal::JointVector& c, const lsps::hal::JointVector& m) noexcept override {
    if (t == 0) ++episode_;
    const double r = inner_->step_reward(t, c, m);
    return (episode_ % 4 == 2 && t == 7) ? std::nan("") : r;
  }
  double terminal_reward(const lsps::hal::JointVector& q) noexcept override { return inner_->terminal_reward(q); }
  int episode_metrics(double* out, int n) noexcept override { return inner_->episode_metrics(out, n); }

 private:
  std::shared_ptr<lsps::hal::ControlTask> inner_;
  int episode_ = 0;
};

int cli(std::vector<std::string> args, const RigFactory& f = {}) {
  args.insert(args.begin(), "lsps");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return run_cli(static_cast<int>(argv.size()), argv.data(), f);
}

}  // namespace

TEST(Train, ArmIkLearnsThroughTheRtAndLearnerThreadsWithoutRtAllocations) {
  const fs::path dir = fresh_dir("arm");
  TrainOptions o;
  o.settings = arm_settings(dir);
  o.quiet = true;
  const RunSummary sum = train(o);
  EXPECT_TRUE(sum.finished);
  EXPECT_EQ(sum.iterations_done, 12);
  EXPECT_EQ(sum.rt.rt_heap_allocations, 0u);
  EXPECT_EQ(sum.rt.episodes_completed, 12u * 15u + 13u);
  EXPECT_EQ(sum.rt.episodes_aborted, 0u);
  EXPECT_EQ(sum.counters.samples_used, 12u * 15u);
  EXPECT_GT(sum.rt.ticks, sum.rt.episodes_completed * 30u);

  // The learning curve: the mean policy's summed distance to the target must fall clearly.
  const auto rows = read_csv(dir / "curve.csv");
  ASSERT_EQ(rows.size(), 14u);  // header + iterations 0..12
  EXPECT_EQ(rows[0][9], "eval_sum_distance_m");
  const double first = std::stod(rows[1][9]), last = std::stod(rows[13][9]);
  EXPECT_LT(last, 0.8 * first) << "sum of distances " << first << " -> " << last;
  // The return in the curve is the one of the metric: r_t = exp(-D_t) <= 1 per step.
  EXPECT_LE(std::stod(rows[13][3]), 30.0);

  // The run folder.
  for (const char* f : {"settings.toml", "rollouts.lsrl", "policy.lsps", "curve.csv", "curve.png", "summary.json",
                        "summary.txt", "events.log"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  for (int v = 0; v <= 12; ++v) EXPECT_TRUE(fs::exists(policy_path(dir, static_cast<std::uint64_t>(v)))) << v;
  EXPECT_EQ(read_whole_file(dir / "policy.lsps"), read_whole_file(policy_path(dir, 12)));
  const PolicyFile p = read_policy_file(dir / "policy.lsps");
  EXPECT_EQ(p.version, 12u);
  EXPECT_EQ(p.policy.mean.rows(), 10);
  const RolloutLogScan scan = scan_rollout_log(dir / "rollouts.lsrl");
  EXPECT_EQ(scan.dropped_bytes, 0u);
  ASSERT_EQ(scan.episodes.size(), 12u * 15u + 13u);
  // The episodes ran in the order they were proposed: evaluation first, then its round's samples.
  EXPECT_EQ(scan.episodes[0].kind, EpisodeKind::kEvaluation);
  EXPECT_EQ(scan.episodes[1].kind, EpisodeKind::kSample);
  EXPECT_EQ(scan.episodes[1].q_meas_rad.rows(), 30);
  // The kinematic plant: the measured position at step t is the command of step t-1.
  EXPECT_EQ((scan.episodes[1].q_meas_rad.row(5) - scan.episodes[1].q_cmd_rad.row(4)).cwiseAbs().maxCoeff(), 0.0);
  const Settings back = load_settings_file(dir / "settings.toml");
  EXPECT_EQ(to_toml(back), to_toml(o.settings));
  EXPECT_NE(read_whole_file(dir / "summary.txt").find("heap allocations in the RT thread: 0 (ok)"), std::string::npos);
}

TEST(Train, EveryAlgorithmRunsToTheEnd) {
  for (const std::string a : {"peppcer", "peppcer-diag", "power", "power-adaptive", "power-adaptive-joint", "cmaes"}) {
    SCOPED_TRACE(a);
    const fs::path dir = fresh_dir("algo_" + a);
    TrainOptions o;
    o.settings = arm_settings(dir, a);
    o.settings.run.iterations = 3;
    o.settings.run.rollouts_per_iteration = 8;
    o.quiet = true;
    const RunSummary sum = train(o);
    EXPECT_TRUE(sum.finished);
    EXPECT_EQ(sum.iterations_done, 3);
    EXPECT_EQ(sum.counters.update_failures, 0u);
    EXPECT_EQ(sum.rt.rt_heap_allocations, 0u);
    EXPECT_EQ(read_policy_file(dir / "policy.lsps").version, 3u);
  }
}

TEST(Train, NanRewardsAreRejectedAndCountedAndThePolicyStays) {
  const fs::path dir = fresh_dir("nan");
  TrainOptions o;
  o.settings = arm_settings(dir);
  o.settings.run.iterations = 4;
  o.quiet = true;
  o.rig_factory = [](const Settings& s) {
    Rig rig = make_arm_rig(s);
    rig.task = std::make_shared<NanEveryFourth>(std::move(rig.task));
    return rig;
  };
  const RunSummary sum = train(o);
  EXPECT_TRUE(sum.finished);
  EXPECT_EQ(sum.iterations_done, 4);
  EXPECT_GE(sum.counters.rejected_nonfinite, 15u);  // a quarter of > 64 episodes
  EXPECT_EQ(sum.counters.samples_used, 4u * 15u);   // every update still saw H usable rollouts
  EXPECT_EQ(sum.counters.update_failures, 0u);
  EXPECT_EQ(sum.rt.nonfinite_rewards, sum.counters.rejected_nonfinite);
  EXPECT_EQ(sum.rt.rt_heap_allocations, 0u);
  const RolloutLogScan scan = scan_rollout_log(dir / "rollouts.lsrl");
  std::uint64_t flagged = 0;
  for (const auto& e : scan.episodes) flagged += e.rejected && e.reward_nonfinite;
  EXPECT_EQ(flagged, sum.counters.rejected_nonfinite);  // logged, not lost
  EXPECT_NE(read_whole_file(dir / "events.log").find("non-finite reward"), std::string::npos);
  // The policies stayed finite.
  EXPECT_TRUE(read_policy_file(dir / "policy.lsps").policy.mean.allFinite());
}

TEST(Train, AGuardRejectionIsLoggedCountedAndTheRunEndsOnTheSavedPolicy) {
  // learner.guard_fraction = 1 with large exploration steps: some updates make the mean policy
  // worse; each rejection is a line in events.log and counted in summary.json, and policy.lsps is
  // the policy the run ends with (a restore after the last update is saved as a new version).
  const fs::path dir = fresh_dir("guard");
  const TrainOptions o = guarded_small_arm(dir);
  const RunSummary sum = train(o);
  EXPECT_TRUE(sum.finished);
  EXPECT_EQ(sum.iterations_done, 12);
  EXPECT_EQ(sum.counters.update_failures, 0u);
  EXPECT_GT(sum.counters.guard_rejections, 0u);
  const auto j = nlohmann::json::parse(read_whole_file(dir / "summary.json"));
  EXPECT_EQ(j["learner"]["guard_rejections"].get<std::uint64_t>(), sum.counters.guard_rejections) << j.dump();
  // The learner's own counters: every rejection sent an update (or, after the last one, the run's
  // end) back to the best policy; no elitist mean, so no elite misses.
  EXPECT_EQ(j["learner"]["guard_restores"].get<std::uint64_t>(), sum.counters.guard_rejections) << j.dump();
  EXPECT_EQ(j["learner"]["elite_misses"].get<std::uint64_t>(), 0u) << j.dump();
  const std::string events = read_whole_file(dir / "events.log");
  std::uint64_t lines = 0;
  for (std::size_t at = events.find("guard: "); at != std::string::npos; at = events.find("guard: ", at + 1)) ++lines;
  EXPECT_EQ(lines, sum.counters.guard_rejections);
  const PolicyFile p = read_policy_file(dir / "policy.lsps");
  EXPECT_GE(p.version, 12u);
  EXPECT_EQ(read_whole_file(dir / "policy.lsps"), read_whole_file(policy_path(dir, p.version)));
  // The curve's last row is the evaluation of that policy.
  const auto rows = read_csv(dir / "curve.csv");
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows[0][2], "policy_version");
  EXPECT_EQ(std::stoull(rows.back()[2]), p.version);
}

TEST(Train, WithSamplesAfterTheEvaluationARejectedRoundIsSampledAroundTheBestPolicy) {
  // run.sample_after_evaluation with the guard test's small arm: a round whose evaluation is worse
  // than the best so far (guard_fraction = 1) is sampled around the best evaluated policy. Checked
  // from the run folder alone: every sample's Θ is M + W Zᵀ + E of the policy file of its version
  // (its logged Z and E), that version is the one its round's evaluation left, and after a
  // rejection that file's M is the best evaluation's Θ.
  const fs::path dir = fresh_dir("sample_after_eval");
  TrainOptions o = guarded_small_arm(dir);
  o.settings.run.sample_after_evaluation = true;
  const RunSummary sum = train(o);
  ASSERT_TRUE(sum.finished);
  EXPECT_GT(sum.counters.guard_rejections, 0u);
  const RolloutLogScan scan = scan_rollout_log(dir / "rollouts.lsrl");
  ASSERT_TRUE(scan.damaged.empty());
  std::map<std::uint64_t, PolicyFile> files;
  auto policy_of = [&](std::uint64_t v) -> const PolicyFile& {
    auto it = files.find(v);
    if (it == files.end()) it = files.emplace(v, read_policy_file(policy_path(dir, v))).first;
    return it->second;
  };
  double best = -1e300;
  Eigen::MatrixXd best_theta;
  std::uint64_t round_version = 0;
  bool round_rejected = false, seen_evaluation = false;
  int samples = 0, samples_after_rejection = 0;
  for (const LoggedEpisode& e : scan.episodes) {
    if (e.kind == EpisodeKind::kEvaluation) {
      seen_evaluation = true;
      round_rejected = e.total_return() < best;
      if (!round_rejected) {
        best = e.total_return();
        best_theta = e.theta;
      }
      round_version = round_rejected ? e.policy_version + 1 : e.policy_version;
      continue;
    }
    ASSERT_TRUE(seen_evaluation);
    ++samples;
    EXPECT_EQ(e.policy_version, round_version) << "sample " << e.episode_id;
    const LatentPolicy& p = policy_of(e.policy_version).policy;
    const Eigen::MatrixXd composed = p.mean + p.projection * e.latent_z.transpose() + e.noise_e;
    EXPECT_LT((composed - e.theta).cwiseAbs().maxCoeff(), 1e-5) << "sample " << e.episode_id;
    if (round_rejected) {
      ++samples_after_rejection;
      EXPECT_LT((p.mean - best_theta).cwiseAbs().maxCoeff(), 1e-9) << "sample " << e.episode_id;
    }
  }
  EXPECT_EQ(samples, o.settings.run.iterations * o.settings.run.rollouts_per_iteration);
  EXPECT_GT(samples_after_rejection, 0);
  EXPECT_NE(read_whole_file(dir / "events.log").find("which this round's samples come from"), std::string::npos);
}

TEST(Train, AFinishedRunThatEndedOnTheGuardsRestoreIsExtendedByResumeFromThePolicyItEndedWith) {
  // The guard test's small arm, run for 1, 2, ... iterations until a run ends on a restore (one
  // more evaluation than rounds: the restored policy's). `lsps train --resume DIR --iterations N`
  // with a larger N goes on from the policy that run ended with: events.log says so, and the first
  // new sample's Θ is M + W Zᵀ + E of that policy file (its logged Z and E).
  const fs::path root = fresh_dir("extend_after_restore");
  fs::path dir;
  int n = 0;
  for (int k = 1; k <= 12 && n == 0; ++k) {
    TrainOptions o = guarded_small_arm(root / std::to_string(k));
    o.settings.run.iterations = k;
    ASSERT_TRUE(train(o).finished);
    const fs::path out = o.settings.run.output;
    const RolloutLogScan scan = scan_rollout_log(out / "rollouts.lsrl");
    const auto evaluations = std::count_if(scan.episodes.begin(), scan.episodes.end(), [](const LoggedEpisode& e) {
      return e.kind == EpisodeKind::kEvaluation;
    });
    if (evaluations == k + 2) {
      n = k;
      dir = out;
    }
  }
  ASSERT_GT(n, 0) << "no run of up to 12 iterations ended on a restore";
  const PolicyFile ended = read_policy_file(dir / "policy.lsps");
  const std::size_t old_records = scan_rollout_log(dir / "rollouts.lsrl").episodes.size();
  ASSERT_EQ(cli({"train", "--resume", dir.string(), "--iterations", std::to_string(n + 3), "-q"}), 0);
  EXPECT_NE(read_whole_file(dir / "events.log").find("goes on from that policy"), std::string::npos);
  const auto j = nlohmann::json::parse(read_whole_file(dir / "summary.json"));
  EXPECT_EQ(j["iterations_done"].get<int>(), n + 3) << j.dump();
  const RolloutLogScan scan = scan_rollout_log(dir / "rollouts.lsrl");
  ASSERT_TRUE(scan.damaged.empty());
  ASSERT_GT(scan.episodes.size(), old_records);
  const LoggedEpisode& first = scan.episodes[old_records];
  EXPECT_EQ(first.kind, EpisodeKind::kSample);
  EXPECT_EQ(first.policy_version, ended.version);
  const LatentPolicy& p = read_policy_file(policy_path(dir, ended.version)).policy;
  EXPECT_EQ(p.mean, ended.policy.mean);
  const Eigen::MatrixXd composed = p.mean + p.projection * first.latent_z.transpose() + first.noise_e;
  EXPECT_LT((composed - first.theta).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_GT(read_policy_file(dir / "policy.lsps").version, ended.version);
}

TEST(Train, ASilentBusAtStartIsAClearErrorWithExitCode3) {
  const fs::path dir = fresh_dir("silent");
  const RigFactory silent = [](const Settings& s) {
    Rig rig = make_arm_rig(s);
    rig.bus = std::make_shared<SilentBus>(rig.bus->joints());
    return rig;
  };
  TrainOptions o;
  o.settings = arm_settings(dir);
  o.settings.rt.bus_timeout_s = 0.05;
  o.quiet = true;
  o.rig_factory = silent;
  try {
    train(o);
    FAIL() << "training started on a silent bus";
  } catch (const CommandError& e) {
    EXPECT_EQ(e.exit_code, kExitBackend);
    EXPECT_NE(std::string(e.what()).find("the bus is silent"), std::string::npos) << e.what();
  }
  EXPECT_EQ(cli({"train", "--task", "arm-ik", "--out", (dir / "cli").string(), "--set", "rt.bus_timeout_s=0.05"},
                silent),
            kExitBackend);
}

#ifdef LSPS_APPS_HAVE_HAL
// A CAN interface that cannot be opened, through the command: exit code 3 and hal's reason, named
// with the interface (this machine's kernel has no CAN at all; in the VM bench, with vcan, the
// reason is the missing interface). No run folder is left behind.
TEST(Train, ACanInterfaceThatCannotBeOpenedIsAClearErrorWithExitCode3) {
  const fs::path dir = fresh_dir("nocan");
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({"train", "--task", "arm-ik", "--out", (dir / "r").string(), "--set", "run.backend=can", "--set",
                 "can.interface=lsps-nosuch0"}),
            kExitBackend);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("CAN interface lsps-nosuch0: "), std::string::npos) << err;
  EXPECT_NE(err.find(lsps::hal::can::kernel_has_can() ? "no such CAN interface" : "this kernel has no SocketCAN"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir / "r" / "rollouts.lsrl"));
}
#endif

TEST(Train, BrokenInputGivesAClearMessageAndANonZeroExit) {
  const fs::path dir = fresh_dir("bad");
  fs::create_directories(dir);
  write_file_atomically(dir / "broken.toml", "[run]\niterations = 3\ntask = \"arm-ik\n");
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({"train", "--config", (dir / "broken.toml").string(), "--out", (dir / "r").string()}), kExitUsage);
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("broken.toml:3"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "r" / "rollouts.lsrl"));

  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({"train", "--algorithm", "sgd", "--out", (dir / "r").string()}), kExitUsage);
  err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("run.algorithm"), std::string::npos) << err;

  EXPECT_EQ(cli({"train", "--resume", (dir / "nothing-here").string()}), kExitUsage);

  // A policy for another robot size, and a damaged policy file.
  PolicyFile wrong;
  wrong.task = "arm-ik";
  wrong.algorithm = "peppcer";
  wrong.policy.mean = Eigen::MatrixXd::Zero(7, 19);
  wrong.policy.projection = Eigen::MatrixXd::Zero(7, 5);
  wrong.policy.variance = Eigen::VectorXd::Ones(7);
  write_policy_file(dir / "seven.lsps", wrong);
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({"play", "--task", "arm-ik", "--policy", (dir / "seven.lsps").string()}), kExitUsage);
  err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("another robot size"), std::string::npos) << err;
  std::string text = read_whole_file(dir / "seven.lsps");
  text[text.size() / 2] = text[text.size() / 2] == '0' ? '1' : '0';
  write_file_atomically(dir / "damaged.lsps", text);
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({"play", "--task", "arm-ik", "--policy", (dir / "damaged.lsps").string()}), kExitUsage);
  err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("checksum"), std::string::npos) << err;
}

// learner.fall_metric through the command: a metric the task does not report is refused by
// name before anything is written, with the task's own metrics listed; one it reports reaches the
// run's guard (settings.toml keeps it, and with the arm's sum_distance_m under its median as a
// "fall" the guard judges differently from the run without it).
TEST(Train, TheFallMetricMustBeOneTheTaskReportsAndReachesTheGuard) {
  const fs::path dir = fresh_dir("fall-metric");
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({"train", "--task", "arm-ik", "--out", (dir / "r").string(), "--set", "learner.guard_fraction=0.5",
                 "--set", "learner.fall_metric=head_fraction", "--set", "learner.fall_below=0.9",
                 "--set", "learner.guard_prefers_standing=true"}),
            kExitUsage);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("reports no metric \"head_fraction\""), std::string::npos) << err;
  EXPECT_NE(err.find("sum_distance_m"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "r" / "rollouts.lsrl"));

  TrainOptions plain = guarded_small_arm(dir / "plain");
  plain.settings.learner.guard_fraction = 0.5;
  const RunSummary without = train(plain);
  std::vector<double> distances;
  const auto rows = read_csv(dir / "plain" / "curve.csv");
  const auto column = static_cast<std::size_t>(std::find(rows[0].begin(), rows[0].end(), "eval_sum_distance_m") - rows[0].begin());
  ASSERT_LT(column, rows[0].size());
  for (std::size_t i = 1; i < rows.size(); ++i) distances.push_back(std::stod(rows[i][column]));
  std::sort(distances.begin(), distances.end());
  TrainOptions fall = guarded_small_arm(dir / "fall");
  fall.settings.learner.guard_fraction = 0.5;
  fall.settings.learner.fall_metric = "sum_distance_m";
  fall.settings.learner.fall_below = distances[distances.size() / 2];
  fall.settings.learner.guard_prefers_standing = true;
  const RunSummary with = train(fall);
  EXPECT_EQ(load_settings_file(dir / "fall" / "settings.toml").learner.fall_metric, "sum_distance_m");
  EXPECT_NE(read_whole_file(dir / "fall" / "curve.csv"), read_whole_file(dir / "plain" / "curve.csv"));
  EXPECT_NE(with.counters.guard_rejections, without.counters.guard_rejections);
}

TEST(Train, AnExistingRunIsNeverOverwrittenAndPlayRunsItsPolicy) {
  const fs::path dir = fresh_dir("exists");
  TrainOptions o;
  o.settings = arm_settings(dir);
  o.settings.run.iterations = 2;
  o.quiet = true;
  train(o);
  const std::string log_before = read_whole_file(dir / "rollouts.lsrl");
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({"train", "--task", "arm-ik", "--out", dir.string()}), kExitUsage);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  EXPECT_EQ(read_whole_file(dir / "rollouts.lsrl"), log_before);
  // play: the mean policy's return equals the last evaluation of the run (same plant, same Θ).
  PlayOptions po;
  po.settings = load_settings_file(dir / "settings.toml");
  po.policy = dir / "policy.lsps";
  po.episodes = 2;
  const PlayReport r = play(po);
  ASSERT_EQ(r.returns.size(), 2u);
  const auto scan = scan_rollout_log(dir / "rollouts.lsrl");
  EXPECT_EQ(r.returns[0], scan.episodes.back().total_return());
  EXPECT_EQ(r.returns[1], r.returns[0]);
  EXPECT_EQ(r.rt.rt_heap_allocations, 0u);
}

TEST(Train, TheOfflineUpdateReproducesTheOnlineUpdateExactly) {
  // power-adaptive-joint is the variant this test covered as "power-adaptive" before issue 10;
  // power-adaptive (a variance per parameter) keeps state a policy file does not hold (refused).
  for (const std::string a : {"peppcer", "power-adaptive-joint"}) {
    SCOPED_TRACE(a);
    const fs::path dir = fresh_dir("offline_" + a);
    TrainOptions o;
    o.settings = arm_settings(dir, a);
    o.settings.run.iterations = 4;
    o.quiet = true;
    train(o);
    const fs::path out = dir / "offline-3.lsps";
    ASSERT_EQ(cli({"update", "--rollouts", (dir / "rollouts.lsrl").string(), "--policy",
                   policy_path(dir, 2).string(), "--out", out.string()}),
              0);
    const PolicyFile online = read_policy_file(policy_path(dir, 3));
    const PolicyFile offline = read_policy_file(out);
    EXPECT_EQ(offline.version, 3u);
    EXPECT_EQ((offline.policy.mean - online.policy.mean).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((offline.policy.variance - online.policy.variance).cwiseAbs().maxCoeff(), 0.0);
    if (a == "peppcer") {
      EXPECT_EQ((offline.policy.projection - online.policy.projection).cwiseAbs().maxCoeff(), 0.0);
    }
    // And it differs from the policy it started from (an update happened).
    EXPECT_GT((offline.policy.mean - read_policy_file(policy_path(dir, 2)).policy.mean).cwiseAbs().maxCoeff(), 0.0);
  }
}

// Algorithm 1 of the paper, written here from eqs. 15–17, 19, 21 and 23 with dense inverses: the
// E-step and the W/σ² steps about the OLD mean (the one the batch was sampled around), weights
// Q_t = Σ_{t' >= t} r_t' + r_{T+1} untransformed, no ridge, isotropic noise.
lsps::learner::LatentPolicy algorithm1_reference(const lsps::learner::LatentPolicy& old, const Eigen::MatrixXd& phi,
                                                 const std::vector<LoggedEpisode>& episodes) {
  const Eigen::Index d = old.mean.rows(), p = old.mean.cols(), n = old.projection.cols();
  const double sigma2 = old.variance(0);
  const Eigen::MatrixXd& w = old.projection;
  const Eigen::MatrixXd c = (sigma2 * Eigen::MatrixXd::Identity(n, n) + w.transpose() * w).inverse();
  Eigen::MatrixXd a_num = Eigen::MatrixXd::Zero(d, p), a_den = Eigen::MatrixXd::Zero(p, p);
  Eigen::MatrixXd w_num = Eigen::MatrixXd::Zero(d, n), w_den = Eigen::MatrixXd::Zero(n, n);
  double q_sum = 0.0;
  struct Term {
    double q, s;
    Eigen::VectorXd r, ey;
    Eigen::MatrixXd eyy;
  };
  std::vector<Term> terms;
  for (const LoggedEpisode& e : episodes) {
    const Eigen::Index steps = e.rewards.size();
    for (Eigen::Index t = 0; t < steps; ++t) {
      double q = e.terminal_reward;
      for (Eigen::Index u = t; u < steps; ++u) q += e.rewards(u);
      const Eigen::VectorXd f = phi.col(t);
      const double s = f.dot(f);
      const Eigen::VectorXd a = e.actions.col(t);  // D × T
      a_num += q * a * f.transpose() / s;
      a_den += q * f * f.transpose() / s;
      Term term{q, s, a - old.mean * f, Eigen::VectorXd(), Eigen::MatrixXd()};
      term.ey = c * w.transpose() * term.r;                                 // eq. 16
      term.eyy = c * sigma2 * s + term.ey * term.ey.transpose();            // eq. 17
      w_num += q * term.r * term.ey.transpose() / s;
      w_den += q * term.eyy / s;
      q_sum += q;
      terms.push_back(term);
    }
  }
  lsps::learner::LatentPolicy out;
  out.mean = a_num * a_den.inverse();  // eq. 19
  out.projection = w_num * w_den.inverse();  // eq. 21
  double v = 0.0;
  for (const Term& t : terms)
    v += t.q / t.s *
         (t.r.dot(t.r) - 2.0 * t.r.dot(out.projection * t.ey) + (t.eyy * out.projection.transpose() * out.projection).trace());
  out.variance = Eigen::VectorXd::Constant(d, v / (static_cast<double>(d) * q_sum));  // eq. 23
  return out;
}

TEST(Train, OneOfflineUpdateWithAlgorithm1sConventionsIsAlgorithm1) {
  const fs::path dir = fresh_dir("algorithm1");
  TrainOptions o;
  o.settings = arm_settings(dir, "peppcer");
  o.settings.run.iterations = 3;
  o.settings.learner.transform = "none";           // Algorithm 1 weights by Q_t itself
  o.settings.learner.residual_mean = "sampling";   // and takes its E-step and M-steps about M_old
  o.settings.learner.mean_ridge = 0.0;             // eq. 19 without a ridge (well-posed here)
  o.settings.learner.variance_floor = 1e-12;
  o.settings.learner.variance_ceiling = 100.0;
  o.quiet = true;
  train(o);
  const PolicyFile before = read_policy_file(policy_path(dir, 2));
  std::vector<LoggedEpisode> batch;
  for (const LoggedEpisode& e : scan_rollout_log(dir / "rollouts.lsrl").episodes)
    if (e.kind == EpisodeKind::kSample && e.usable() && e.policy_version == 2) batch.push_back(e);
  ASSERT_EQ(batch.size(), 15u);
  const fs::path out = dir / "algorithm1-3.lsps";
  ASSERT_EQ(cli({"update", "--rollouts", (dir / "rollouts.lsrl").string(), "--policy", policy_path(dir, 2).string(),
                 "--out", out.string()}),
            0);
  const PolicyFile got = read_policy_file(out);
  const lsps::learner::LatentPolicy ref =
      algorithm1_reference(before.policy, task_shape(o.settings).features_pt, batch);
  auto rel = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); };
  EXPECT_LT(rel(got.policy.mean, ref.mean), 1e-10);
  EXPECT_LT(rel(got.policy.projection, ref.projection), 1e-9);
  EXPECT_LT(rel(got.policy.variance, ref.variance), 1e-9);
  // The library's default conventions (new mean, ridge 1e-9) give a different update: the settings matter.
  const fs::path out_default = dir / "default-3.lsps";
  ASSERT_EQ(cli({"update", "--rollouts", (dir / "rollouts.lsrl").string(), "--policy", policy_path(dir, 2).string(),
                 "--out", out_default.string(), "--set", "learner.residual_mean=updated", "--set",
                 "learner.mean_ridge=1e-9"}),
            0);
  EXPECT_GT(rel(read_policy_file(out_default).policy.projection, ref.projection), 1e-6);
}

TEST(Train, TheSteadyClockLoopReportsWakeUpLatency) {
  const fs::path dir = fresh_dir("steady");
  TrainOptions o;
  o.settings = arm_settings(dir);
  o.settings.run.iterations = 2;
  o.settings.run.rollouts_per_iteration = 4;
  o.settings.arm.steps = 20;
  o.settings.rt.clock = "steady";
  o.settings.rt.control_rate_hz = 1000.0;
  o.settings.rt.fifo_priority = 0;  // SCHED_FIFO is not ours to take in CI
  o.quiet = true;
  const RunSummary sum = train(o);
  EXPECT_TRUE(sum.finished);
  EXPECT_EQ(sum.rt.rt_heap_allocations, 0u);
  EXPECT_GT(sum.rt.ticks, 11u * 20u);
  EXPECT_GT(sum.rt.latency_max_ns, 0);  // real sleeps wake late by something
  EXPECT_LE(sum.rt.latency_min_ns, sum.rt.latency_max_ns);
  EXPECT_GE(sum.rt.latency_p999_us, sum.rt.latency_p99_us);
  // Wall time >= ticks × period (a steady clock cannot run faster than real time).
  EXPECT_GE(sum.wall_s, static_cast<double>(sum.rt.ticks) * 1e-3 * 0.99);
}

// run::RolloutWorker — the RT side without the learner, as an MPI worker rank (or any transport)
// drives it: the episodes of a finished one-process run, sent again in reverse order to a fresh
// worker on a fresh rig, come back with the very rewards, commands and metrics the run logged
// (each episode depends on its parameters only), in the order submitted, with no RT allocation.
TEST(RolloutWorker, RunsAnyEpisodeToTheRecordTheOneProcessRunLogged) {
  const fs::path out = fresh_dir("worker");
  Settings s = arm_settings(out);
  s.run.iterations = 3;
  TrainOptions o;
  o.settings = s;
  o.quiet = true;
  train(o);
  const RolloutLogScan log = scan_rollout_log(out / "rollouts.lsrl");
  ASSERT_GE(log.episodes.size(), 40u);

  Rig rig = make_rig(s);
  lsps::run::RunOptions ro;
  ro.backend_name = "sim";
  lsps::run::RolloutWorker worker(rig, ro);
  worker.start();
  std::vector<std::size_t> sent;
  for (std::size_t k = log.episodes.size(); k-- > 0;) sent.push_back(k);
  std::size_t next = 0, back = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (back < sent.size() && std::chrono::steady_clock::now() < give_up) {
    while (next < sent.size()) {
      lsps::run::RolloutWorker::EpisodeParams* slot = worker.claim();
      if (slot == nullptr) break;
      const LoggedEpisode& e = log.episodes[sent[next]];
      ASSERT_TRUE(lsps::rt::ok(slot->resize({static_cast<int>(e.theta.rows()), static_cast<int>(e.theta.cols()),
                                             static_cast<int>(e.latent_z.cols())})));
      slot->theta = e.theta;
      slot->latent_z = e.latent_z;
      slot->noise_e = e.noise_e;
      slot->episode_id = e.episode_id;
      slot->policy_version = e.policy_version;
      slot->evaluation = e.kind == EpisodeKind::kEvaluation;
      ASSERT_TRUE(lsps::rt::ok(worker.submit()));
      ++next;
    }
    const lsps::hal::EpisodeMetrics* m = nullptr;
    while (const lsps::run::RolloutWorker::RolloutRecord* rec = worker.peek_finished(m)) {
      const LoggedEpisode& e = log.episodes[sent[back]];
      SCOPED_TRACE("episode " + std::to_string(e.episode_id));
      EXPECT_EQ(rec->episode_id, e.episode_id);
      ASSERT_TRUE(rec->completed);
      ASSERT_EQ(rec->steps, e.rewards.size());
      EXPECT_EQ(Eigen::VectorXd(rec->rewards.head(rec->steps)), e.rewards);
      EXPECT_EQ(static_cast<double>(rec->terminal_reward), e.terminal_reward);
      EXPECT_EQ(Eigen::MatrixXd(rec->q_cmd_rad.topRows(rec->steps)), e.q_cmd_rad);
      ASSERT_NE(m, nullptr);
      ASSERT_EQ(static_cast<std::size_t>(m->count), e.metrics.size());
      for (int k = 0; k < m->count; ++k) EXPECT_EQ(m->values[k], e.metrics[static_cast<std::size_t>(k)].second);
      worker.release_finished();
      ++back;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_EQ(back, sent.size());
  EXPECT_EQ(worker.failure(), "");
  const lsps::run::RtReport rt = worker.stop();
  EXPECT_EQ(rt.episodes_completed, sent.size());
  EXPECT_EQ(rt.rt_heap_allocations, 0u);
  fs::remove_all(out);
}
