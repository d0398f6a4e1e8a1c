// The run folder's names and its two small companions: the advisory lock (one writer per folder)
// and the event log (rejections, failed updates, resumes: text, append-only). The file formats
// are in learner/store/README.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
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

// events.log: one UTC-stamped line per event, flushed at once.
class EventLog {
 public:
  explicit EventLog(const std::filesystem::path& path);
  void line(const std::string& text);
  bool ok() const { return static_cast<bool>(out_); }

 private:
  std::ofstream out_;
};

}  // namespace lsps::learner::store
