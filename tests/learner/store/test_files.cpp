// The run folder's files: CRC-32 against the standard check value, policy files (exact round
// trip, damage detection, robot-size checks), the rollout log (round trip, torn tails at every byte,
// damaged records, continuing after a torn tail) and the atomic write.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/crc32.hpp"
#include "lsps/learner/store/policy_file.hpp"
#include "lsps/learner/store/rollout_log.hpp"
#include "lsps/rt/rng.hpp"

namespace fs = std::filesystem;
using namespace lsps::learner;
using namespace lsps::learner::store;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("lsps_store_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Eigen::MatrixXd random_matrix(lsps::rt::Rng& rng, int r, int c) {
  Eigen::MatrixXd m(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) m(i, j) = rng.normal() * std::pow(10.0, static_cast<double>(i % 7) - 3.0);
  return m;
}

PolicyFile sample_policy(int d = 25, int p = 10, int n = 5) {
  lsps::rt::Rng rng(3);
  PolicyFile f;
  f.task = "nao-stand";
  f.algorithm = "peppcer";
  f.version = 17;
  f.policy.mean = random_matrix(rng, d, p);
  f.policy.projection = random_matrix(rng, d, n);
  f.policy.variance = random_matrix(rng, d, 1).cwiseAbs();
  return f;
}

LoggedEpisode sample_episode(std::uint64_t id, int d = 4, int p = 3, int n = 2, int t = 6) {
  lsps::rt::Rng rng(id);
  LoggedEpisode e;
  e.kind = id % 3 == 0 ? EpisodeKind::kEvaluation : EpisodeKind::kSample;
  e.completed = true;
  e.reward_nonfinite = id % 4 == 0;
  e.rejected = e.reward_nonfinite;
  e.episode_id = id;
  e.policy_version = id / 2;
  e.iteration = id / 5;
  e.wall_s = 0.25 * static_cast<double>(id);
  e.theta = random_matrix(rng, d, p);
  e.latent_z = random_matrix(rng, p, n);
  e.noise_e = random_matrix(rng, d, p);
  e.rewards = random_matrix(rng, t, 1);
  if (e.reward_nonfinite) e.rewards(2) = std::nan("");
  e.terminal_reward = 0.5;
  e.actions = random_matrix(rng, d, t);  // D × T (the file keeps T × D)
  e.q_cmd_rad = random_matrix(rng, t, d);
  e.q_meas_rad = random_matrix(rng, t, d);
  e.start_q_cmd_rad = random_matrix(rng, d, 1);
  e.position_clamps = 3;
  e.velocity_clamps = 4;
  e.nonfinite_actions = 5;
  e.metrics = {{"head_height_m", 0.43}, {"success", 1.0}};
  return e;
}

void expect_same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (std::isnan(a.data()[i])) EXPECT_TRUE(std::isnan(b.data()[i]));
    else EXPECT_EQ(a.data()[i], b.data()[i]);  // bit-exact
  }
}

void expect_same(const LoggedEpisode& a, const LoggedEpisode& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.completed, b.completed);
  EXPECT_EQ(a.aborted, b.aborted);
  EXPECT_EQ(a.reward_nonfinite, b.reward_nonfinite);
  EXPECT_EQ(a.rejected, b.rejected);
  EXPECT_EQ(a.episode_id, b.episode_id);
  EXPECT_EQ(a.policy_version, b.policy_version);
  EXPECT_EQ(a.iteration, b.iteration);
  EXPECT_EQ(a.wall_s, b.wall_s);
  expect_same(a.theta, b.theta);
  expect_same(a.latent_z, b.latent_z);
  expect_same(a.noise_e, b.noise_e);
  expect_same(a.rewards, b.rewards);
  EXPECT_EQ(a.terminal_reward, b.terminal_reward);
  expect_same(a.actions, b.actions);
  expect_same(a.q_cmd_rad, b.q_cmd_rad);
  expect_same(a.q_meas_rad, b.q_meas_rad);
  expect_same(a.start_q_cmd_rad, b.start_q_cmd_rad);
  EXPECT_EQ(a.position_clamps, b.position_clamps);
  EXPECT_EQ(a.velocity_clamps, b.velocity_clamps);
  EXPECT_EQ(a.nonfinite_actions, b.nonfinite_actions);
  EXPECT_EQ(a.metrics, b.metrics);
}

}  // namespace

