#include "lsps/learner/store/gnuplot.hpp"

#include <cstdio>
#include <fstream>

namespace lsps::learner::store {

std::string shell_quote(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

bool run_gnuplot(const std::filesystem::path& script_path, const std::string& script, std::string& error) {
  {
    std::ofstream gp(script_path);
    gp << script;
    if (!gp) {
      error = "cannot write " + script_path.string();
      return false;
    }
  }
  const std::string cmd = "gnuplot " + shell_quote(script_path.string()) + " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) {
    error = "cannot run gnuplot";
    return false;
  }
  std::string output;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p) != nullptr) output += buf;
  const int rc = ::pclose(p);
  std::error_code ignored;
  std::filesystem::remove(script_path, ignored);
  if (rc != 0) {
    error = "gnuplot failed (" + std::to_string(rc) + "): " + output;
    return false;
  }
  return true;
}

}  // namespace lsps::learner::store
