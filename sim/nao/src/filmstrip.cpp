// write_filmstrip: runs the episode, keeps the States at the key-frame times, hands them to a
// renderer (filmstrip_headless.cpp, filmstrip_visualizer.cpp).
#include "lsps/sim/filmstrip.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <map>
#include <thread>

#include "filmstrip_render.hpp"

namespace lsps::sim {

namespace detail {

std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Each tool (gnuplot, ImageMagick) gets 60 s, then SIGKILL: a tool that hangs on a busy machine
// ends as a failed command, never as a hung run. `exec` makes the shell become the tool (every
// command here is one tool with redirections), and the tool stays in our process group, so the
// visualizer's watchdog (filmstrip_visualizer.cpp) takes it down with the rest.
bool run_shell(const std::string& command) {
  constexpr auto kToolTimeout = std::chrono::seconds(60);
  const std::string line = "exec " + command;
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + kToolTimeout;
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) return WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (done < 0 && errno != EINTR) return false;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace detail

namespace {

// Key frame index k ∈ [0, steps]: k = 0 is StandInit (before the first step), k ≥ 1 the State
// after step k − 1, i.e. at time k·period.
std::vector<int> key_indices(const FilmstripOptions& o, int steps, double period_s) {
  std::vector<int> keys;
  if (!o.times_s.empty()) {
    for (double t : o.times_s) {
      const double k = std::round(t / period_s);
      keys.push_back(static_cast<int>(std::clamp(k, 0.0, static_cast<double>(steps))));
    }
  } else if (o.frames == 1) {
    keys.push_back(steps);
  } else {
    for (int f = 0; f < o.frames; ++f) keys.push_back(f * steps / (o.frames - 1));
  }
  return keys;
}

// `steps`: the plant periods the episode runs (a Θ episode: its actions and then its hold).
FilmstripResult render(OneLegStandRunner& runner, const FilmstripOptions& o, int steps,
                       const std::function<OneLegStandResult()>& run_episode) {
  FilmstripResult result;
  if (o.output_png.empty() || (o.times_s.empty() && o.frames < 1)) {
    result.message = "filmstrip: need an output file and at least one frame";
    return result;
  }
  if (o.frame_width_px < 32 || o.frame_height_px < 32) {
    result.message = "filmstrip: frames must be at least 32 x 32 px";
    return result;
  }
  for (double t : o.times_s) {
    if (!std::isfinite(t)) {
      result.message = "filmstrip: key-frame times must be finite";
      return result;
    }
  }
  const double period_s = runner.plant().config().control_period_s;
  const std::vector<int> wanted = key_indices(o, steps, period_s);

  detail::NaoSystem& sys = runner.plant().system_internals();
  std::map<int, SimTK::State> states;  // by key index
  runner.set_observer([&](int t, const NaoPlant&) {
    if (std::find(wanted.begin(), wanted.end(), t + 1) != wanted.end()) states[t + 1] = sys.state;
  });
  try {
    result.episode = run_episode();
  } catch (const std::exception& e) {
    runner.set_observer(nullptr);
    result.message = std::string("filmstrip: episode failed: ") + e.what();
    return result;
  }
  runner.set_observer(nullptr);
  states[0] = sys.standinit_state;

  std::vector<detail::KeyFrame> keys;
  for (int k : wanted) {
    keys.push_back({k * period_s, states.at(k)});
    result.frame_times_s.push_back(k * period_s);
  }

  const std::string dir = o.work_dir.empty() ? o.output_png + ".frames" : o.work_dir;
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    result.message = "filmstrip: cannot create " + dir + ": " + std::strerror(errno);
    return result;
  }
  const std::string error = o.mode == FilmstripMode::kHeadless
                                ? detail::render_headless(sys, keys, o, dir)
                                : detail::render_visualizer(sys, keys, o, dir);
  if (!error.empty()) {
    result.message = "filmstrip: " + error;
    return result;
  }
  result.ok = true;
  result.message = "wrote " + o.output_png + " (" + std::to_string(keys.size()) +
                   (o.mode == FilmstripMode::kHeadless ? " stick-figure" : " visualizer") +
                   " frames)";
  return result;
}

}  // namespace

FilmstripResult write_filmstrip(OneLegStandRunner& runner, const NaoTheta& theta,
                                const FilmstripOptions& options) {
  return render(runner, options, runner.settings().steps + runner.settings().hold_steps,
                [&] { return runner.run(theta); });
}

FilmstripResult write_reference_filmstrip(OneLegStandRunner& runner,
                                          const FilmstripOptions& options) {
  const int steps = runner.settings().steps;
  return render(runner, options, steps, [&] {
    return runner.run_targets(steps, [&](int t) { return reference_one_leg_targets(t, steps); });
  });
}

}  // namespace lsps::sim
