// The visualizer filmstrip (label release: needs Xvfb, Mesa, ImageMagick; ~15 s): the reference
// one-leg motion drawn by simbody-visualizer under a private Xvfb. The PNG is decoded by
// ImageMagick into a binary PPM and checked pixel by pixel: the strip has the promised size, every
// frame shows sky, floor and a large grey robot, and the robot's silhouette at the end differs
// from StandInit's.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "lsps/sim/filmstrip.hpp"

namespace lsps::sim {
namespace {

struct Rgb {
  double r, g, b;  // 0..1
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  Rgb at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    return {rgb[i] / 255.0, rgb[i + 1] / 255.0, rgb[i + 2] / 255.0};
  }
};

// ImageMagick decodes, we read its binary PPM (P6 w h 255, then w·h·3 bytes).
Image decode_png(const std::string& png, const std::string& ppm) {
  Image img;
  if (std::system(("convert '" + png + "' -depth 8 'ppm:" + ppm + "'").c_str()) != 0) return img;
  std::ifstream in(ppm, std::ios::binary);
  std::string magic;
  int maxval = 0;
  in >> magic >> img.width >> img.height >> maxval;
  in.get();
  if (magic != "P6" || maxval != 255) return Image{};
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  in.read(reinterpret_cast<char*>(img.rgb.data()), static_cast<std::streamsize>(img.rgb.size()));
  if (!in) return Image{};
  return img;
}

// The model's link colours are neutral grey (0.85, 0.85, 0.85) — shading keeps them neutral —
// while the sky (0.93, 0.95, 1.0) is bluish and the floor tiles are brownish.
bool robot_grey(const Rgb& c) {
  const double spread = std::max({c.r, c.g, c.b}) - std::min({c.r, c.g, c.b});
  return spread < 0.025 && c.g > 0.2 && c.g < 0.97;
}
bool floor_brown(const Rgb& c) { return c.r - c.b > 0.05 && c.g > 0.15; }
bool sky_blue(const Rgb& c) { return c.b - c.r > 0.04 && c.b > 0.9; }

TEST(FilmstripVisualizer, ReferenceMotionShowsTheRobotMoving) {
  OneLegStandRunner runner;
  FilmstripOptions o;
  o.mode = FilmstripMode::kVisualizer;
  o.times_s = {0.0, 0.8, 1.4, 2.0};
  o.frame_width_px = 200;
  o.frame_height_px = 250;
  o.time_labels = false;  // exact tile height
  o.output_png = ::testing::TempDir() + "nao_visualizer_filmstrip.png";
  o.work_dir = ::testing::TempDir() + "nao_visualizer_filmstrip.frames";
  std::remove(o.output_png.c_str());
  const FilmstripResult r = write_reference_filmstrip(runner, o);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.frame_times_s.size(), 4u);
  EXPECT_DOUBLE_EQ(r.frame_times_s[1], 0.8);
  EXPECT_GE(r.episode.right_foot_min_m, 0.02);  // the motion lifts the foot (tested elsewhere too)
  // Its X server is on a display nothing probes: hwloc (in mpiexec and every OpenMPI rank) opens
  // :0 to :9 looking for GPUs, and its connection to a server that `import` had grabbed stalled an
  // MPI run beside a filmstrip for a minute (the filmstrip's own first free number was :0).
  std::ifstream shown(o.work_dir + "/xvfb.display");
  std::string display;
  shown >> display;
  ASSERT_EQ(display.rfind(':', 0), 0u) << "display '" << display << "'";
  EXPECT_GE(std::stoi(display.substr(1)), 10) << display;

  const Image img = decode_png(o.output_png, o.work_dir + "/strip.ppm");
  ASSERT_FALSE(img.rgb.empty()) << "could not decode " << o.output_png;
  // montage -geometry +3+3: each tile is the frame plus 3 px on every side, one row.
  const int tile_w = o.frame_width_px + 6, tile_h = o.frame_height_px + 6;
  ASSERT_EQ(img.width, 4 * tile_w);
  ASSERT_EQ(img.height, tile_h);

