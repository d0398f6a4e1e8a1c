#include "lsps/run/report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "lsps/learner/store/atomic_file.hpp"
#include "lsps/learner/store/gnuplot.hpp"
#include "lsps/learner/store/run_folder.hpp"

namespace lsps::run {
namespace {

namespace fs = std::filesystem;
namespace store = learner::store;

void flatten(const toml::table& t, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      flatten(*sub, key, out);
    } else if (auto s = v.as_string()) {
      out[key] = s->get();
    } else {
      std::ostringstream os;
      v.visit([&os](const auto& x) { os << x; });
      out[key] = os.str();
    }
  }
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      f.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  f.push_back(cur);
  return f;
}

double cell(const std::string& s) {
  if (s.empty() || s == "nan") return std::nan("");
  std::size_t used = 0;
  const double v = std::stod(s, &used);
  if (used != s.size()) throw std::invalid_argument(s);
  return v;
}

// Ten significant digits in report.csv (as curve.csv), four in the tables people read.
std::string num(double v, int digits = 10) {
  if (!std::isfinite(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}
std::string short_num(double v) { return num(v, 4); }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

const char* to_string(RunState s) {
  switch (s) {
    case RunState::kFinished: return "finished";
    case RunState::kUnfinished: return "unfinished";
    case RunState::kMissing: return "missing";
    case RunState::kFailed: return "failed";
  }
  return "?";
}

RunOutcome read_run_outcome(const fs::path& folder, const std::string& id) {
  RunOutcome r;
  r.id = id;
  r.folder = folder;
  const fs::path settings = folder / store::kSettingsFile;
  if (!fs::exists(settings)) {
    r.state = RunState::kMissing;
    r.problem = fs::exists(folder) ? "no " + std::string(store::kSettingsFile) + " in the folder" : "no run folder";
    return r;
  }
  try {
    flatten(toml::parse(store::read_whole_file(settings), settings.string()), "", r.settings);
  } catch (const std::exception& e) {
    r.state = RunState::kFailed;
    r.problem = settings.string() + ": " + e.what();
    return r;
  }
  const fs::path summary = folder / "summary.json";
  bool finished = false;
  if (!fs::exists(summary)) {
    r.state = RunState::kUnfinished;
    r.problem = "no summary.json (still running, or killed before its end: resume it)";
  } else {
    try {
      const nlohmann::json j = nlohmann::json::parse(store::read_whole_file(summary));
      finished = j.value("finished", false);
      if (j.contains("first_success") && j["first_success"].is_object())
        r.first_success_rollouts = j["first_success"].value("rollouts", -1.0);
      if (!finished) {
        r.state = RunState::kUnfinished;
        r.problem = "summary.json says not finished (stopped: resume it)";
      }
    } catch (const std::exception& e) {
      r.state = RunState::kFailed;
      r.problem = summary.string() + ": " + e.what();
      return r;
    }
  }
  const fs::path curve = folder / store::kCurveCsvFile;
  try {
    std::ifstream in(curve);
    if (!in) throw std::runtime_error("cannot read");
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error("empty");
    r.columns = split_csv(line);
    int n = 1;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty()) continue;
      const std::vector<std::string> f = split_csv(line);
      if (f.size() != r.columns.size())
        throw std::runtime_error("line " + std::to_string(n) + " has " + std::to_string(f.size()) + " fields, the header " +
                                 std::to_string(r.columns.size()));
      std::vector<double> row;
      for (const std::string& x : f) row.push_back(cell(x));
      r.curve.push_back(std::move(row));
    }
  } catch (const std::exception& e) {
    if (finished) {
      r.state = RunState::kFailed;
      r.problem = curve.string() + ": " + e.what();
    }
    return r;
  }
  r.has_success_metric = std::find(r.columns.begin(), r.columns.end(), "eval_success") != r.columns.end();
  if (finished) r.state = RunState::kFinished;
  return r;
}

std::vector<RunOutcome> read_sweep_outcomes(const Sweep& sweep) {
  std::vector<RunOutcome> out;
  for (const SweepRun& run : sweep.runs) {
    out.push_back(read_run_outcome(run.folder, run.id));
    out.back().group = run.group();
  }
  return out;
}

