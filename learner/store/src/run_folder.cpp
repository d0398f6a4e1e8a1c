#include "lsps/learner/store/run_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstring>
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

DiskReserve::DiskReserve(const std::filesystem::path& dir, std::uint64_t bytes) : path_(dir / kReserveFile) {
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + path_.string() + ": " + std::strerror(errno));
  const int err = ::posix_fallocate(fd, 0, static_cast<off_t>(bytes));  // returns the error
  ::close(fd);
  if (err != 0) {
    ::unlink(path_.c_str());
    throw std::runtime_error("cannot set aside " + std::to_string(bytes >> 10) + " KiB for the run folder (" +
                             path_.string() + "): " + std::strerror(err));
  }
  held_ = true;
}

DiskReserve::~DiskReserve() { release(); }

bool DiskReserve::release() noexcept {
  if (!held_) return false;
  held_ = false;
  ::unlink(path_.c_str());
  return true;
}

EventLog::EventLog(const std::filesystem::path& path)
    : fd_(::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644)) {}

EventLog::~EventLog() {
  if (fd_ >= 0) ::close(fd_);
}

bool EventLog::line(const std::string& text) noexcept {
  if (fd_ < 0) return false;
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &utc);
  try {
    const std::string whole = std::string(stamp) + "Z " + text + '\n';
    const ssize_t n = ::write(fd_, whole.data(), whole.size());
    if (n == static_cast<ssize_t>(whole.size())) return true;
    // A short write leaves a line without its end: cut it off again.
    if (n > 0) {
      const off_t end = ::lseek(fd_, 0, SEEK_END);
      if (end >= n) (void)::ftruncate(fd_, end - n);
    }
    return false;
  } catch (...) {  // std::bad_alloc building the line
    return false;
  }
}

}  // namespace lsps::learner::store