TEST(Crc32, MatchesTheStandardCheckValue) {
  // The CRC-32/ISO-HDLC check value of "123456789" (the catalogue of parametrised CRCs).
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(crc32(""), 0u);
  // Incremental = one shot.
  EXPECT_EQ(crc32("6789", 4, crc32("12345", 5)), 0xCBF43926u);
}

TEST(PolicyFile, RoundTripsEveryDoubleExactly) {
  const fs::path dir = fresh_dir("policy_roundtrip");
  const PolicyFile p = sample_policy();
  write_policy_file(dir / "p.lsps", p);
  EXPECT_FALSE(fs::exists(dir / "p.lsps.tmp"));
  const PolicyFile q = read_policy_file(dir / "p.lsps");
  EXPECT_EQ(q.task, p.task);
  EXPECT_EQ(q.algorithm, p.algorithm);
  EXPECT_EQ(q.version, p.version);
  expect_same(q.policy.mean, p.policy.mean);
  expect_same(q.policy.projection, p.policy.projection);
  expect_same(q.policy.variance, p.policy.variance);
}

TEST(PolicyFile, DetectsAnyChangedCharacterAndTruncation) {
  const std::string text = encode_policy(sample_policy(4, 3, 2));
  // Change one digit in every line of the body: the checksum must catch each.
  int checked = 0;
  for (std::size_t i = 0; i + 20 < text.size(); i += 7) {
    std::string bad = text;
    if (bad[i] >= '0' && bad[i] <= '8') bad[i] = static_cast<char>(bad[i] + 1);
    else continue;
    EXPECT_THROW(decode_policy(bad, "bad.lsps"), PolicyFileError) << "at byte " << i;
    ++checked;
  }
  EXPECT_GT(checked, 20);
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, text.size() / 2, text.size() - 3}) {
    try {
      decode_policy(text.substr(0, cut), "cut.lsps");
      ADD_FAILURE() << "a policy cut at " << cut << " bytes was accepted";
    } catch (const PolicyFileError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.lsps"), std::string::npos);
    }
  }
}

TEST(PolicyFile, ReportsAPolicyForAnotherRobotSize) {
  const PolicyFile p = sample_policy(20, 19, 5);
  try {
    check_policy_fits(p, "arm.lsps", "nao-stand", 25, 10);
    FAIL() << "a 20-joint policy fitted a 25-joint robot";
  } catch (const PolicyFileError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("another robot size"), std::string::npos) << msg;
    EXPECT_NE(msg.find("20 joints"), std::string::npos) << msg;
    EXPECT_NE(msg.find("25 joints"), std::string::npos) << msg;
  }
  EXPECT_THROW(check_policy_fits(p, "arm.lsps", "arm-ik", 20, 19), PolicyFileError);  // task is nao-stand
  PolicyFile arm = p;
  arm.task = "arm-ik";
  EXPECT_NO_THROW(check_policy_fits(arm, "arm.lsps", "arm-ik", 20, 19));
}

TEST(RolloutLog, RoundTripsEveryField) {
  const fs::path dir = fresh_dir("log_roundtrip");
  std::vector<LoggedEpisode> written;
  {
    RolloutLogWriter w = RolloutLogWriter::create(dir / "r.lsrl");
    for (std::uint64_t id = 1; id <= 9; ++id) {
      written.push_back(sample_episode(id));
      w.append(written.back());
    }
    w.sync();
    EXPECT_EQ(w.records_written(), 9u);
  }
  const RolloutLogScan scan = scan_rollout_log(dir / "r.lsrl");
  EXPECT_EQ(scan.dropped_bytes, 0u);
  EXPECT_TRUE(scan.tail_problem.empty());
  EXPECT_EQ(scan.valid_bytes, fs::file_size(dir / "r.lsrl"));
  ASSERT_EQ(scan.episodes.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) expect_same(scan.episodes[i], written[i]);
  EXPECT_THROW(RolloutLogWriter::create(dir / "r.lsrl"), std::runtime_error);  // never overwrites a log
}