void group_by_settings(std::vector<RunOutcome>& runs) {
  // The keys whose values differ between runs (seed and output aside) name the groups.
  // Runs without readable settings (missing, failed) take no part in choosing the keys.
  // A key differs when its runs hold more than one value for it, or some run lacks it: one pass
  // over the runs (not every pair of them).
  std::map<std::string, std::set<std::string>> values;
  std::map<std::string, std::size_t> holders;
  std::size_t with_settings = 0;
  for (const RunOutcome& r : runs) {
    if (r.settings.empty()) continue;
    ++with_settings;
    for (const auto& [k, v] : r.settings) {
      values[k].insert(v);
      ++holders[k];
    }
  }
  std::set<std::string> differing;
  for (const auto& [k, vs] : values)
    if (k != "run.seed" && k != "run.output" && (vs.size() > 1 || holders[k] != with_settings)) differing.insert(k);
  for (RunOutcome& r : runs) {
    std::string g;
    for (const std::string& k : differing) {
      auto it = r.settings.find(k);
      g += (g.empty() ? "" : " ") + k.substr(k.rfind('.') + 1) + "=" + (it == r.settings.end() ? "?" : it->second);
    }
    r.group = g.empty() ? "all" : g;
  }
}

Report merge_runs(const std::vector<RunOutcome>& runs) {
  Report rep;
  rep.runs_total = runs.size();
  // Value columns: eval_return and every eval_<metric> of the finished runs (first appearance order).
  for (const RunOutcome& r : runs) {
    if (r.state != RunState::kFinished) {
      rep.not_merged.push_back(r);
      continue;
    }
    for (const std::string& c : r.columns)
      if ((c == "eval_return" || c.rfind("eval_", 0) == 0) &&
          std::find(rep.value_columns.begin(), rep.value_columns.end(), c) == rep.value_columns.end())
        rep.value_columns.push_back(c);
  }
  const std::size_t nv = rep.value_columns.size();
  for (const RunOutcome& r : runs) {
    if (r.state != RunState::kFinished) continue;
    auto g = std::find_if(rep.groups.begin(), rep.groups.end(), [&](const ReportGroup& x) { return x.name == r.group; });
    if (g == rep.groups.end()) {
      rep.groups.push_back(ReportGroup{});
      g = rep.groups.end() - 1;
      g->name = r.group;
    }
    g->run_ids.push_back(r.id);
    if (r.first_success_rollouts >= 0) g->first_success_rollouts.push_back(r.first_success_rollouts);
    else if (r.has_success_metric) ++g->runs_without_success;
  }
  // Per group and checkpoint: Welford over the runs that reached it.
  for (ReportGroup& g : rep.groups) {
    std::map<double, std::vector<std::vector<double>>> at;  // rollouts → per run the values
    for (const RunOutcome& r : runs) {
      if (r.state != RunState::kFinished || r.group != g.name) continue;
      const auto col = [&](const std::string& name) {
        return static_cast<int>(std::find(r.columns.begin(), r.columns.end(), name) - r.columns.begin());
      };
      const int rollouts = col("rollouts");
      if (rollouts >= static_cast<int>(r.columns.size())) continue;
      for (const std::vector<double>& row : r.curve) {
        std::vector<double> v(nv, std::nan(""));
        for (std::size_t k = 0; k < nv; ++k) {
          const int c = col(rep.value_columns[k]);
          if (c < static_cast<int>(row.size())) v[k] = row[static_cast<std::size_t>(c)];
        }
        at[row[static_cast<std::size_t>(rollouts)]].push_back(std::move(v));
      }
    }
    for (const auto& [rollouts, values] : at) {
      Checkpoint cp;
      cp.rollouts = rollouts;
      cp.runs = static_cast<int>(values.size());
      cp.mean.assign(nv, std::nan(""));
      cp.stddev.assign(nv, std::nan(""));
      for (std::size_t k = 0; k < nv; ++k) {
        double mean = 0.0, m2 = 0.0;
        int n = 0;
        for (const std::vector<double>& v : values) {
          if (!std::isfinite(v[k])) continue;
          ++n;
          const double d = v[k] - mean;
          mean += d / n;
          m2 += d * (v[k] - mean);
        }
        if (n == 0) continue;
        cp.mean[k] = mean;
        cp.stddev[k] = n > 1 ? std::sqrt(m2 / (n - 1)) : 0.0;
      }
      g.checkpoints.push_back(std::move(cp));
    }
  }
  return rep;
}

