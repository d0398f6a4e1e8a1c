// The terminal progress line: iteration, reward of the mean policy, best so far, rollout rate.
// On a terminal it rewrites one line; into a pipe or file it prints one line per iteration.
#pragma once

#include <cstdio>
#include <string>

#include "lsps/learner/learning_session.hpp"

namespace lsps::run {

class ProgressLine {
 public:
  explicit ProgressLine(std::FILE* out, bool quiet = false);
  // Formats the line (also for tests).
  static std::string format(const learner::IterationPoint& p, int iterations, double rollouts_per_s);
  void update(const learner::IterationPoint& p, int iterations, double rollouts_per_s);
  void message(const std::string& text);  // a line of its own (warnings, rejections)
  void finish();

 private:
  std::FILE* out_;
  bool tty_;
  bool quiet_;
  bool open_line_ = false;
};

}  // namespace lsps::run
