// kill -9 in the middle of a real `lsps train` process, then `lsps train --resume`: the resumed run
// ends with exactly the policy, learning curve and episode sequence of an uninterrupted run with
// the same settings (so nothing but the episode in flight was lost), and a torn tail on the log is
// detected and dropped.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/rollout_log.hpp"

namespace fs = std::filesystem;

using namespace lsps::learner;
using namespace lsps::learner::store;

namespace {

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::execv(LSPS_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

std::vector<std::string> train_args(const fs::path& out) {
  return {LSPS_BINARY,    "train",     "--task",         "arm-ik",      "--iterations",   "24",
          "--rollouts",   "10",        "--seed",         "9",           "--set",          "arm.joints=10",
          "--set",        "arm.steps=30", "--set",       "policy.features=8", "--set",    "learner.transform=exp",
          "--set",        "policy.initial_variance=0.05", "--quiet", "--out", out.string()};
}

std::size_t lines_in(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

std::vector<std::string> column(const fs::path& csv, std::size_t col) {
  std::ifstream in(csv);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    std::size_t start = 0;
    for (std::size_t c = 0; c < col; ++c) start = line.find(',', start) + 1;
    out.push_back(line.substr(start, line.find(',', start) - start));
  }
  return out;
}

}  // namespace

TEST(KillResume, AKilledRunResumesToExactlyTheUninterruptedResult) {
  const fs::path base = fs::temp_directory_path() / ("lsps_kill_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path ref = base / "reference", victim = base / "killed";

  ASSERT_EQ(wait_exit(spawn(train_args(ref))), 0);

  const pid_t pid = spawn(train_args(victim));
  // Let it learn for a while: kill it once 8 updates are in the curve (mid-run, mid-iteration).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (lines_in(victim / "curve.csv") < 10 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(17));  // somewhere inside an iteration
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  ASSERT_EQ(wait_exit(pid), -SIGKILL) << "the run finished before it could be killed";

  const RolloutLogScan at_kill = scan_rollout_log(victim / "rollouts.lsrl");
  ASSERT_GT(at_kill.episodes.size(), 8u * 11u);
  const RolloutLogScan full = scan_rollout_log(ref / "rollouts.lsrl");
  ASSERT_LT(at_kill.episodes.size(), full.episodes.size()) << "the run finished before it could be killed";
  // A torn record, as a kill in the middle of a write would leave it.
  {
    std::ofstream tail(victim / "rollouts.lsrl", std::ios::app | std::ios::binary);
    const char torn[] = "RRC1\x40\x00\x00\x00partial-record";
    tail.write(torn, sizeof torn - 1);
  }

  std::vector<std::string> resume = {LSPS_BINARY, "train", "--resume", victim.string(), "--quiet"};
  ASSERT_EQ(wait_exit(spawn(resume)), 0);

  // The same final policy, byte for byte, and the same learning curve.
  EXPECT_EQ(read_whole_file(victim / "policy.lsps"), read_whole_file(ref / "policy.lsps"));
  EXPECT_EQ(column(victim / "curve.csv", 3), column(ref / "curve.csv", 3));  // eval_return
  EXPECT_EQ(column(victim / "curve.csv", 4), column(ref / "curve.csv", 4));  // batch mean
  for (int v = 0; v <= 24; ++v) {
    char name[32];
    std::snprintf(name, sizeof name, "policy-%06d.lsps", v);
    EXPECT_EQ(read_whole_file(victim / "policies" / name), read_whole_file(ref / "policies" / name)) << name;
  }
  // The same episodes in the same order: only the one in flight was run again.
  const RolloutLogScan resumed = scan_rollout_log(victim / "rollouts.lsrl");
  EXPECT_EQ(resumed.dropped_bytes, 0u);
  ASSERT_EQ(resumed.episodes.size(), full.episodes.size());
  for (std::size_t i = 0; i < full.episodes.size(); ++i) {
    ASSERT_EQ(resumed.episodes[i].theta, full.episodes[i].theta) << "episode " << i;
    ASSERT_EQ(resumed.episodes[i].rewards, full.episodes[i].rewards) << "episode " << i;
  }
  const auto summary = nlohmann::json::parse(read_whole_file(victim / "summary.json"));
  EXPECT_EQ(summary["sessions"].get<int>(), 2);
  EXPECT_EQ(summary["replayed_episodes"].get<std::size_t>(), at_kill.episodes.size());
  EXPECT_EQ(summary["dropped_tail_bytes"].get<std::uint64_t>(), at_kill.dropped_bytes + 22u);
  EXPECT_TRUE(summary["finished"].get<bool>());
  EXPECT_EQ(summary["rt"]["rt_heap_allocations"].get<std::uint64_t>(), 0u);
  EXPECT_NE(read_whole_file(victim / "events.log").find("resume: replayed"), std::string::npos);
  fs::remove_all(base);
}

// The crash matrix: kill -9 exactly at each write boundary of the run folder (crash_point.hpp):
// right after settings.toml, after the log's header, after a rollout's append (the first, one
// in the middle, and the very last), after policies/policy-N and after policy.lsps (the initial
// policy, a middle update, the last update), after curve.csv. Every resume ends byte-identical to
// the uninterrupted run: the same final policy, every numbered policy, the curve, and the log's
// episodes in order.
namespace {

pid_t spawn_crashing(const std::vector<std::string>& args, const std::string& crash_at) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("LSPS_CRASH_AT", crash_at.c_str(), 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(LSPS_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

std::vector<std::string> matrix_args(const fs::path& out) {
  return {LSPS_BINARY, "train", "--task", "arm-ik", "--iterations", "8", "--rollouts", "6", "--seed", "4",
          "--set", "arm.joints=6", "--set", "arm.steps=20", "--set", "policy.features=6", "--quiet",
          "--out", out.string()};
}

}  // namespace

TEST(KillResume, AKillAtEveryWriteBoundaryResumesToTheUninterruptedRun) {
  const fs::path base = fs::temp_directory_path() / ("lsps_crash_matrix_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path ref = base / "reference";
  ASSERT_EQ(wait_exit(spawn(matrix_args(ref))), 0);
  const RolloutLogScan full = scan_rollout_log(ref / "rollouts.lsrl");
  const std::size_t records = full.episodes.size();
  ASSERT_GT(records, 40u);
  const std::vector<std::string> points = {
      "settings:1",        "log-created:1",    "log-append:1",         "log-append:" + std::to_string(records / 2),
      "log-append:" + std::to_string(records), "policy-numbered:1",    "policy-numbered:5",
      "policy-numbered:9", "policy-latest:1",  "policy-latest:5",      "policy-latest:9",
      "curve:1",           "curve:7"};
  for (const std::string& point : points) {
    SCOPED_TRACE(point);
    std::string name = point;
    for (char& c : name)
      if (c == ':') c = '_';
    const fs::path dir = base / name;
    ASSERT_EQ(wait_exit(spawn_crashing(matrix_args(dir), point)), -SIGKILL) << "no kill at " << point;
    ASSERT_EQ(wait_exit(spawn({LSPS_BINARY, "train", "--resume", dir.string(), "--quiet"})), 0);
    EXPECT_EQ(read_whole_file(dir / "policy.lsps"), read_whole_file(ref / "policy.lsps"));
    for (int v = 0; v <= 8; ++v) {
      char file[32];
      std::snprintf(file, sizeof file, "policy-%06d.lsps", v);
      EXPECT_EQ(read_whole_file(dir / "policies" / file), read_whole_file(ref / "policies" / file)) << file;
    }
    EXPECT_EQ(column(dir / "curve.csv", 3), column(ref / "curve.csv", 3));
    EXPECT_EQ(column(dir / "curve.csv", 4), column(ref / "curve.csv", 4));
    const RolloutLogScan resumed = scan_rollout_log(dir / "rollouts.lsrl");
    EXPECT_TRUE(resumed.damaged.empty());
    ASSERT_EQ(resumed.episodes.size(), records);
    for (std::size_t i = 0; i < records; ++i) {
      ASSERT_EQ(resumed.episodes[i].theta, full.episodes[i].theta) << "episode " << i;
      ASSERT_EQ(resumed.episodes[i].rewards, full.episodes[i].rewards) << "episode " << i;
    }
    const auto summary = nlohmann::json::parse(read_whole_file(dir / "summary.json"));
    EXPECT_TRUE(summary["finished"].get<bool>());
  }
  fs::remove_all(base);
}