void write_report(const fs::path& dir, const Report& rep, const std::string& title, std::string& plot_error) {
  fs::create_directories(dir);
  std::ostringstream csv;
  csv << "group,rollouts,runs";
  for (const std::string& c : rep.value_columns) csv << ',' << c << "_mean," << c << "_std";
  csv << '\n';
  for (const ReportGroup& g : rep.groups)
    for (const Checkpoint& cp : g.checkpoints) {
      csv << csv_field(g.name) << ',' << num(cp.rollouts) << ',' << cp.runs;
      for (std::size_t k = 0; k < rep.value_columns.size(); ++k) csv << ',' << num(cp.mean[k]) << ',' << num(cp.stddev[k]);
      csv << '\n';
    }
  store::write_file_atomically(dir / "report.csv", csv.str());

  std::ostringstream md;
  md << "# " << title << "\n\n"
     << rep.runs_total << " runs: " << (rep.runs_total - rep.not_merged.size()) << " finished and merged, "
     << rep.not_merged.size() << " not merged. Mean ± standard deviation over each group's runs at its last "
     << "checkpoint (report.csv has every checkpoint).\n\n| group | runs | rollouts |";
  for (const std::string& c : rep.value_columns) md << ' ' << c << " |";
  md << " first success (rollouts): median, worst | never |\n|---|---|---|";
  for (std::size_t k = 0; k < rep.value_columns.size(); ++k) md << "---|";
  md << "---|---|\n";
  for (const ReportGroup& g : rep.groups) {
    if (g.checkpoints.empty()) continue;
    const Checkpoint& last = g.checkpoints.back();
    md << "| " << g.name << " | " << last.runs << " | " << num(last.rollouts) << " |";
    for (std::size_t k = 0; k < rep.value_columns.size(); ++k)
      md << ' ' << short_num(last.mean[k]) << " ± " << short_num(last.stddev[k]) << " |";
    std::vector<double> fs_r = g.first_success_rollouts;
    std::sort(fs_r.begin(), fs_r.end());
    const bool any_metric = !fs_r.empty() || g.runs_without_success > 0;
    if (fs_r.empty()) md << " — |";
    else {
      const std::size_t n = fs_r.size();
      const double median = n % 2 ? fs_r[n / 2] : 0.5 * (fs_r[n / 2 - 1] + fs_r[n / 2]);
      md << ' ' << num(median) << ", " << num(fs_r.back()) << " |";
    }
    md << ' ' << (any_metric ? std::to_string(g.runs_without_success) : std::string("—")) << " |\n";
  }
  if (!rep.not_merged.empty()) {
    md << "\n## Runs not merged\n\n| run | state | folder | why |\n|---|---|---|---|\n";
    for (const RunOutcome& r : rep.not_merged)
      md << "| " << r.id << " | " << to_string(r.state) << " | " << r.folder.string() << " | " << r.problem << " |\n";
  }
  store::write_file_atomically(dir / "report.md", md.str());

  // report.png: eval_return mean ± std per group over rollouts (gnuplot's index blocks, one per group).
  plot_error.clear();
  if (rep.groups.empty() || rep.value_columns.empty()) {
    plot_error = "nothing finished to plot";
    return;
  }
  const fs::path data = dir / "report.dat";
  {
    std::ostringstream d;
    for (const ReportGroup& g : rep.groups) {
      for (const Checkpoint& cp : g.checkpoints) d << num(cp.rollouts) << ' ' << num(cp.mean[0]) << ' ' << num(cp.stddev[0]) << '\n';
      d << "\n\n";
    }
    store::write_file_atomically(data, d.str());
  }
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,520 font 'sans,10' noenhanced\n"
     << "set output " << store::gnuplot_quote((dir / "report.png").string()) << "\n"
     << "set title " << store::gnuplot_quote(title) << "\nset grid\nset key bottom right\n"
     << "set xlabel 'rollouts'\nset ylabel " << store::gnuplot_quote(rep.value_columns[0] + " (mean ± std over runs)") << "\n"
     << "set datafile missing 'nan'\nplot ";
  for (std::size_t i = 0; i < rep.groups.size(); ++i) {
    const std::string d = store::gnuplot_quote(data.string());
    gp << (i ? ", " : "") << d << " index " << i << " using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 noborder lc " << i + 1
       << " notitle, " << d << " index " << i << " using 1:2 with linespoints pt 7 ps 0.4 lc " << i + 1 << " title "
       << store::gnuplot_quote(rep.groups[i].name + " (" + std::to_string(rep.groups[i].run_ids.size()) + " runs)");
  }
  gp << "\n";
  store::run_gnuplot(dir / "report.gp", gp.str(), plot_error);
  std::error_code ignored;
  fs::remove(data, ignored);
}

}  // namespace lsps::run
