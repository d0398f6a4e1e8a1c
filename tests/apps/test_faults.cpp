// Faults during a run of the real command (`lsps train` / `lsps play` through run_cli with a rig
// whose bus fails on purpose) never hang it: a drive fault that clears after a re-activation is
// survived (the aborted episodes rejected, counted and run again), one that never clears stops the
// run with exit code 4 and a resumable folder, a stop request ends it at an episode boundary.
// Bad settings that crashed or passed silently before are refused with exit code 2.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "lsps/apps/commands.hpp"
#include "lsps/apps/train.hpp"
#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/learner/store/rollout_log.hpp"

namespace fs = std::filesystem;
using namespace lsps::apps;
namespace hal = lsps::hal;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("lsps_faults_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// A drive bus that latches a fault on every joint after `fault_after` reads — as SocketCanBus does
// when its drives stop answering — and keeps it until activate() clears it, which works only
// `clears` times (then the drives stay dead).
class LatchingFaultBus final : public hal::JointBus {
 public:
  LatchingFaultBus(std::shared_ptr<hal::JointBus> inner, int fault_after, int clears)
      : inner_(std::move(inner)), fault_after_(fault_after), clears_left_(clears) {}
  int joints() const noexcept override { return inner_->joints(); }
  hal::BusStatus activate() noexcept override {
    ++activations;
    if (latched_ && clears_left_ > 0) {
      --clears_left_;
      latched_ = false;
      reads_ = 0;
      fault_after_ *= 4;  // the next fault comes later
    }
    return inner_->activate();
  }
  hal::BusStatus deactivate() noexcept override {
    ++deactivations;
    return inner_->deactivate();
  }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override { return inner_->write(cmd); }
  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override {
    const hal::BusStatus st = inner_->read(state, deadline_ns);
    if (++reads_ > fault_after_) latched_ = true;
    if (!latched_) return st;
    for (int j = 0; j < state.joints; ++j) state.status[static_cast<std::size_t>(j)] = hal::JointStatus::kFault;
    return hal::BusStatus::kPartial;
  }
  std::atomic<int> activations{0}, deactivations{0};

 private:
  std::shared_ptr<hal::JointBus> inner_;
  int fault_after_;
  int clears_left_;
  int reads_ = 0;
  bool latched_ = false;
};

int cli(std::vector<std::string> args, const RigFactory& f = {}) {
  args.insert(args.begin(), "lsps");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return run_cli(static_cast<int>(argv.size()), argv.data(), f);
}

std::vector<std::string> small_arm(const fs::path& dir) {
  return {"train", "--task", "arm-ik", "--iterations", "4", "--rollouts", "6", "--out", dir.string(), "-q",
          "--set", "arm.joints=4", "--set", "arm.steps=20", "--set", "policy.features=5", "--set", "policy.latent=2"};
}

nlohmann::json summary(const fs::path& dir) {
  return nlohmann::json::parse(lsps::learner::store::read_whole_file(dir / "summary.json"));
}

}  // namespace

