// `mpirun -n 3 --oversubscribe lsps train …` on localhost (OpenMPI; the flags it needs as root are
// set here, not by the user): the distributed run is the single-process run — the same policies
// byte for byte and the same rollout log record for record (all but each record's wall-clock time)
// — on the planar arm and on the Simbody NAO; a worker rank killed mid-run ends the job without a
// hang and leaves a folder that resumes (again under mpirun) to the uninterrupted run; a hung worker
// rank's episodes go to the others and the run finishes the same; a run that cannot start ends every
// rank with the error.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/rollout_log.hpp"

namespace fs = std::filesystem;
using namespace lsps::learner;
using namespace lsps::learner::store;

namespace {

// Runs `args` (args[0] is the program) with stdout and stderr into `log`; returns its pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    // Loopback only, shared memory between the ranks: no network interface is needed.
    ::setenv("OMPI_MCA_btl", "self,vader", 1);
    // Under ASan (the dev stage) address errors and UBSan stay on; leak checking is off in the
    // ranks: OpenMPI keeps its start-up allocations to the end, and its frames (no frame pointers,
    // components unloaded at exit) cannot be told apart from ours for a suppression.
    const char* asan = std::getenv("ASAN_OPTIONS");
    ::setenv("ASAN_OPTIONS", (std::string(asan != nullptr ? asan : "") + ":detect_leaks=0").c_str(), 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// The exit status, or -signal; -1000 when it did not end within `timeout` (it is killed then).
int wait_exit(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(300)) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    if (std::chrono::steady_clock::now() > give_up) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1000;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::vector<std::string> mpirun(int ranks, std::vector<std::string> lsps_args) {
  std::vector<std::string> a = {LSPS_MPIEXEC, "-n", std::to_string(ranks), "--oversubscribe", LSPS_BINARY};
  a.insert(a.end(), lsps_args.begin(), lsps_args.end());
  return a;
}

std::vector<std::string> one_process(std::vector<std::string> lsps_args) {
  lsps_args.insert(lsps_args.begin(), LSPS_BINARY);
  return lsps_args;
}

std::vector<std::string> arm_args(const fs::path& out, int iterations) {
  return {"train", "--task", "arm-ik", "--iterations", std::to_string(iterations), "--rollouts", "8", "--seed", "5",
          "--set", "arm.joints=8", "--set", "arm.steps=30", "--set", "policy.features=6", "--quiet",
          "--out", out.string()};
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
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

// Every field of every record, but the wall-clock time at which it was logged (and the measurement
// before the reset, below).
void expect_same_log(const fs::path& a, const fs::path& b) {
  const RolloutLogScan x = scan_rollout_log(a), y = scan_rollout_log(b);
  EXPECT_TRUE(x.damaged.empty());
  EXPECT_TRUE(y.damaged.empty());
  ASSERT_EQ(x.episodes.size(), y.episodes.size());
  for (std::size_t i = 0; i < x.episodes.size(); ++i) {
    const LoggedEpisode &p = x.episodes[i], &q = y.episodes[i];
    SCOPED_TRACE("record " + std::to_string(i));
    ASSERT_EQ(p.episode_id, q.episode_id);
    ASSERT_EQ(p.kind, q.kind);
    ASSERT_EQ(p.iteration, q.iteration);
    ASSERT_EQ(p.policy_version, q.policy_version);
    ASSERT_EQ(p.theta, q.theta);
    ASSERT_EQ(p.latent_z, q.latent_z);
    ASSERT_EQ(p.noise_e, q.noise_e);
    ASSERT_EQ(p.actions, q.actions);
    ASSERT_EQ(p.rewards, q.rewards);
    ASSERT_EQ(p.terminal_reward, q.terminal_reward);
    ASSERT_EQ(p.q_cmd_rad, q.q_cmd_rad);
    // Row 0 is what the bus read at the tick that starts the episode, before the plant reset to the
    // start state (ResetMode::kJumpToStart resets with that tick's command): the end of the hold
    // before it, whose length is the learner's timing, in one process as in many. Nothing is
    // learned from it (r_0 is observed at step 1). Every later row is the episode itself.
    ASSERT_EQ(p.q_meas_rad.rows(), q.q_meas_rad.rows());
    const Eigen::Index rows = p.q_meas_rad.rows();
    if (rows > 1) {
      ASSERT_EQ(p.q_meas_rad.bottomRows(rows - 1), q.q_meas_rad.bottomRows(rows - 1));
    }
    ASSERT_EQ(p.start_q_cmd_rad, q.start_q_cmd_rad);
    ASSERT_EQ(p.completed, q.completed);
    ASSERT_EQ(p.aborted, q.aborted);
    ASSERT_EQ(p.rejected, q.rejected);
    ASSERT_EQ(p.position_clamps, q.position_clamps);
    ASSERT_EQ(p.velocity_clamps, q.velocity_clamps);
    ASSERT_EQ(p.metrics, q.metrics);
  }
}

void expect_same_policies(const fs::path& a, const fs::path& b, int iterations) {
  EXPECT_EQ(read_whole_file(a / "policy.lsps"), read_whole_file(b / "policy.lsps"));
  for (int v = 0; v <= iterations; ++v) {
    char name[32];
    std::snprintf(name, sizeof name, "policy-%06d.lsps", v);
    EXPECT_EQ(read_whole_file(a / "policies" / name), read_whole_file(b / "policies" / name)) << name;
  }
  EXPECT_EQ(column(a / "curve.csv", 3), column(b / "curve.csv", 3));  // eval_return
  EXPECT_EQ(column(a / "curve.csv", 4), column(b / "curve.csv", 4));  // batch mean
}

// The pid of rank `rank` among the children of mpirun (OpenMPI starts local ranks as its children).
pid_t rank_pid(pid_t mpirun_pid, int rank) {
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string pid, comm, state;
    pid_t ppid = 0;
    if (!(stat >> pid >> comm >> state >> ppid) || ppid != mpirun_pid) continue;
    std::ifstream env(entry.path() / "environ");
    std::string var;
    while (std::getline(env, var, '\0'))
      if (var == "OMPI_COMM_WORLD_RANK=" + std::to_string(rank)) return static_cast<pid_t>(std::stol(name));
  }
  return 0;
}

// The pid of rank `rank` once `run`'s rollout log holds `bytes` (mid-run; at most 120 s).
pid_t rank_once_logged(pid_t mpirun_pid, int rank, const fs::path& run, std::uintmax_t bytes) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::error_code ec;
  while ((!fs::exists(run / "rollouts.lsrl") || fs::file_size(run / "rollouts.lsrl", ec) < bytes) &&
         std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  return rank_pid(mpirun_pid, rank);
}

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name)
      : dir(fs::temp_directory_path() / ("lsps_mpi_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
  }
};

}  // namespace

