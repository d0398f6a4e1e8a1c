// A policy's motion as a PNG filmstrip (like the paper's Fig. 5): one row of key frames.
//
// kVisualizer: Simbody's visualizer (simbody-visualizer, OpenGL through Mesa) draws each key frame
// on an X display — a private Xvfb started here unless options.display names one — ImageMagick's
// `import` grabs the window, `convert` crops it and `montage` joins the frames with a time label.
// kHeadless: no X, no OpenGL: gnuplot draws a stick figure of every key frame (side view), for CI
// and machines without X. Not real-time code: runs an episode, spawns processes, writes files.
#pragma once

#include <string>
#include <vector>

#include "lsps/sim/one_leg_stand.hpp"

namespace lsps::sim {

enum class FilmstripMode { kVisualizer, kHeadless };

// Camera for kVisualizer (the robot faces +x, its left is +y).
enum class FilmstripView {
  kFront,         // straight from the front: the weight shift and the raised right sole read best
  kFrontQuarter,  // from the front, 25° to the robot's right: more depth, shows the knee bend
  kSide,          // from the robot's right: hip and knee flexion of the lifted leg
};

struct FilmstripOptions {
  FilmstripMode mode = FilmstripMode::kHeadless;
  int frames = 6;                 // key frames evenly spaced over [0, T·period] (first = StandInit)
  std::string output_png;         // the strip
  std::string work_dir;           // frame images, logs; default: <output_png>.frames/
  int frame_width_px = 320, frame_height_px = 400;  // one frame of the strip
  // Chosen key-frame times (s from the episode's start); when not empty they replace `frames`.
  // Each is rounded to the nearest control period and clamped to [0, T·period].
  std::vector<double> times_s;
  FilmstripView view = FilmstripView::kFront;
  bool time_labels = true;        // "t = 0.80 s" under each frame
  std::string display;            // kVisualizer: an X display to use (e.g. ":0"); "" = own Xvfb
  double render_timeout_s = 20.0; // kVisualizer: per frame, until two grabs agree
  double total_timeout_s = 90.0;  // kVisualizer: one whole attempt (killed after it, tried once more)
};

struct FilmstripResult {
  bool ok = false;
  std::string message;            // what failed, or what was written
  OneLegStandResult episode;
  std::vector<double> frame_times_s;  // the key frames actually drawn
};

// Runs Θ on the runner (from StandInit) and renders its key frames. Never throws for a missing
// tool or display: ok = false and the message says what is missing.
FilmstripResult write_filmstrip(OneLegStandRunner& runner, const NaoTheta& theta,
                                const FilmstripOptions& options);
// The same for the hand-written reference motion (reference_one_leg_targets).
FilmstripResult write_reference_filmstrip(OneLegStandRunner& runner,
                                          const FilmstripOptions& options);

}  // namespace lsps::sim
