#include "lsps/learner/store/crash_point.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <string>

namespace lsps::learner::store {
namespace {

struct CrashTarget {
  std::string point;
  long passage = 0;  // 0: no target
};

const CrashTarget& target() {
  static const CrashTarget t = [] {
    CrashTarget c;
    const char* v = std::getenv("LSPS_CRASH_AT");
    if (v == nullptr) return c;
    const char* colon = std::strchr(v, ':');
    if (colon == nullptr) return c;
    c.point.assign(v, static_cast<std::size_t>(colon - v));
    c.passage = std::strtol(colon + 1, nullptr, 10);
    return c;
  }();
  return t;
}

std::atomic<long> g_passages{0};

}  // namespace

void crash_point(const char* point) noexcept {
  const CrashTarget& t = target();
  if (t.passage <= 0 || t.point != point) return;
  if (g_passages.fetch_add(1, std::memory_order_relaxed) + 1 == t.passage) ::kill(::getpid(), SIGKILL);
}

}  // namespace lsps::learner::store