TEST(MpiRun, ThreeRanksGiveTheSingleProcessRunOnTheArm) {
  Scratch s("arm");
  ASSERT_EQ(wait_exit(spawn(one_process(arm_args(s.dir / "one", 12)), s.dir / "one.log")), 0) << text_of(s.dir / "one.log");
  ASSERT_EQ(wait_exit(spawn(mpirun(3, arm_args(s.dir / "three", 12)), s.dir / "three.log")), 0)
      << text_of(s.dir / "three.log");
  expect_same_policies(s.dir / "one", s.dir / "three", 12);
  expect_same_log(s.dir / "one" / "rollouts.lsrl", s.dir / "three" / "rollouts.lsrl");
  // The episodes ran on the workers, not on rank 0.
  const auto sum = nlohmann::json::parse(read_whole_file(s.dir / "three" / "summary.json"));
  EXPECT_EQ(sum["rt"]["episodes_completed"].get<std::uint64_t>(), scan_rollout_log(s.dir / "three" / "rollouts.lsrl").episodes.size());
  EXPECT_EQ(sum["rt"]["rt_heap_allocations"].get<std::uint64_t>(), 0u);
  EXPECT_NE(sum["rt"]["realtime"].get<std::string>().find("2 MPI worker"), std::string::npos);
}