TEST(Faults, ADriveFaultThatClearsIsSurvivedAndTheAbortedEpisodeRunsAgain) {
  const fs::path dir = fresh_dir("clears");
  std::shared_ptr<LatchingFaultBus> bus;
  const RigFactory f = [&](const Settings& s) {
    Rig rig = make_arm_rig(s);
    bus = std::make_shared<LatchingFaultBus>(rig.bus, 130, 1000);
    rig.bus = bus;
    return rig;
  };
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(cli(small_arm(dir), f), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
  const auto j = summary(dir);
  EXPECT_TRUE(j["finished"].get<bool>());
  EXPECT_EQ(j["iterations_done"].get<int>(), 4);
  EXPECT_GE(j["rt"]["reactivations"].get<int>(), 1);
  EXPECT_EQ(j["rt"]["loop_runs"].get<int>(), j["rt"]["reactivations"].get<int>() + 1);
  EXPECT_GE(j["learner"]["rejected_aborted"].get<int>(), 1);          // the episode in flight
  EXPECT_EQ(j["learner"]["samples_used"].get<int>(), 4 * 6);          // ... run again: every batch full
  EXPECT_EQ(j["rt"]["rt_heap_allocations"].get<int>(), 0);
  EXPECT_EQ(bus->deactivations.load(), 1);                            // drives off at the end
  // The aborted episodes are in the log, flagged, not lost.
  const auto scan = lsps::learner::store::scan_rollout_log(dir / "rollouts.lsrl");
  int aborted = 0;
  for (const auto& e : scan.episodes) aborted += e.aborted && e.rejected;
  EXPECT_EQ(aborted, j["learner"]["rejected_aborted"].get<int>());
}

TEST(Faults, ADriveFaultThatNeverClearsStopsTheRunWithExitCode4AndAResumableFolder) {
  const fs::path dir = fresh_dir("dead");
  std::shared_ptr<LatchingFaultBus> bus;
  const RigFactory dead = [&](const Settings& s) {
    Rig rig = make_arm_rig(s);
    bus = std::make_shared<LatchingFaultBus>(rig.bus, 130, 0);
    rig.bus = bus;
    return rig;
  };
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(cli(small_arm(dir), dead), kExitRun);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60)) << "it hung on the fault";
  EXPECT_EQ(bus->deactivations.load(), 1);
  EXPECT_GE(bus->activations.load(), 1 + 5);  // the start + max_reenables_in_a_row (default 5)
  EXPECT_NE(lsps::learner::store::read_whole_file(dir / "events.log").find("the drives stayed faulted"),
            std::string::npos);
  // Nothing logged is lost, and the folder resumes (on a bus that works) to the end.
  const auto before = lsps::learner::store::scan_rollout_log(dir / "rollouts.lsrl");
  EXPECT_GE(before.episodes.size(), 1u);
  EXPECT_EQ(before.dropped_bytes, 0u);
  EXPECT_EQ(cli({"train", "--resume", dir.string(), "-q"}), 0);
  EXPECT_TRUE(summary(dir)["finished"].get<bool>());
}

TEST(Faults, PlayOnABusThatStaysFaultedEndsWithAnErrorInsteadOfWaitingForever) {
  const fs::path dir = fresh_dir("play");
  ASSERT_EQ(cli(small_arm(dir)), 0);
  const RigFactory dead = [](const Settings& s) {
    Rig rig = make_arm_rig(s);
    rig.bus = std::make_shared<LatchingFaultBus>(rig.bus, 5, 0);
    return rig;
  };
  PlayOptions o;
  o.settings = load_settings_file(dir / "settings.toml");
  o.policy = dir / "policy.lsps";
  o.rig_factory = dead;
  o.timeout_s_per_episode = 2.0;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    play(o);
    FAIL() << "play finished on a dead bus";
  } catch (const CommandError& e) {
    EXPECT_EQ(e.exit_code, kExitRun);
    EXPECT_NE(std::string(e.what()).find("no episode finished"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30));
}

TEST(Faults, KilledBeforeTheFirstRolloutTheFolderResumesAsAFreshRun) {
  const fs::path dir = fresh_dir("early");
  ASSERT_EQ(cli(small_arm(dir)), 0);
  const std::string reference = lsps::learner::store::read_whole_file(dir / "policy.lsps");
  // What a kill right after settings.toml leaves: the settings, no log, no policy.
  const fs::path early = fresh_dir("early_kill");
  fs::create_directories(early);
  fs::copy_file(dir / "settings.toml", early / "settings.toml");
  EXPECT_EQ(cli({"train", "--resume", early.string(), "-q"}), 0);
  EXPECT_EQ(lsps::learner::store::read_whole_file(early / "policy.lsps"), reference);  // the same run
}

TEST(Faults, ResumeWithMoreIterationsRecordsThemForTheNextResume) {
  const fs::path dir = fresh_dir("extend");
  ASSERT_EQ(cli(small_arm(dir)), 0);
  ASSERT_EQ(cli({"train", "--resume", dir.string(), "--iterations", "6", "-q"}), 0);
  EXPECT_EQ(load_settings_file(dir / "settings.toml").run.iterations, 6);
  EXPECT_EQ(cli({"train", "--resume", dir.string(), "-q"}), 0);  // nothing left to do, and no error
  EXPECT_EQ(lsps::learner::store::read_policy_file(dir / "policy.lsps").version, 6u);
}

