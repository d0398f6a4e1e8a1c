#include "plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace lsps::learner::experiments {

void write_curves_csv(const std::string& path, const std::vector<Curve>& curves, const std::vector<std::string>& columns) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << "iteration";
  for (const std::string& c : columns) f << ',' << c << "_mean," << c << "_std";
  f << '\n';
  const std::size_t n = curves.empty() ? 0 : curves.front().mean.size();
  for (std::size_t i = 0; i < n; ++i) {
    f << i;
    for (const Curve& c : curves) {
      char buf[64];
      std::snprintf(buf, sizeof buf, ",%.6g,%.6g", c.mean[i], c.stddev[i]);
      f << buf;
    }
    f << '\n';
  }
  if (!f) throw std::runtime_error("write failed: " + path);
}

bool run_gnuplot(const std::string& script_path, const std::string& script) {
  {
    std::ofstream f(script_path);
    if (!f) return false;
    f << script;
  }
  const std::string cmd = "gnuplot '" + script_path + "' 2>/dev/null";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace lsps::learner::experiments