TEST(MpiRun, TwoAndFourRanksGiveTheSameRunAsOne) {
  Scratch s("k");
  ASSERT_EQ(wait_exit(spawn(one_process(arm_args(s.dir / "one", 6)), s.dir / "one.log")), 0);
  for (int k : {2, 4}) {
    SCOPED_TRACE("K = " + std::to_string(k));
    const fs::path out = s.dir / ("k" + std::to_string(k));
    ASSERT_EQ(wait_exit(spawn(mpirun(k, arm_args(out, 6)), s.dir / "k.log")), 0) << text_of(s.dir / "k.log");
    expect_same_policies(s.dir / "one", out, 6);
    expect_same_log(s.dir / "one" / "rollouts.lsrl", out / "rollouts.lsrl");
  }
}

#ifdef LSPS_TEST_HAVE_NAO
TEST(MpiRun, ThreeRanksGiveTheSingleProcessRunOnTheSimbodyNao) {
  Scratch s("nao");
  const auto args = [&](const fs::path& out) {
    return std::vector<std::string>{"train", "--config", LSPS_SOURCE_DIR "/apps/configs/nao-stand.toml", "--set",
                                    "run.iterations=2", "--set", "nao.filmstrip=", "--quiet", "--out", out.string()};
  };
  ASSERT_EQ(wait_exit(spawn(one_process(args(s.dir / "one")), s.dir / "one.log")), 0) << text_of(s.dir / "one.log");
  ASSERT_EQ(wait_exit(spawn(mpirun(3, args(s.dir / "three")), s.dir / "three.log")), 0) << text_of(s.dir / "three.log");
  expect_same_policies(s.dir / "one", s.dir / "three", 2);
  expect_same_log(s.dir / "one" / "rollouts.lsrl", s.dir / "three" / "rollouts.lsrl");
}
#endif

TEST(MpiRun, AWorkerKilledMidRunEndsTheJobAndTheFolderResumesToTheUninterruptedRun) {
  Scratch s("kill");
  const int iterations = 150;
  ASSERT_EQ(wait_exit(spawn(one_process(arm_args(s.dir / "reference", iterations)), s.dir / "ref.log")), 0);
  const RolloutLogScan full = scan_rollout_log(s.dir / "reference" / "rollouts.lsrl");

  const fs::path victim = s.dir / "victim";
  const pid_t job = spawn(mpirun(3, arm_args(victim, iterations)), s.dir / "victim.log");
  // Kill worker rank 1 once a fifth of the run is logged.
  const pid_t worker = rank_once_logged(job, 1, victim, fs::file_size(s.dir / "reference" / "rollouts.lsrl") / 5);
  ASSERT_GT(worker, 0) << "no rank 1 among mpirun's children";
  ASSERT_EQ(::kill(worker, SIGKILL), 0);
  const auto t_kill = std::chrono::steady_clock::now();
  const int code = wait_exit(job, std::chrono::seconds(60));
  ASSERT_NE(code, -1000) << "the job hung after its worker died";
  EXPECT_NE(code, 0) << "mpirun reported success although a rank was killed";
  EXPECT_LT(std::chrono::steady_clock::now() - t_kill, std::chrono::seconds(30));
  const std::string said = text_of(s.dir / "victim.log");
  EXPECT_NE(said.find("rank 1"), std::string::npos) << said;  // mpirun names the rank that died

  const RolloutLogScan at_kill = scan_rollout_log(victim / "rollouts.lsrl");
  ASSERT_GT(at_kill.episodes.size(), 0u);
  ASSERT_LT(at_kill.episodes.size(), full.episodes.size()) << "the run finished before the kill";
  EXPECT_TRUE(at_kill.damaged.empty());  // at most a torn tail
  for (std::size_t i = 0; i < at_kill.episodes.size(); ++i)
    ASSERT_EQ(at_kill.episodes[i].theta, full.episodes[i].theta) << "logged episode " << i;

  // Resumed under mpirun: the uninterrupted run, byte for byte.
  ASSERT_EQ(wait_exit(spawn(mpirun(3, {"train", "--resume", victim.string(), "--quiet"}), s.dir / "resume.log")), 0)
      << text_of(s.dir / "resume.log");
  expect_same_policies(s.dir / "reference", victim, iterations);
  expect_same_log(s.dir / "reference" / "rollouts.lsrl", victim / "rollouts.lsrl");
  const auto sum = nlohmann::json::parse(read_whole_file(victim / "summary.json"));
  EXPECT_TRUE(sum["finished"].get<bool>());
  EXPECT_GE(sum["sessions"].get<int>(), 2);
}

