// lsps-filmstrip: renders the NAO's one-leg-stand motion as a PNG filmstrip.
//
//   lsps-filmstrip -o strip.png                        reference motion, visualizer under Xvfb
//   lsps-filmstrip -o strip.png --times 0,0.8,1.2,2    chosen key-frame times (s)
//   lsps-filmstrip -o strip.png --theta-csv theta.csv  a policy mean Θ (25 rows × P columns)
//   lsps-filmstrip -o strip.png --headless             gnuplot stick figures, no X
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "lsps/sim/filmstrip.hpp"

namespace {

lsps::sim::NaoTheta read_theta_csv(const std::string& path, int features) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  lsps::sim::NaoTheta theta(lsps::sim::kNaoJoints, features);
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (row >= lsps::sim::kNaoJoints) throw std::runtime_error(path + ": more than 25 rows");
    std::stringstream cells(line);
    std::string cell;
    int col = 0;
    while (std::getline(cells, cell, ',')) {
      if (col >= features) throw std::runtime_error(path + ": row " + std::to_string(row + 1) +
                                                    " has more than " + std::to_string(features) +
                                                    " columns");
      std::size_t used = 0;
      theta(row, col) = std::stod(cell, &used);
      ++col;
    }
    if (col != features)
      throw std::runtime_error(path + ": row " + std::to_string(row + 1) + " has " +
                               std::to_string(col) + " columns, want " + std::to_string(features));
    ++row;
  }
  if (row != lsps::sim::kNaoJoints)
    throw std::runtime_error(path + ": " + std::to_string(row) + " rows, want 25");
  return theta;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Render the NAO one-leg-stand motion as a PNG filmstrip"};
  lsps::sim::FilmstripOptions o;
  o.mode = lsps::sim::FilmstripMode::kVisualizer;
  bool headless = false;
  std::string view = "front", theta_csv;
  app.add_option("-o,--output", o.output_png, "PNG to write")->required();
  app.add_option("--frames", o.frames, "key frames evenly spaced over the episode")
      ->check(CLI::Range(1, 24));
  app.add_option("--times", o.times_s, "key-frame times in s (replace --frames)")->delimiter(',');
  app.add_option("--view", view, "camera: front (default), quarter, side")
      ->check(CLI::IsMember({"quarter", "front", "side"}));
  app.add_option("--width", o.frame_width_px, "frame width (px)")->check(CLI::Range(32, 1200));
  app.add_option("--height", o.frame_height_px, "frame height (px)")->check(CLI::Range(32, 1000));
  app.add_option("--work-dir", o.work_dir, "frame images and logs (default: <output>.frames)");
  app.add_option("--display", o.display, "use this X display instead of a private Xvfb");
  app.add_option("--theta-csv", theta_csv, "policy Θ, 25 rows x P columns (default: the reference motion)");
  app.add_flag("--headless", headless, "gnuplot stick figures (no X, no OpenGL)");
  app.add_flag("!--no-labels", o.time_labels, "no time labels under the frames");
  CLI11_PARSE(app, argc, argv);
  if (headless) o.mode = lsps::sim::FilmstripMode::kHeadless;
  if (view == "quarter") o.view = lsps::sim::FilmstripView::kFrontQuarter;
  if (view == "side") o.view = lsps::sim::FilmstripView::kSide;

  try {
    lsps::sim::OneLegStandRunner runner;
    const lsps::sim::FilmstripResult r =
        theta_csv.empty()
            ? lsps::sim::write_reference_filmstrip(runner, o)
            : lsps::sim::write_filmstrip(runner, read_theta_csv(theta_csv, runner.settings().features), o);
    if (!r.ok) {
      std::fprintf(stderr, "lsps-filmstrip: %s\n", r.message.c_str());
      return 1;
    }
    std::printf("%s\nepisode: reward %.4g, head %.3f m, right foot %.3f m (lowest corner %.3f m), "
                "left foot %.3f m%s\n",
                r.message.c_str(), r.episode.reward, r.episode.head_height_m,
                r.episode.right_foot_m, r.episode.right_foot_min_m, r.episode.left_foot_m,
                r.episode.fallen ? ", FALLEN" : "");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lsps-filmstrip: %s\n", e.what());
    return 1;
  }
}