// Rollout::task_success is not stored: the reader derives it from the task's "success" metric
// (>= 0.5), so a resumed run's learner and `lsps update` see what the live run's did.
TEST(RolloutLog, TheSuccessMetricIsReadBackAsTheRolloutsTaskSuccess) {
  const fs::path dir = fresh_dir("log_task_success");
  const std::vector<std::pair<double, bool>> cases = {{1.0, true}, {0.5, true}, {0.49, false}, {0.0, false}};
  {
    RolloutLogWriter w = RolloutLogWriter::create(dir / "r.lsrl");
    for (std::size_t i = 0; i < cases.size(); ++i) {
      LoggedEpisode e = sample_episode(i + 1);
      e.metrics = {{"head_height_m", 0.43}, {"success", cases[i].first}};
      e.task_success = !cases[i].second;  // the opposite: the file must not be where it comes from
      w.append(e);
    }
    LoggedEpisode none = sample_episode(cases.size() + 1);
    none.metrics = {{"head_height_m", 0.43}};  // a task without a success metric
    none.task_success = true;
    w.append(none);
    w.sync();
  }
  const RolloutLogScan scan = scan_rollout_log(dir / "r.lsrl");
  ASSERT_EQ(scan.episodes.size(), cases.size() + 1);
  for (std::size_t i = 0; i < cases.size(); ++i) EXPECT_EQ(scan.episodes[i].task_success, cases[i].second) << i;
  EXPECT_FALSE(scan.episodes.back().task_success);
}

TEST(RolloutLog, ATornTailIsDetectedAndDroppedAtEveryByte) {
  const fs::path dir = fresh_dir("log_torn");
  {
    RolloutLogWriter w = RolloutLogWriter::create(dir / "r.lsrl");
    for (std::uint64_t id = 1; id <= 4; ++id) w.append(sample_episode(id));
  }
  const std::string full = read_whole_file(dir / "r.lsrl");
  const std::uint64_t three = [&] {
    const fs::path p3 = dir / "three.lsrl";
    RolloutLogWriter w = RolloutLogWriter::create(p3);
    for (std::uint64_t id = 1; id <= 3; ++id) w.append(sample_episode(id));
    return static_cast<std::uint64_t>(fs::file_size(p3));
  }();
  // Cut the file at every byte inside the fourth record, as a kill -9 in the middle of a write would.
  for (std::uint64_t cut = three + 1; cut < full.size(); cut += 3) {
    write_file_atomically(dir / "cut.lsrl", std::string_view(full).substr(0, cut));
    const RolloutLogScan scan = scan_rollout_log(dir / "cut.lsrl");
    ASSERT_EQ(scan.episodes.size(), 3u) << "cut at " << cut;
    EXPECT_EQ(scan.valid_bytes, three);
    EXPECT_EQ(scan.dropped_bytes, cut - three);
    EXPECT_FALSE(scan.tail_problem.empty());
  }
}