TEST(MpiRun, AHungWorkersEpisodesGoToTheOthersAndTheRunIsTheSame) {
  Scratch s("hung");
  const int iterations = 150;
  ASSERT_EQ(wait_exit(spawn(one_process(arm_args(s.dir / "reference", iterations)), s.dir / "ref.log")), 0);
  const fs::path run = s.dir / "hung";
  std::vector<std::string> args = arm_args(run, iterations);
  args.insert(args.end(), {"--set", "rt.worker_silence_s=2"});
  const pid_t job = spawn(mpirun(3, args), s.dir / "hung.log");
  // Freeze worker rank 1 (SIGSTOP: a hung process, a frozen host) once a fifth of the run is logged.
  const pid_t worker = rank_once_logged(job, 1, run, fs::file_size(s.dir / "reference" / "rollouts.lsrl") / 5);
  ASSERT_GT(worker, 0) << "no rank 1 among mpirun's children";
  ASSERT_EQ(::kill(worker, SIGSTOP), 0);
  const int code = wait_exit(job, std::chrono::seconds(120));
  ::kill(worker, SIGKILL);  // if mpirun left it behind
  // If it hangs, say where: a summary.json that says finished means rank 0 was done and mpirun
  // did not end the job; none means rank 0 itself waited.
  ASSERT_NE(code, -1000) << "the job hung with a hung worker; summary.json: "
                         << (fs::exists(run / "summary.json") ? read_whole_file(run / "summary.json") : "none")
                         << "\nevents.log:\n" << (fs::exists(run / "events.log") ? read_whole_file(run / "events.log") : "none")
                         << "\nmpirun said:\n" << text_of(s.dir / "hung.log");
  // The run went on with rank 2 and finished: the same run as in one process. (mpirun itself calls
  // the job's end abnormal: rank 0 leaves without MPI_Finalize, which would wait for rank 1.)
  const std::string said = text_of(s.dir / "hung.log");
  EXPECT_NE(said.find("run folder: " + run.string()), std::string::npos) << said;
  EXPECT_NE(read_whole_file(run / "events.log").find("worker rank 1 sent nothing for"), std::string::npos);
  const auto sum = nlohmann::json::parse(read_whole_file(run / "summary.json"));
  EXPECT_TRUE(sum["finished"].get<bool>());
  expect_same_policies(s.dir / "reference", run, iterations);
  expect_same_log(s.dir / "reference" / "rollouts.lsrl", run / "rollouts.lsrl");
}

