// A policy's motion as a PNG filmstrip (like the paper's Fig. 5).
//
// kVisualizer: Simbody's visualizer (simbody-visualizer, OpenGL) draws each key frame on an X
// display (an Xvfb started here when DISPLAY is unset), ImageMagick's `import` grabs the window
// and `convert +append` joins the frames. kHeadless: no X, no OpenGL: gnuplot draws a stick figure
// of every key frame (side and front views), for CI. Not real-time code: spawns processes.
#pragma once

#include <string>

#include "lsps/sim/one_leg_stand.hpp"

namespace lsps::sim {

enum class FilmstripMode { kVisualizer, kHeadless };

struct FilmstripOptions {
  FilmstripMode mode = FilmstripMode::kHeadless;
  int frames = 6;                 // key frames, evenly spaced over the episode (last = the end)
  std::string output_png;         // the strip
  std::string work_dir;           // frame images; default: <output_png>.frames/
  int frame_width_px = 320, frame_height_px = 400;
};

struct FilmstripResult {
  bool ok = false;
  std::string message;            // what failed, or what was written
  OneLegStandResult episode;
};

// Runs Θ on the runner (from StandInit) and renders its key frames.
FilmstripResult write_filmstrip(OneLegStandRunner& runner, const NaoTheta& theta,
                                const FilmstripOptions& options);
// The same for the hand-written reference motion (reference_one_leg_targets).
FilmstripResult write_reference_filmstrip(OneLegStandRunner& runner,
                                          const FilmstripOptions& options);

}  // namespace lsps::sim
