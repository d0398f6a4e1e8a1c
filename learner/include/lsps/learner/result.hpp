// The outcome of a learner call. The learner is not real-time, so it may carry a message; an update
// that fails leaves every parameter exactly as it was (callers can keep running the old policy).
#pragma once

#include <string>
#include <utility>

namespace lsps::learner {

struct Result {
  bool ok = true;
  std::string error;  // empty when ok
  int rejected_rollouts = 0;  // aborted rollouts dropped from an otherwise valid batch

  static Result success() { return {}; }
  static Result failure(std::string message) {
    Result r;
    r.ok = false;
    r.error = std::move(message);
    return r;
  }
  explicit operator bool() const { return ok; }
};

}  // namespace lsps::learner