TEST(Faults, AKillBetweenThePolicyFilesLeavesNoStalePolicyAfterResume) {
  const fs::path dir = fresh_dir("stale");
  ASSERT_EQ(cli(small_arm(dir)), 0);
  // What a kill between policies/policy-4 and policy.lsps leaves: policy.lsps at version 3.
  fs::copy_file(dir / "policies" / "policy-000003.lsps", dir / "policy.lsps", fs::copy_options::overwrite_existing);
  EXPECT_EQ(cli({"train", "--resume", dir.string(), "-q"}), 0);
  EXPECT_EQ(lsps::learner::store::read_policy_file(dir / "policy.lsps").version, 4u);
  EXPECT_EQ(lsps::learner::store::read_whole_file(dir / "policy.lsps"),
            lsps::learner::store::read_whole_file(dir / "policies" / "policy-000004.lsps"));
}

TEST(Faults, SettingsThatCrashedOrPassedSilentlyAreRefusedWithExitCode2) {
  const fs::path dir = fresh_dir("bad");
  const std::vector<std::vector<std::string>> bad = {
      {"--iterations", "-3"}, {"--iterations", "0"}, {"--rollouts", "0"}, {"--rate", "0"}, {"--latent", "0"},
      {"--set", "rt.control_rate_hz=1e-9"}, {"--set", "nao.alpha=nan"}, {"--set", "learner.em_iterations=2000000000"},
      {"--set", "policy.latent=11"} /* > arm.joints = 4 */, {"--config", fs::temp_directory_path().string()}};
  for (const auto& extra : bad) {
    // Nothing else names the setting under test (the named options come before --set).
    std::vector<std::string> args = {"train", "--task", "arm-ik", "--out", dir.string(), "-q", "--set", "arm.joints=4"};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_EQ(cli(args), kExitUsage) << extra[0] << " " << extra[1];
    EXPECT_FALSE(fs::exists(dir / "settings.toml")) << "a refused run left a folder behind: " << extra[1];
  }
  // A negative seed is a seed, as with --set run.seed=-7.
  std::vector<std::string> args = small_arm(dir);
  args.insert(args.end(), {"--seed", "-7"});
  ASSERT_EQ(cli(args), 0);
  EXPECT_EQ(load_settings_file(dir / "settings.toml").run.seed, -7);
}

TEST(Faults, ADamagedByteInTheMiddleOfTheLogLosesThatRecordOnly) {
  const fs::path dir = fresh_dir("damaged_log");
  ASSERT_EQ(cli(small_arm(dir)), 0);
  const auto clean = lsps::learner::store::scan_rollout_log(dir / "rollouts.lsrl");
  ASSERT_GE(clean.episodes.size(), 20u);
  const std::size_t victim = clean.episodes.size() / 2;
  std::string bytes = lsps::learner::store::read_whole_file(dir / "rollouts.lsrl");
  bytes[clean.offsets[victim] + 64] ^= 0x08;
  lsps::learner::store::write_file_atomically(dir / "rollouts.lsrl", bytes);
  // lsps update reads every intact record around the damage and says where it was.
  EXPECT_EQ(cli({"update", "--rollouts", (dir / "rollouts.lsrl").string(), "--policy", (dir / "policy.lsps").string(),
                 "--all", "--out", (dir / "updated.lsps").string()}),
            0);
  // The resume keeps the intact records after the damage (salvage log), replays the ones before.
  ASSERT_EQ(cli({"train", "--resume", dir.string(), "-q"}), 0);
  const auto j = summary(dir);
  EXPECT_EQ(j["damaged_regions"].get<int>(), 1);
  EXPECT_EQ(j["replayed_episodes"].get<std::size_t>(), victim);
  EXPECT_EQ(j["salvaged_records"].get<std::size_t>(), clean.episodes.size() - victim - 1);
  const fs::path salvage = dir / ("rollouts.salvaged-" + std::to_string(clean.offsets[victim]) + ".lsrl");
  ASSERT_TRUE(fs::exists(salvage));
  const auto kept = lsps::learner::store::scan_rollout_log(salvage);
  ASSERT_EQ(kept.episodes.size(), clean.episodes.size() - victim - 1);
  EXPECT_EQ(kept.episodes.front().episode_id, clean.episodes[victim + 1].episode_id);
  EXPECT_NE(lsps::learner::store::read_whole_file(dir / "events.log").find("damaged record at byte"), std::string::npos);
  EXPECT_TRUE(j["finished"].get<bool>());
}

