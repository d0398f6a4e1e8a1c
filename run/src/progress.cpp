#include "lsps/run/progress.hpp"

#include <unistd.h>

#include <cmath>

namespace lsps::run {

ProgressLine::ProgressLine(std::FILE* out, bool quiet)
    : out_(out), tty_(::isatty(::fileno(out)) == 1), quiet_(quiet) {}

std::string ProgressLine::format(const learner::IterationPoint& p, int iterations, double rollouts_per_s) {
  char buf[256];
  const double shown = std::isfinite(p.eval_return) ? p.eval_return : p.batch_mean_return;
  std::snprintf(buf, sizeof buf, "iteration %4d/%d  rollouts %6d  reward %-11.5g best %-11.5g %7.1f rollouts/s",
                p.iteration, iterations, p.rollouts, shown, p.best_return, rollouts_per_s);
  return buf;
}

void ProgressLine::update(const learner::IterationPoint& p, int iterations, double rollouts_per_s) {
  if (quiet_) return;
  const std::string line = format(p, iterations, rollouts_per_s);
  if (tty_) {
    std::fprintf(out_, "\r%s\033[K", line.c_str());
    open_line_ = true;
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
}

void ProgressLine::message(const std::string& text) {
  if (open_line_) std::fputc('\n', out_);
  open_line_ = false;
  std::fprintf(out_, "%s\n", text.c_str());
  std::fflush(out_);
}

void ProgressLine::finish() {
  if (open_line_) std::fputc('\n', out_);
  open_line_ = false;
  std::fflush(out_);
}

}  // namespace lsps::run
