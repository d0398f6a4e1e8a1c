// Errors of a run, by kind, so a command line can map them onto exit codes (apps/: 2, 3, 4).
#pragma once

#include <stdexcept>
#include <string>

namespace lsps::run {

enum class ErrorKind {
  kSettings,  // bad options, a policy or log file for another run, a broken file (exit 2)
  kBackend,   // the bus is silent at start, the plant or the executor cannot start (exit 3)
  kRun,       // the run failed or was stopped after it started (I/O, faults, every update failed) (exit 4)
};

struct RunError : std::runtime_error {
  RunError(ErrorKind k, const std::string& what) : std::runtime_error(what), kind(k) {}
  ErrorKind kind;
};

}  // namespace lsps::run