// The disk fills up in the middle of a run. Here a file size limit (RLIMIT_FSIZE, SIGXFSZ ignored)
// makes the rollout log's append fail with EFBIG, in a child process so that the limit stays
// there; a real full filesystem (ENOSPC on a small tmpfs) is the VM fault job's (tests/vm/).
TEST(Faults, ADiskThatFillsUpMidRunNamesTheCauseKeepsEveryLoggedEpisodeAndResumes) {
  const fs::path dir = fresh_dir("disk_full"), ref = fresh_dir("disk_full_ref");
  const std::vector<std::string> args_of_run = {
      "train", "--task", "arm-ik", "--iterations", "30", "--rollouts", "10", "-q", "--set", "arm.joints=10",
      "--set", "arm.steps=30", "--set", "policy.features=8"};
  auto with_out = [&](const fs::path& out) {
    std::vector<std::string> a = args_of_run;
    a.insert(a.end(), {"--out", out.string()});
    return a;
  };
  ASSERT_EQ(cli(with_out(ref)), 0);
  const auto ref_log = lsps::learner::store::scan_rollout_log(ref / "rollouts.lsrl");
  constexpr rlim_t kLimitBytes = 3u << 19;  // 1.5 MiB: the 1 MiB reserve fits, the log does not
  ASSERT_GT(fs::file_size(ref / "rollouts.lsrl"), kLimitBytes) << "the run must outgrow the limit";

  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{kLimitBytes, kLimitBytes};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    ::_exit(cli(with_out(dir)));
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 4) << "a failed write stops the run with the run-failure exit code";

  // The cause is in events.log, beside the line that tells the reserve went.
  const std::string events = lsps::learner::store::read_whole_file(dir / "events.log");
  EXPECT_NE(events.find("run stopped: cannot append to rollout log"), std::string::npos) << events;
  EXPECT_NE(events.find("File too large"), std::string::npos) << events;
  EXPECT_NE(events.find("reserve was given back"), std::string::npos) << events;
  // The log ends on a whole record (the one that did not fit was cut off again), and the summary
  // has the true counts: every logged episode, plus the one whose record did not fit.
  const auto scan = lsps::learner::store::scan_rollout_log(dir / "rollouts.lsrl");
  EXPECT_EQ(scan.dropped_bytes, 0u);
  EXPECT_TRUE(scan.damaged.empty());
  ASSERT_GT(scan.episodes.size(), 20u);
  const auto j = summary(dir);
  EXPECT_FALSE(j["finished"].get<bool>());
  EXPECT_EQ(j["learner"]["episodes"].get<std::size_t>(), scan.episodes.size() + 1);
  EXPECT_EQ(j["iterations_done"].get<std::size_t>(), scan.episodes.size() / 11);  // 10 samples + 1 evaluation
  EXPECT_GE(j["iterations_done"].get<int>(), 2);
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << "left behind: " << entry.path();
  EXPECT_FALSE(fs::exists(dir / ".reserve"));
  // Every logged episode is the uninterrupted run's, and a resume with room ends where it does.
  for (std::size_t i = 0; i < scan.episodes.size(); ++i)
    ASSERT_EQ(scan.episodes[i].theta, ref_log.episodes[i].theta) << "episode " << i;
  ASSERT_EQ(cli({"train", "--resume", dir.string(), "-q"}), 0);
  EXPECT_EQ(lsps::learner::store::read_whole_file(dir / "policy.lsps"),
            lsps::learner::store::read_whole_file(ref / "policy.lsps"));
  EXPECT_TRUE(summary(dir)["finished"].get<bool>());
}

// The curve plot of a run in a folder whose name has a quote, and of a run without evaluations
// (every eval_return is nan): both used to end without curve.png (gnuplot's quoting, and a plot
// of a column with no finite point).
TEST(Faults, AQuoteInTheFolderNameOrNoEvaluationsStillGivesACurvePng) {
  const fs::path quoted = fresh_dir("it's");
  ASSERT_EQ(cli(small_arm(quoted)), 0);
  ASSERT_TRUE(fs::exists(quoted / "curve.png"));
  EXPECT_EQ(lsps::learner::store::read_whole_file(quoted / "curve.png").substr(1, 3), "PNG");
  const fs::path no_eval = fresh_dir("no_eval");
  std::vector<std::string> args = small_arm(no_eval);
  args.insert(args.end(), {"--set", "run.evaluate=false"});
  ASSERT_EQ(cli(args), 0);
  ASSERT_TRUE(fs::exists(no_eval / "curve.png"));
  EXPECT_EQ(lsps::learner::store::read_whole_file(no_eval / "curve.png").substr(1, 3), "PNG");
  EXPECT_FALSE(fs::exists(no_eval / "curve.png.gp"));
}
