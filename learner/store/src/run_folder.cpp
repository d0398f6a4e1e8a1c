#include "lsps/learner/store/run_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <ctime>

namespace lsps::learner::store {

std::filesystem::path policy_path(const std::filesystem::path& dir, std::uint64_t version) {
  char name[64];
  std::snprintf(name, sizeof name, "policy-%06" PRIu64 ".lsps", version);
  return dir / kPolicyDir / name;
}

FolderLock::FolderLock(const std::filesystem::path& dir) {
  const std::filesystem::path p = dir / kLockFile;
  fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw FolderBusy("cannot create " + p.string());
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw FolderBusy("another lsps is running in " + dir.string());
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

EventLog::EventLog(const std::filesystem::path& path) : out_(path, std::ios::app) {}

void EventLog::line(const std::string& text) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &utc);
  out_ << stamp << "Z " << text << '\n';
  out_.flush();
}

}  // namespace lsps::learner::store
