#include "lsps/learner/store/learning_curve.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/gnuplot.hpp"

namespace lsps::learner::store {
namespace {

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

double metric_of(const IterationPoint& p, const std::string& name) {
  for (const auto& [n, v] : p.eval_metrics)
    if (n == name) return v;
  return std::nan("");
}

// Which 1-based columns of the curve CSV hold at least one finite number: gnuplot refuses a plot
// whose every point is undefined (a run with run.evaluate = false has no evaluation column).
std::vector<bool> columns_with_data(const std::filesystem::path& csv) {
  std::vector<bool> has;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::size_t col = 1, start = 0;
    for (;;) {
      const std::size_t end = line.find(',', start);
      const std::string cell = line.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (has.size() <= col) has.resize(col + 1, false);
      char* rest = nullptr;
      const double v = std::strtod(cell.c_str(), &rest);
      if (rest != cell.c_str() && std::isfinite(v)) has[col] = true;
      if (end == std::string::npos) break;
      start = end + 1;
      ++col;
    }
  }
  return has;
}

}  // namespace

std::string curve_csv(const std::vector<IterationPoint>& history, const std::vector<std::string>& metric_names) {
  std::ostringstream out;
  out << "iteration,rollouts,policy_version,eval_return,batch_mean_return,batch_max_return,best_return,wall_s,update_ok";
  for (const auto& m : metric_names) out << ",eval_" << m;
  out << '\n';
  for (const IterationPoint& p : history) {
    out << p.iteration << ',' << p.rollouts << ',' << p.policy_version << ',' << num(p.eval_return) << ','
        << num(p.batch_mean_return) << ',' << num(p.batch_max_return) << ',' << num(p.best_return) << ','
        << num(p.wall_s) << ',' << (p.update_ok ? 1 : 0);
    for (const auto& m : metric_names) out << ',' << num(metric_of(p, m));
    out << '\n';
  }
  return out.str();
}

void write_curve_csv(const std::filesystem::path& dir, const std::vector<IterationPoint>& history,
                     const std::vector<std::string>& metric_names) {
  write_file_atomically(dir / "curve.csv", curve_csv(history, metric_names));
}

bool plot_curve(const std::filesystem::path& csv, const std::filesystem::path& png, const std::string& title,
                const std::vector<std::string>& metric_names, const std::string& primary_metric,
                std::string& error) {
  const std::vector<bool> has = columns_with_data(csv);
  const auto data_in = [&](int column) { return column < static_cast<int>(has.size()) && has[column]; };
  int metric_column = 0;  // gnuplot columns are 1-based; the metrics start at column 10
  for (std::size_t i = 0; i < metric_names.size(); ++i)
    if (metric_names[i] == primary_metric) metric_column = 10 + static_cast<int>(i);
  const bool lower = metric_column > 0 && data_in(metric_column);
  // The return panel: each series that has data (the evaluation is missing with run.evaluate = false).
  std::vector<std::string> series;
  if (data_in(4)) series.push_back("using 2:4 with linespoints pt 7 ps 0.4 title 'mean policy (evaluation)'");
  if (data_in(5)) series.push_back("using 2:5 with lines title 'batch mean'");
  if (data_in(7)) series.push_back("using 2:7 with lines dt 2 title 'best so far'");
  if (series.empty()) {
    error = "no finite return in " + csv.string() + " to plot";
    return false;
  }
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900," << (lower ? 800 : 450) << " font 'sans,10' noenhanced\n"
     << "set output " << gnuplot_quote(png.string()) << "\n"
     << "set datafile separator ','\nset datafile missing 'nan'\nset grid\nset key bottom right\n"
     << "set xlabel 'rollouts'\n";
  if (lower) gp << "set multiplot layout 2,1 title " << gnuplot_quote(title) << "\n";
  else gp << "set title " << gnuplot_quote(title) << "\n";
  gp << "set ylabel 'return'\nplot ";
  for (std::size_t k = 0; k < series.size(); ++k)
    gp << (k == 0 ? gnuplot_quote(csv.string()) : std::string(", ''")) << " " << series[k];
  gp << "\n";
  if (lower) {
    gp << "set ylabel " << gnuplot_quote(primary_metric) << "\nset key top left\n"
       << "plot " << gnuplot_quote(csv.string()) << " using 2:" << metric_column << " with linespoints pt 7 ps 0.4 title "
       << gnuplot_quote(primary_metric + " (mean policy)") << "\n"
       << "unset multiplot\n";
  }
  return run_gnuplot(png.string() + ".gp", gp.str(), error);
}

}  // namespace lsps::learner::store
