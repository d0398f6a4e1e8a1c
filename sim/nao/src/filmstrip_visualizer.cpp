// Visualizer filmstrip: simbody-visualizer on a private Xvfb (Mesa's software OpenGL), each key
// frame drawn with drawFrameNow, grabbed with ImageMagick `import` once two grabs agree (the
// visualizer renders asynchronously in its own process), cropped around the robot, joined by
// `montage`.
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <thread>

#include "filmstrip_render.hpp"

namespace lsps::sim::detail {

namespace {

// Xvfb screen: larger than the visualizer's window so that nothing is clipped.
constexpr int kScreenWidth_px = 1280, kScreenHeight_px = 1024;

// An Xvfb of our own, on a display number nothing probes. -displayfd makes Xvfb write the number
// to a pipe once it accepts clients, so there is no guessed start-up delay. Not the first free
// number, which is :0 on a headless machine: hwloc (in mpiexec and every OpenMPI rank) opens
// displays :0 to :9 to look for GPUs, and while `import` grabs our server such a connection
// blocks, and with it the MPI job, until the grab ends (seen: an MPI run and a filmstrip
// side by side both stalled for a minute). Numbers from kFirstDisplay, spread by pid so that
// filmstrips side by side rarely try the same one; one already in use makes Xvfb exit at once,
// and the next is tried.
constexpr int kFirstDisplay = 100, kDisplayRange = 800, kDisplayTries = 24;

class OwnXvfb {
 public:
  std::string start(const std::string& log_path, std::string& display) {
    for (int k = 0; k < kDisplayTries; ++k) {
      const int number = kFirstDisplay + static_cast<int>((::getpid() + 37 * k) % kDisplayRange);
      switch (start_on(number, log_path)) {
        case Outcome::kServing:
          display = ":" + std::to_string(number);
          return "";
        case Outcome::kInUse:
          continue;
        case Outcome::kFailed:
          return "Xvfb did not start (is xvfb installed? see " + log_path + ")";
      }
    }
    return "Xvfb found no free display among " + std::to_string(kDisplayTries) + " tried (see " + log_path + ")";
  }
  ~OwnXvfb() { stop(); }

 private:
  enum class Outcome { kServing, kInUse, kFailed };

