// Headless filmstrip: gnuplot stick figures of the key frames side by side (no X, no OpenGL).
#include <cstdio>
#include <fstream>

#include "filmstrip_render.hpp"

namespace lsps::sim::detail {

namespace {

// Stick-figure chains (link origins in ground, plus the end points).
const std::vector<std::vector<std::string>> kChains = {
    {"torso", "Neck", "Head"},
    {"torso", "LShoulder", "LElbow", "l_wrist"},
    {"torso", "RShoulder", "RElbow", "r_wrist"},
    {"torso", "LHip", "LTibia", "l_ankle"},
    {"torso", "RHip", "RTibia", "r_ankle"},
};

void write_stick_frame(std::ofstream& out, NaoSystem& s, const SimTK::State& state,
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
    if (last == "l_ankle" || last == "r_ankle") end = SimTK::Vec3(0, 0, -NaoSystem::kSoleBelowAnkle_m);
    const SimTK::Vec3 p = point(last, end);
    out << p[0] + x_offset << ' ' << p[1] << ' ' << p[2] << "\n\n";
  }
}

}  // namespace

std::string render_headless(NaoSystem& sys, const std::vector<KeyFrame>& keys,
                            const FilmstripOptions& o, const std::string& dir) {
  const std::string data = dir + "/frames.dat";
  std::ofstream out(data);
  const double spacing = 0.45;
  for (std::size_t f = 0; f < keys.size(); ++f) {
    SimTK::State state = keys[f].state;
    sys.system.realize(state, SimTK::Stage::Position);
    write_stick_frame(out, sys, state, spacing * static_cast<double>(f));
  }
  out.close();
  const std::string script = dir + "/frames.gp";
  std::ofstream gp(script);
  gp << "set terminal png size " << o.frame_width_px * static_cast<int>(keys.size()) << ','
     << o.frame_height_px << "\nset output " << shell_quote(o.output_png) << "\n"
     << "set size ratio -1\nunset key\nset xrange [-0.25:"
     << spacing * static_cast<double>(keys.size()) - 0.2
     << "]\nset yrange [-0.02:0.62]\nset xlabel 'x (m), frames side by side'\n"
     << "set ylabel 'z (m)'\nset title 'NAO, side view'\n";
  if (o.time_labels) {
    for (std::size_t f = 0; f < keys.size(); ++f) {
      char label[64];
      std::snprintf(label, sizeof label, "t = %.2f s", keys[f].time_s);
      gp << "set label " << f + 1 << " '" << label << "' at "
         << spacing * static_cast<double>(f) << ",0.6 center\n";
    }
  }
  gp << "plot 0 lc rgb 'black', " << shell_quote(data)
     << " using 1:3 with linespoints lw 2 pt 7 ps 0.6\n";
  gp.close();
  if (!run_shell("gnuplot " + shell_quote(script) + " 2>" + shell_quote(dir + "/gnuplot.log")))
    return "gnuplot failed (is gnuplot installed? see " + dir + "/gnuplot.log)";
  return "";
}

}  // namespace lsps::sim::detail