  std::vector<std::vector<bool>> silhouettes;
  for (int f = 0; f < 4; ++f) {
    const int x0 = f * tile_w + 3, y0 = 3;
    std::vector<bool> mask;
    int grey = 0, floor_bottom = 0, sky_top = 0, top_row = o.frame_height_px, bottom_row = -1;
    double sum = 0, sum2 = 0;
    for (int y = 0; y < o.frame_height_px; ++y) {
      for (int x = 0; x < o.frame_width_px; ++x) {
        const Rgb c = img.at(x0 + x, y0 + y);
        const double lum = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
        sum += lum;
        sum2 += lum * lum;
        const bool is_robot = robot_grey(c);
        mask.push_back(is_robot);
        if (is_robot) {
          ++grey;
          top_row = std::min(top_row, y);
          bottom_row = std::max(bottom_row, y);
        }
        if (y < o.frame_height_px / 10 && sky_blue(c)) ++sky_top;
        if (y >= o.frame_height_px * 9 / 10 && floor_brown(c)) ++floor_bottom;
      }
    }
    const double n = static_cast<double>(o.frame_width_px) * o.frame_height_px;
    const double mean = sum / n, stddev = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    SCOPED_TRACE("frame " + std::to_string(f));
    EXPECT_GT(stddev, 0.08) << "frame nearly uniform (blank render?)";
    EXPECT_GT(grey / n, 0.05) << "too few robot-grey pixels";
    // Robot big in the frame: its grey parts span more than half the frame's height.
    EXPECT_GT(bottom_row - top_row, o.frame_height_px / 2);
    // The camera looks slightly down: sky across the top, floor across the bottom.
    EXPECT_GT(sky_top, o.frame_width_px * (o.frame_height_px / 10) / 2);
    EXPECT_GT(floor_bottom, o.frame_width_px * (o.frame_height_px / 10) / 4);
    silhouettes.push_back(mask);
  }
  // StandInit vs the end (weight on the left foot, right leg folded): the silhouettes differ.
  auto changed_fraction = [&](int a, int b) {
    std::size_t changed = 0;
    for (std::size_t i = 0; i < silhouettes[a].size(); ++i)
      changed += silhouettes[a][i] != silhouettes[b][i] ? 1 : 0;
    return static_cast<double>(changed) / static_cast<double>(silhouettes[a].size());
  };
  EXPECT_GT(changed_fraction(0, 3), 0.01);
  EXPECT_GT(changed_fraction(0, 1), 0.005);  // the weight shift alone moves the robot
}

TEST(FilmstripVisualizer, UnreachableDisplayIsAClearError) {
  OneLegStandRunner runner;
  FilmstripOptions o;
  o.mode = FilmstripMode::kVisualizer;
  o.frames = 2;
  o.display = ":4242";  // no server there
  o.render_timeout_s = 5.0;
  o.output_png = ::testing::TempDir() + "nao_no_display.png";
  o.work_dir = ::testing::TempDir() + "nao_no_display.frames";
  std::remove(o.output_png.c_str());
  const FilmstripResult r = write_reference_filmstrip(runner, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("filmstrip: "), std::string::npos) << r.message;
  std::ifstream png(o.output_png);
  EXPECT_FALSE(png.good());
}


// A tool that hangs (here an ImageMagick `import` that never returns, first on PATH) must not hang
// the filmstrip: each attempt is killed at total_timeout_s with everything it started, the second
// timeout is a clear error, and no process of the attempt is left behind.
TEST(FilmstripVisualizer, AHangingToolEndsInAClearErrorWithinTheBound) {
  const std::filesystem::path bin = ::testing::TempDir() + "hanging_tools";
  std::filesystem::create_directories(bin);
  const std::string marker = "lsps-hanging-import-" + std::to_string(::getpid());
  {
    std::ofstream tool(bin / "import");
    tool << "#!/bin/bash\nexec -a " << marker << " sleep 1000\n";
  }
  std::filesystem::permissions(bin / "import", std::filesystem::perms::owner_all);
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (bin.string() + ":" + old_path).c_str(), 1);

  OneLegStandRunner runner;
  FilmstripOptions o;
  o.mode = FilmstripMode::kVisualizer;
  o.frames = 2;
  o.total_timeout_s = 4.0;
  o.output_png = ::testing::TempDir() + "nao_hanging_tool.png";
  o.work_dir = ::testing::TempDir() + "nao_hanging_tool.frames";
  std::remove(o.output_png.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  const FilmstripResult r = write_reference_filmstrip(runner, o);
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::setenv("PATH", old_path.c_str(), 1);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("did not finish within 4 s, 2 times"), std::string::npos) << r.message;
  // Two attempts of 4 s and the episode before them; far below the 180 s of the old hang.
  EXPECT_LT(elapsed_s, 60.0);
  // "[l]sps-..." matches the tool's command line, not that of the shell running pgrep.
  EXPECT_NE(std::system(("pgrep -f '[l]" + marker.substr(1) + "' >/dev/null").c_str()), 0)
      << "a hung tool was left running";
  std::ifstream png(o.output_png);
  EXPECT_FALSE(png.good());
}

}  // namespace
}  // namespace lsps::sim
