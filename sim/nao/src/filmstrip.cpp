#include "lsps/sim/filmstrip.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <thread>
#include <vector>

#include "nao_system.hpp"

namespace lsps::sim {

namespace {

bool run_command(const std::string& command) { return std::system(command.c_str()) == 0; }

std::string frames_dir(const FilmstripOptions& o) {
  return o.work_dir.empty() ? o.output_png + ".frames" : o.work_dir;
}

// Stick-figure chains (link origins in ground, plus the end points) for the headless renderer.
const std::vector<std::vector<std::string>> kChains = {
    {"torso", "Neck", "Head"},
    {"torso", "LShoulder", "LElbow", "l_wrist"},
    {"torso", "RShoulder", "RElbow", "r_wrist"},
    {"torso", "LHip", "LTibia", "l_ankle"},
    {"torso", "RHip", "RTibia", "r_ankle"},
};

void write_stick_frame(std::ofstream& out, detail::NaoSystem& s, const SimTK::State& state,
                       double x_offset) {
  auto point = [&](const std::string& link, const SimTK::Vec3& station) {
    return s.link_body.at(link).findStationLocationInGround(state, station);
  };
  for (const auto& chain : kChains) {
    for (const auto& link : chain) {
      const SimTK::Vec3 p = point(link, SimTK::Vec3(0));
      out << p[0] + x_offset << ' ' << p[1] << ' ' << p[2] << '\n';
    }
    // End points: head top, hand, sole.
    const std::string& last = chain.back();
    SimTK::Vec3 end(0);
    if (last == "Head") end = SimTK::Vec3(0, 0, 0.11);
    if (last == "l_wrist" || last == "r_wrist") end = SimTK::Vec3(0.05775, 0, -0.01231);
    if (last == "l_ankle" || last == "r_ankle") end = SimTK::Vec3(0, 0, -0.04511);
    const SimTK::Vec3 p = point(last, end);
    out << p[0] + x_offset << ' ' << p[1] << ' ' << p[2] << "\n\n";
  }
}

FilmstripResult render(OneLegStandRunner& runner, const FilmstripOptions& o,
                       const std::function<OneLegStandResult()>& run_episode) {
  FilmstripResult result;
  if (o.output_png.empty() || o.frames < 1) {
    result.message = "filmstrip: need an output file and at least one frame";
    return result;
  }
  const int steps = runner.settings().steps;
  detail::NaoSystem& sys = runner.plant().system_internals();
  std::vector<SimTK::State> keys;
  runner.set_observer([&](int t, const NaoPlant&) {
    const int frames = o.frames;
    for (int f = 0; f < frames; ++f) {
      const int key = frames == 1 ? steps - 1 : f * (steps - 1) / (frames - 1);
      if (key == t) keys.push_back(sys.state);
    }
  });
  result.episode = run_episode();
  runner.set_observer(nullptr);

  const std::string dir = frames_dir(o);
  ::mkdir(dir.c_str(), 0755);

  if (o.mode == FilmstripMode::kHeadless) {
    const std::string data = dir + "/frames.dat";
    std::ofstream out(data);
    const double spacing = 0.45;
    for (std::size_t f = 0; f < keys.size(); ++f) {
      sys.system.realize(keys[f], SimTK::Stage::Position);
      write_stick_frame(out, sys, keys[f], spacing * static_cast<double>(f));
    }
    out.close();
    const std::string script = dir + "/frames.gp";
    std::ofstream gp(script);
    gp << "set terminal png size " << o.frame_width_px * static_cast<int>(keys.size()) << ','
       << o.frame_height_px << "\nset output '" << o.output_png << "'\n"
       << "set size ratio -1\nunset key\nset xrange [-0.25:" << spacing * static_cast<double>(keys.size()) - 0.2
       << "]\nset yrange [-0.02:0.62]\nset xlabel 'x (m), frames side by side'\n"
       << "set ylabel 'z (m)'\nset title 'NAO one-leg stand, side view'\n"
       << "plot 0 lc rgb 'black', '" << data << "' using 1:3 with linespoints lw 2 pt 7 ps 0.6\n";
    gp.close();
    if (!run_command("gnuplot '" + script + "' 2>/dev/null")) {
      result.message = "filmstrip: gnuplot failed (is gnuplot installed?)";
      return result;
    }
    result.ok = true;
    result.message = "wrote " + o.output_png + " (headless stick figures, " +
                     std::to_string(keys.size()) + " frames)";
    return result;
  }

  // kVisualizer: start Xvfb if there is no display, then draw, grab and join the frames.
  std::string display;
  pid_t xvfb = -1;
  if (const char* d = std::getenv("DISPLAY"); d != nullptr && *d != '\0') {
    display = d;
  } else {
    display = ":" + std::to_string(90 + (::getpid() % 9));
    xvfb = ::fork();
    if (xvfb == 0) {
      const std::string screen = std::to_string(o.frame_width_px) + "x" +
                                 std::to_string(o.frame_height_px) + "x24";
      ::execlp("Xvfb", "Xvfb", display.c_str(), "-screen", "0", screen.c_str(), "-nolisten", "tcp",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    ::setenv("DISPLAY", display.c_str(), 1);
  }
  // Debian's Simbody looks for "simbody-visualizer_d" unless told the name.
  ::setenv("SIMBODY_VISUALIZER_NAME", "simbody-visualizer", 0);
  bool ok = true;
  std::string joined;
  try {
    SimTK::Visualizer viz(sys.system);
    viz.setSystemUpDirection(SimTK::ZAxis);
    viz.setBackgroundType(SimTK::Visualizer::SolidColor);
    viz.setBackgroundColor(SimTK::White);
    viz.setShowSimTime(true);
    // A close camera needs a near clipping plane well below the default.
    viz.setCameraClippingPlanes(0.01, 10.0);
    viz.setCameraFieldOfView(0.9);
    for (std::size_t f = 0; f < keys.size() && ok; ++f) {
      const SimTK::Vec3 target(0.02, 0.0, 0.25);
      viz.setCameraTransform(SimTK::Vec3(0.55, -0.75, 0.45));
      viz.pointCameraAt(target, SimTK::Vec3(0, 0, 1));
      viz.drawFrameNow(keys[f]);
      std::this_thread::sleep_for(std::chrono::milliseconds(700));
      const std::string frame = dir + "/frame_" + std::to_string(f) + ".png";
      ok = run_command("import -display " + display + " -window root '" + frame + "' 2>/dev/null");
      joined += " '" + frame + "'";
    }
    viz.shutdown();
  } catch (const std::exception& e) {
    ok = false;
    result.message = std::string("filmstrip: visualizer failed: ") + e.what();
  }
  if (xvfb > 0) {
    ::kill(xvfb, SIGTERM);
    ::unsetenv("DISPLAY");
  }
  if (!ok) {
    if (result.message.empty()) result.message = "filmstrip: grabbing a frame failed (ImageMagick import)";
    return result;
  }
  if (!run_command("convert" + joined + " +append '" + o.output_png + "'")) {
    result.message = "filmstrip: joining the frames failed (ImageMagick convert)";
    return result;
  }
  result.ok = true;
  result.message = "wrote " + o.output_png + " (" + std::to_string(keys.size()) + " visualizer frames)";
  return result;
}

}  // namespace

FilmstripResult write_filmstrip(OneLegStandRunner& runner, const NaoTheta& theta,
                                const FilmstripOptions& options) {
  return render(runner, options, [&] { return runner.run(theta); });
}

FilmstripResult write_reference_filmstrip(OneLegStandRunner& runner,
                                          const FilmstripOptions& options) {
  const int steps = runner.settings().steps;
  return render(runner, options, [&] {
    return runner.run_targets(steps, [&](int t) { return reference_one_leg_targets(t, steps); });
  });
}

}  // namespace lsps::sim