  // kInUse: Xvfb exited at once without serving `number` (another server has it).
  Outcome start_on(int number, const std::string& log_path) {
    int fds[2];
    if (::pipe(fds) != 0) return Outcome::kFailed;
    pid_ = ::fork();
    if (pid_ < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      return Outcome::kFailed;
    }
    if (pid_ == 0) {
      ::close(fds[0]);
      std::FILE* log = std::fopen(log_path.c_str(), "a");
      if (log != nullptr) {
        ::dup2(::fileno(log), STDOUT_FILENO);
        ::dup2(::fileno(log), STDERR_FILENO);
      }
      const std::string name = ":" + std::to_string(number);
      const std::string fd = std::to_string(fds[1]);
      const std::string screen =
          std::to_string(kScreenWidth_px) + "x" + std::to_string(kScreenHeight_px) + "x24";
      ::execlp("Xvfb", "Xvfb", name.c_str(), "-displayfd", fd.c_str(), "-screen", "0", screen.c_str(),
               "-nolisten", "tcp", "+extension", "GLX", "-noreset", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    std::string said;
    bool exited = false;
    pollfd p{fds[0], POLLIN, 0};
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (std::chrono::steady_clock::now() < deadline) {
      if (::poll(&p, 1, 200) <= 0) continue;
      char c = 0;
      if (::read(fds[0], &c, 1) != 1) {  // Xvfb exited
        exited = true;
        break;
      }
      if (c == '\n') break;
      said += c;
    }
    ::close(fds[0]);
    if (said == std::to_string(number)) return Outcome::kServing;
    int status = 0;
    if (exited && ::waitpid(pid_, &status, 0) == pid_) {
      pid_ = -1;
      const bool not_run = WIFEXITED(status) && WEXITSTATUS(status) == 127;  // exec failed
      return not_run ? Outcome::kFailed : Outcome::kInUse;
    }
    stop();
    return Outcome::kFailed;
  }

  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  pid_t pid_ = -1;
};

// Sets an environment variable for this scope (the visualizer process inherits it).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) {
      had_ = true;
      old_ = old;
    }
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (had_) ::setenv(name_, old_.c_str(), 1);
    else ::unsetenv(name_);
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct Camera {
  SimTK::Vec3 eye, target;
};

// The robot (0.57 m tall) stands at the origin facing +x; the camera, 1.75 m away with a 0.45 rad
// field of view (0.79 m visible at the robot), looks at its middle from 3° above: the floor
// shows, and a raised sole shows a gap against it. The robot fills ~3/4 of the frame's height.
Camera camera_for(FilmstripView view) {
  const SimTK::Vec3 target(0.0, 0.0, 0.27);
  double azimuth_rad = 0.0;  // from +x towards −y (the robot's right)
  if (view == FilmstripView::kFrontQuarter) azimuth_rad = -0.45;
  if (view == FilmstripView::kSide) azimuth_rad = -SimTK::Pi / 2;
  const double distance_m = 1.75, elevation_rad = 0.05;
  const SimTK::Vec3 dir(std::cos(elevation_rad) * std::cos(azimuth_rad),
                        std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad));
  return {target + distance_m * dir, target};
}

// A checkered floor (10 cm tiles) under the robot: the visualizer's own ground and sky come out
// blank white with Mesa's software renderer, and the tiles give the viewer a scale.
class CheckerFloor : public SimTK::DecorationGenerator {
 public:
  void generateDecorations(const SimTK::State&,
                           SimTK::Array_<SimTK::DecorativeGeometry>& geometry) override {
    const double tile_m = 0.1, thickness_m = 0.002;
    const int half_tiles = 8;
    for (int i = -half_tiles; i < half_tiles; ++i) {
      for (int j = -half_tiles; j < half_tiles; ++j) {
        const bool light = ((i + j) % 2) == 0;
        SimTK::DecorativeBrick tile(SimTK::Vec3(tile_m / 2, tile_m / 2, thickness_m / 2));
        tile.setTransform(SimTK::Vec3((i + 0.5) * tile_m, (j + 0.5) * tile_m, -thickness_m / 2));
        tile.setColor(light ? SimTK::Vec3(0.78, 0.74, 0.66) : SimTK::Vec3(0.55, 0.52, 0.47));
        geometry.push_back(tile);
      }
    }
  }
};

std::string frame_png(const std::string& dir, std::size_t f) {
  return dir + "/frame_" + std::to_string(f) + ".png";
}

std::vector<std::string> frames_png(const std::string& dir, std::size_t count) {
  std::vector<std::string> frames;
  for (std::size_t f = 0; f < count; ++f) frames.push_back(frame_png(dir, f));
  return frames;
}

// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian); false if not a PNG.
bool png_size(const std::string& path, int& width_px, int& height_px) {
  const std::string bytes = read_file(path);
  if (bytes.size() < 24 || bytes.compare(1, 3, "PNG") != 0) return false;
  auto be32 = [&](std::size_t at) {
    int v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  width_px = be32(16);
  height_px = be32(20);
  return width_px > 0 && height_px > 0;
}

// The window's centre (the camera aims at the robot's middle) at the frame's aspect ratio, full
// window height, scaled to the frame size: the robot fills most of the frame's height.
bool crop_frame(const std::string& grab, const std::string& frame, const FilmstripOptions& o) {
  int w = 0, h = 0;
  if (!png_size(grab, w, h)) return false;
  int crop_h = h;
  int crop_w = static_cast<int>(std::lround(static_cast<double>(h) * o.frame_width_px / o.frame_height_px));
  if (crop_w > w) {
    crop_w = w;
    crop_h = static_cast<int>(std::lround(static_cast<double>(w) * o.frame_height_px / o.frame_width_px));
  }
  return run_shell("convert " + shell_quote(grab) + " -gravity center -crop " +
                   std::to_string(crop_w) + "x" + std::to_string(crop_h) + "+0+0 +repage -resize " +
                   std::to_string(o.frame_width_px) + "x" + std::to_string(o.frame_height_px) +
                   "! " + shell_quote(frame) + " 2>/dev/null");
}

// One row, a thin white gap between frames, the key-frame time under each. Labels need a font
// ImageMagick can find: DejaVu (fonts-dejavu-core) first, then its default, then no labels.
std::string join_frames(const std::vector<std::string>& frames, const std::vector<KeyFrame>& keys,
                        const FilmstripOptions& o, const std::string& dir) {
  auto montage = [&](bool labels, const std::string& font) {
    std::string command = "montage";
    if (!font.empty()) command += " -font " + font;
    for (std::size_t f = 0; f < frames.size(); ++f) {
      if (labels) {
        char label[64];
        std::snprintf(label, sizeof label, "t = %.2f s", keys[f].time_s);
        command += " -label " + shell_quote(label);
      }
      command += " " + shell_quote(frames[f]);
    }
    command += " -tile " + std::to_string(frames.size()) + "x1 -geometry +3+3 -pointsize 18" +
               " -background white -depth 8 " + shell_quote(o.output_png) + " 2>>" +
               shell_quote(dir + "/montage.log");
    std::remove(o.output_png.c_str());
    return run_shell(command);
  };
  if (o.time_labels && (montage(true, "DejaVu-Sans") || montage(true, ""))) return "";
  if (montage(false, "")) return "";
  return "joining the frames failed (ImageMagick montage; see " + dir + "/montage.log)";
}

// The whole rendering, in the calling process: Xvfb, the visualizer and ImageMagick each wait on
// the others, and some of those waits (the Visualizer's handshake and drawFrameNow's pipe writes,
// an `import` that grabs the X server) have no timeout of their own. render_visualizer below runs
// this in a child process it can kill.
std::string render_here(NaoSystem& sys, const std::vector<KeyFrame>& keys, const FilmstripOptions& o,
                        const std::string& dir) {
  OwnXvfb xvfb;
  std::string display = o.display;
  if (display.empty()) {
    const std::string error = xvfb.start(dir + "/xvfb.log", display);
    if (!error.empty()) return error;
    std::ofstream(dir + "/xvfb.display") << display << "\n";  // which one (tests read it)
  }
  ScopedEnv display_env("DISPLAY", display);
  // Debian's Simbody looks for "simbody-visualizer_d" unless told the name.
  std::unique_ptr<ScopedEnv> name_env;
  if (std::getenv("SIMBODY_VISUALIZER_NAME") == nullptr)
    name_env = std::make_unique<ScopedEnv>("SIMBODY_VISUALIZER_NAME", "simbody-visualizer");

  const std::string title = "lsps-filmstrip-" + std::to_string(::getpid());
  try {
    SimTK::Visualizer viz(sys.system);
    viz.setShutdownWhenDestructed(true);
    viz.setWindowTitle(title);
    viz.setSystemUpDirection(SimTK::ZAxis);
    viz.setGroundHeight(0.0);
    viz.setBackgroundType(SimTK::Visualizer::SolidColor);
    viz.setBackgroundColor(SimTK::Vec3(0.93, 0.95, 1.0));
    viz.addDecorationGenerator(new CheckerFloor);  // the visualizer owns it
    viz.setShowShadows(true);
    viz.setShowSimTime(false);
    viz.setShowFrameRate(false);
    viz.setShowFrameNumber(false);
    // The default near plane (1 m or so) cuts a close robot away.
    viz.setCameraClippingPlanes(0.05, 20.0);
    viz.setCameraFieldOfView(0.45);
    const Camera cam = camera_for(o.view);
    const SimTK::UnitVec3 back(cam.eye - cam.target);  // the camera looks along its −z
    const SimTK::Rotation R_GC(back, SimTK::ZAxis, SimTK::Vec3(0, 0, 1), SimTK::YAxis);
    viz.setCameraTransform(SimTK::Transform(R_GC, cam.eye));
    const std::string import =
        "import -display " + shell_quote(display) + " -window " + shell_quote(title) + " ";
    // The visualizer draws in its own process and applies settings (background, camera) when it
    // gets to them: grab until `agreements` grabs in a row, 0.3 s apart, are byte-identical.
    auto grab_settled = [&](const SimTK::State& state, const std::string& grab,
                            int agreements) -> std::string {
      const std::string again = grab + ".again.png";
      const auto deadline = std::chrono::steady_clock::now() +
                            std::chrono::milliseconds(static_cast<int>(o.render_timeout_s * 1e3));
      viz.drawFrameNow(state);
      // The first grab is retried until the render timeout: `import` fails at once while the
      // window is not there yet (seen once beside a dozen MPI tests on 2 cores: a failed first
      // grab after a minute's start-up).
      for (;;) {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        if (run_shell(import + shell_quote(grab) + " 2>/dev/null")) break;
        if (std::chrono::steady_clock::now() > deadline)
          return "grabbing the visualizer window failed (ImageMagick import; window " + title + ")";
        viz.drawFrameNow(state);
      }
      int agreed = 0;
      while (agreed < agreements) {
        if (std::chrono::steady_clock::now() > deadline)
          return "the visualizer window did not settle within the render timeout";
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        viz.drawFrameNow(state);
        if (!run_shell(import + shell_quote(again) + " 2>/dev/null"))
          return "grabbing the visualizer window failed (ImageMagick import)";
        if (read_file(grab) == read_file(again)) {
          ++agreed;
        } else {
          agreed = 0;
          std::rename(again.c_str(), grab.c_str());
        }
      }
      std::remove(again.c_str());
      return "";
    };
    std::vector<SimTK::State> states;
    for (const KeyFrame& key : keys) {
      states.push_back(key.state);
      sys.system.realize(states.back(), SimTK::Stage::Position);
    }
    // Warm-up: the first scene after start-up has been seen drawn with the default background.
    if (std::string e = grab_settled(states.front(), dir + "/warm_up.png", 3); !e.empty()) return e;
    for (std::size_t f = 0; f < keys.size(); ++f) {
      const std::string grab = dir + "/grab_" + std::to_string(f) + ".png";
      if (std::string e = grab_settled(states[f], grab, 2); !e.empty()) return e;
      if (!crop_frame(grab, frame_png(dir, f), o)) return "cropping a frame failed (ImageMagick convert)";
    }
  } catch (const std::exception& e) {
    return std::string("visualizer failed (simbody-visualizer, OpenGL): ") + e.what();
  }
  return join_frames(frames_png(dir, keys.size()), keys, o, dir);
}

// One attempt in a child process of its own process group, so that Xvfb, simbody-visualizer and
// every ImageMagick command it starts go with it. Returns the child's message ("" = done), or
// sets `timed_out` after killing the group at the deadline.
std::string render_in_child(NaoSystem& sys, const std::vector<KeyFrame>& keys, const FilmstripOptions& o,
                            const std::string& dir, bool& timed_out) {
  timed_out = false;
  int fds[2];
  if (::pipe(fds) != 0) return "pipe() failed";
  std::fflush(nullptr);  // nothing buffered is written twice
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return "fork() failed";
  }
  if (pid == 0) {
    ::close(fds[0]);
    ::setpgid(0, 0);
    std::string message;
    try {
      message = render_here(sys, keys, o, dir);
    } catch (const std::exception& e) {
      message = std::string("visualizer failed: ") + e.what();
    } catch (...) {
      message = "visualizer failed";
    }
    const std::size_t n = std::min<std::size_t>(message.size(), 4000);  // well under a pipe's buffer
    if (n > 0 && ::write(fds[1], message.data(), n) < 0) message = "?";
    ::_exit(message.empty() ? 0 : 1);  // no atexit handlers, no destructors of the parent's objects
  }
  ::close(fds[1]);
  ::setpgid(pid, pid);  // also from this side: no race with the child's own call
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(std::max(1.0, o.total_timeout_s) * 1e3));
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      ::close(fds[0]);
      return "waitpid() failed";
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::killpg(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::killpg(pid, SIGKILL);  // anything of the group still alive (a stray Xvfb or visualizer)
  std::string message;
  if (!timed_out) {
    char buf[512];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) message.append(buf, static_cast<std::size_t>(n));
    if (message.empty() && !(WIFEXITED(status) && WEXITSTATUS(status) == 0))
      message = "the visualizer renderer died (" +
                (WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                     : "exit " + std::to_string(WEXITSTATUS(status))) + ")";
  }
  ::close(fds[0]);
  return message;
}

}  // namespace

// Every wait is bounded: an attempt that has not finished by options.total_timeout_s is killed
// with all it started, and tried once more (a machine busy with other work can starve the software
// renderer); a second timeout is a clear error.
std::string render_visualizer(NaoSystem& sys, const std::vector<KeyFrame>& keys, const FilmstripOptions& o,
                              const std::string& dir) {
  constexpr int kAttempts = 2;
  for (int attempt = 1;; ++attempt) {
    bool timed_out = false;
    const std::string message = render_in_child(sys, keys, o, dir, timed_out);
    if (!timed_out) return message;
    if (attempt == kAttempts) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "the visualizer filmstrip did not finish within %.0f s, %d times (Xvfb, simbody-visualizer and "
                    "ImageMagick were killed; logs in ",
                    o.total_timeout_s, kAttempts);
      return text + dir + ")";
    }
  }
}

}  // namespace lsps::sim::detail