TEST(MpiRun, ARunThatCannotStartEndsEveryRankWithTheError) {
  Scratch s("refuse");
  ASSERT_EQ(wait_exit(spawn(one_process(arm_args(s.dir / "taken", 2)), s.dir / "one.log")), 0);
  // The folder holds a run: rank 0 refuses before any backend starts, and the workers leave.
  const int code = wait_exit(spawn(mpirun(3, arm_args(s.dir / "taken", 2)), s.dir / "taken.log"), std::chrono::seconds(60));
  ASSERT_NE(code, -1000) << "the job hung";
  EXPECT_EQ(code, 2);
  EXPECT_NE(text_of(s.dir / "taken.log").find("already holds a run"), std::string::npos) << text_of(s.dir / "taken.log");
  // A bad setting, the same.
  std::vector<std::string> bad = arm_args(s.dir / "bad", 2);
  bad.insert(bad.end(), {"--set", "policy.latent=-4"});
  const int bad_code = wait_exit(spawn(mpirun(3, bad), s.dir / "bad.log"), std::chrono::seconds(60));
  ASSERT_NE(bad_code, -1000) << "the job hung";
  EXPECT_EQ(bad_code, 2) << text_of(s.dir / "bad.log");
}

#ifdef LSPS_INBOX_STALL
namespace {

// mpirun -n 2 of the Inbox program (tests/apps/mpi_inbox_stall.cpp) with shared memory only and no
// single-copy transfer, so that a large message moves as fragments the sender has to push (with
// single copy, rank 0 could read the whole message out of a stopped sender's memory by itself).
std::vector<std::string> inbox_job(const char* mode) {
  return {LSPS_MPIEXEC, "-n", "2", "--oversubscribe", "--mca", "btl_vader_single_copy_mechanism", "none",
          LSPS_INBOX_STALL, mode};
}

// Rank 1's pid, as it printed it, once it has (0 if it did not within `timeout`).
pid_t rank1_pid(const fs::path& log, std::chrono::seconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < give_up) {
    const std::string t = text_of(log);
    const std::size_t at = t.find("rank 1 pid ");
    if (at != std::string::npos && t.find('\n', at) != std::string::npos) return std::stoi(t.substr(at + 11));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return 0;
}

}  // namespace

TEST(MpiInbox, TakesInALargeMessageWholeWhenTheSenderGoesOn) {
  Scratch s("inbox-deliver");
  const fs::path log = s.dir / "deliver.log";
  ASSERT_EQ(wait_exit(spawn(inbox_job("deliver"), log), std::chrono::seconds(120)), 0) << text_of(log);
  EXPECT_NE(text_of(log).find("delivered 8388608"), std::string::npos) << text_of(log);
}

TEST(MpiInbox, GivesUpOnASenderFrozenInTheMiddleOfAMessageInsteadOfWaitingForEver) {
  // The fault a blocking MPI_Recv hangs on: the match arrives, the rest never does. Rank 0 must
  // report the stall once its bound (2 s) has passed; its own give-up (60 s) would say otherwise.
  Scratch s("inbox-freeze");
  const fs::path log = s.dir / "freeze.log";
  const pid_t job = spawn(inbox_job("freeze"), log);
  const pid_t sender = rank1_pid(log, std::chrono::seconds(60));
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  // Until rank 0 has said how it ended (each of its lines starts with one of these words).
  const auto ended = [&] {
    const std::string t = text_of(log);
    return t.find("stalled after") != std::string::npos || t.find("delivered") != std::string::npos ||
           t.find("neither") != std::string::npos;
  };
  while (!ended() && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (sender > 0) ::kill(sender, SIGKILL);  // stopped: mpirun's SIGTERM would wait for a SIGCONT
  wait_exit(job, std::chrono::seconds(60));  // mpirun calls the job aborted: rank 0 left without MPI_Finalize
  ASSERT_GT(sender, 0) << text_of(log);
  const std::string said = text_of(log);
  EXPECT_NE(said.find("stalled after"), std::string::npos) << said;
  EXPECT_NE(said.find("(from 1, tag 3)"), std::string::npos) << said;
  EXPECT_EQ(said.find("delivered"), std::string::npos) << said;
}
#endif
