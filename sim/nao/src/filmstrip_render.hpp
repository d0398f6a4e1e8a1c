// The two filmstrip renderers behind write_filmstrip (internal; includes Simbody, -UNDEBUG).
#pragma once

#include <string>
#include <vector>

#include "lsps/sim/filmstrip.hpp"
#include "nao_system.hpp"

namespace lsps::sim::detail {

struct KeyFrame {
  double time_s = 0.0;
  SimTK::State state;
};

// Each returns "" on success, else what failed.
std::string render_headless(NaoSystem& sys, const std::vector<KeyFrame>& keys,
                            const FilmstripOptions& options, const std::string& work_dir);
std::string render_visualizer(NaoSystem& sys, const std::vector<KeyFrame>& keys,
                              const FilmstripOptions& options, const std::string& work_dir);

// Runs a shell command; true when it exits 0.
bool run_shell(const std::string& command);
// 'text' quoted for /bin/sh.
std::string shell_quote(const std::string& text);

}  // namespace lsps::sim::detail