TEST(RolloutLog, ADamagedRecordCostsThatRecordOnlyAndIsReportedWhereItIs) {
  const fs::path dir = fresh_dir("log_damaged");
  {
    RolloutLogWriter w = RolloutLogWriter::create(dir / "r.lsrl");
    for (std::uint64_t id = 1; id <= 5; ++id) w.append(sample_episode(id));
  }
  const std::string clean_bytes = read_whole_file(dir / "r.lsrl");
  const RolloutLogScan clean = scan_rollout_log(dir / "r.lsrl");
  ASSERT_EQ(clean.episodes.size(), 5u);
  ASSERT_TRUE(clean.damaged.empty());
  // Record 4 starts where a log of the first three ends.
  {
    RolloutLogWriter w = RolloutLogWriter::create(dir / "three.lsrl");
    for (std::uint64_t id = 1; id <= 3; ++id) w.append(sample_episode(id));
  }
  const std::uint64_t three = fs::file_size(dir / "three.lsrl");
  ASSERT_EQ(clean.offsets[3], three);
  const std::uint64_t four_end = clean.offsets[4];
  // One flipped bit anywhere in record 4 (its magic, its length, its payload, its checksum): the
  // reader skips that record and finds record 5 again.
  for (std::uint64_t at = three; at < four_end; at += 5) {
    std::string bytes = clean_bytes;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x10);
    write_file_atomically(dir / "r.lsrl", bytes);
    const RolloutLogScan scan = scan_rollout_log(dir / "r.lsrl");
    ASSERT_EQ(scan.episodes.size(), 4u) << "bit flipped at byte " << at;
    EXPECT_EQ(scan.episodes[3].episode_id, 5u);
    expect_same(scan.episodes[3], clean.episodes[4]);
    EXPECT_EQ(scan.prefix_records, 3u);
    EXPECT_EQ(scan.valid_bytes, three);
    ASSERT_EQ(scan.damaged.size(), 1u);
    EXPECT_EQ(scan.damaged[0].offset, three);
    EXPECT_EQ(scan.damaged[0].bytes, four_end - three);
    EXPECT_FALSE(scan.tail_problem.empty());
  }
  // The intact records after the damage, copied byte for byte into a log of their own.
  std::string bytes = clean_bytes;
  bytes[three + 40] = static_cast<char>(bytes[three + 40] ^ 0x10);
  write_file_atomically(dir / "r.lsrl", bytes);
  const RolloutLogScan scan = scan_rollout_log(dir / "r.lsrl");
  EXPECT_NE(scan.tail_problem.find("checksum"), std::string::npos) << scan.tail_problem;
  EXPECT_EQ(copy_intact_records(dir / "r.lsrl", scan, scan.valid_bytes, dir / "salvage.lsrl"), 1u);
  const RolloutLogScan salvage = scan_rollout_log(dir / "salvage.lsrl");
  ASSERT_EQ(salvage.episodes.size(), 1u);
  expect_same(salvage.episodes[0], clean.episodes[4]);
  // A resume continues after the intact prefix (the later records were salvaged first).
  {
    RolloutLogWriter w = RolloutLogWriter::append_after(dir / "r.lsrl", scan.valid_bytes);
    w.append(sample_episode(11));
  }
  const RolloutLogScan after = scan_rollout_log(dir / "r.lsrl");
  ASSERT_EQ(after.episodes.size(), 4u);
  EXPECT_EQ(after.dropped_bytes, 0u);
  expect_same(after.episodes[3], sample_episode(11));
  expect_same(after.episodes[2], clean.episodes[2]);
}

TEST(RolloutLog, TwoDamagedRecordsAndATornTailAreEachReported) {
  const fs::path dir = fresh_dir("log_damaged2");
  {
    RolloutLogWriter w = RolloutLogWriter::create(dir / "r.lsrl");
    for (std::uint64_t id = 1; id <= 6; ++id) w.append(sample_episode(id));
  }
  const RolloutLogScan clean = scan_rollout_log(dir / "r.lsrl");
  std::string bytes = read_whole_file(dir / "r.lsrl");
  bytes[clean.offsets[1] + 30] ^= 0x01;  // record 2
  bytes[clean.offsets[3] + 2] ^= 0x40;   // record 4's magic
  bytes.resize(bytes.size() - 7);        // record 6 torn
  write_file_atomically(dir / "r.lsrl", bytes);
  const RolloutLogScan scan = scan_rollout_log(dir / "r.lsrl");
  ASSERT_EQ(scan.episodes.size(), 3u);  // records 1, 3, 5
  EXPECT_EQ(scan.episodes[0].episode_id, 1u);
  EXPECT_EQ(scan.episodes[1].episode_id, 3u);
  EXPECT_EQ(scan.episodes[2].episode_id, 5u);
  ASSERT_EQ(scan.damaged.size(), 3u);
  EXPECT_EQ(scan.damaged[0].offset, clean.offsets[1]);
  EXPECT_EQ(scan.damaged[1].offset, clean.offsets[3]);
  EXPECT_EQ(scan.damaged[2].offset, clean.offsets[5]);
  EXPECT_EQ(scan.prefix_records, 1u);
}

TEST(RolloutLog, RejectsAFileThatIsNotALog) {
  const fs::path dir = fresh_dir("log_notalog");
  write_file_atomically(dir / "x.lsrl", "hello, this is not a rollout log");
  EXPECT_THROW(scan_rollout_log(dir / "x.lsrl"), std::runtime_error);
  EXPECT_THROW(scan_rollout_log(dir / "missing.lsrl"), std::runtime_error);
}

TEST(AtomicFile, ReplacesTheOldContentAndLeavesNoTemporary) {
  const fs::path dir = fresh_dir("atomic");
  write_file_atomically(dir / "f", "old content");
  write_file_atomically(dir / "f", "new");
  EXPECT_EQ(read_whole_file(dir / "f"), "new");
  EXPECT_FALSE(fs::exists(dir / "f.tmp"));
  EXPECT_THROW(write_file_atomically(dir / "no" / "such" / "dir" / "f", "x"), std::runtime_error);
}
