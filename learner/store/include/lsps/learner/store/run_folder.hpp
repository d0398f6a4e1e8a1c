// The run folder's names and its two small companions: the advisory lock (one writer per folder)
// and the event log (rejections, failed updates, resumes: text, append-only). The file formats
// are in learner/store/README.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace lsps::learner::store {

inline constexpr const char* kSettingsFile = "settings.toml";
inline constexpr const char* kRolloutLogFile = "rollouts.lsrl";
inline constexpr const char* kPolicyDir = "policies";
inline constexpr const char* kLatestPolicyFile = "policy.lsps";
inline constexpr const char* kEventsFile = "events.log";
inline constexpr const char* kCurveCsvFile = "curve.csv";
inline constexpr const char* kCurvePngFile = "curve.png";
inline constexpr const char* kLockFile = ".lock";
inline constexpr const char* kReserveFile = ".reserve";

// policies/policy-NNNNNN.lsps of `version`.
std::filesystem::path policy_path(const std::filesystem::path& dir, std::uint64_t version);

// A folder some other lsps holds (the lock is taken), or that cannot be locked.
struct FolderBusy : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One writer per run folder at a time: an flock on DIR/.lock held for the object's life (released
// by the kernel when the process dies, so a kill -9 never leaves a stale lock).
class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& dir);  // throws FolderBusy
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// DIR/.reserve: disk space set aside while a session runs (posix_fallocate), so that a disk that
// fills up mid-run can still take the lines that report it: when a write fails, the run gives the
// reserve back and writes the event line, the curve and the summary with the true counts. Removed
// when the object goes; a kill -9 leaves it, and the next session takes it over.
class DiskReserve {
 public:
  static constexpr std::uint64_t kDefaultBytes = 1u << 20;
  // Throws std::runtime_error when the disk cannot hold `bytes` more (the session must not start).
  explicit DiskReserve(const std::filesystem::path& dir, std::uint64_t bytes = kDefaultBytes);
  ~DiskReserve();
  DiskReserve(const DiskReserve&) = delete;
  DiskReserve& operator=(const DiskReserve&) = delete;

  // Frees the space; true when it was still held.
  bool release() noexcept;
  bool held() const noexcept { return held_; }

 private:
  std::filesystem::path path_;
  bool held_ = false;
};

// events.log: one UTC-stamped line per event, each one write(2) to an O_APPEND file (a kill -9
// never leaves half a line from us). A line that cannot be written is reported, never thrown: the
// event log is how a failure is told, so it must not become one.
class EventLog {
 public:
  explicit EventLog(const std::filesystem::path& path);
  ~EventLog();
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  // False when the line could not be written (disk full, no file).
  bool line(const std::string& text) noexcept;
  bool ok() const noexcept { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace lsps::learner::store
