#include "lsps/run/sweep.hpp"

#include <cctype>
#include <charconv>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "lsps/learner/store/gnuplot.hpp"

namespace lsps::run {
namespace {

namespace fs = std::filesystem;
using learner::store::shell_quote;

[[noreturn]] void fail(const std::string& origin, const std::string& what) { throw SweepError(origin + ": " + what); }

std::string at(const std::string& origin, const toml::node& n) {
  return origin + ":" + std::to_string(n.source().begin.line);
}

// A TOML value as the text of a "--set key=value" (shortest round-trip for floats).
std::string value_text(const toml::node& n, const std::string& where) {
  if (auto s = n.as_string()) return s->get();
  if (auto i = n.as_integer()) return std::to_string(i->get());
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  if (auto f = n.as_floating_point()) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, f->get());
    std::string t(buf, r.ptr);
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";  // stays a float in TOML
    return t;
  }
  throw SweepError(where + ": an axis value must be a string, a number or a bool");
}

// Flattens [axes] (quoted dotted keys and nested tables alike) into (key, values) in key order.
void collect_axes(const toml::table& t, const std::string& prefix, const std::string& origin,
                  std::vector<std::pair<std::string, std::vector<std::string>>>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      collect_axes(*sub, key, origin, out);
      continue;
    }
    const toml::array* values = v.as_array();
    if (values == nullptr || values->empty())
      throw SweepError(at(origin, v) + ": axis '" + key + "' must be a non-empty array of values");
    std::vector<std::string> texts;
    std::set<std::string> seen;
    for (const toml::node& x : *values) {
      std::string text = value_text(x, at(origin, x));
      if (!seen.insert(text).second) throw SweepError(at(origin, x) + ": axis '" + key + "' repeats the value " + text);
      texts.push_back(std::move(text));
    }
    if (key.find('.') == std::string::npos)
      throw SweepError(at(origin, v) + ": axis '" + key + "' is not a setting key (section.name, e.g. run.algorithm)");
    if (key == "run.seed" || key == "run.output")
      throw SweepError(at(origin, v) + ": '" + key + "' is the sweep's own (seeds = [...], out = \"...\")");
    out.emplace_back(key, std::move(texts));
  }
}

std::string last_part(const std::string& key) { return key.substr(key.rfind('.') + 1); }

// A folder-name-safe form of a value: letters, digits, '.', '+' and '-' stay, anything else is '_'.
std::string safe(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-') ? c : '_';
  return out.empty() ? "_" : out;
}

}  // namespace

std::string SweepRun::group() const {
  std::string g;
  for (const auto& [k, v] : assignment) g += (g.empty() ? "" : " ") + last_part(k) + "=" + v;
  return g.empty() ? "all" : g;
}

Sweep parse_sweep(const std::string& text, const std::string& origin, const fs::path& base_dir) {
  toml::table t;
  try {
    t = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw SweepError(origin + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  Sweep s;
  s.manifest = origin;
  const std::set<std::string> known{"out", "config", "seeds", "set", "axes"};
  for (const auto& [k, v] : t)
    if (!known.count(std::string(k.str())))
      throw SweepError(at(origin, v) + ": unknown key '" + std::string(k.str()) + "' (out, config, seeds, set, [axes])");
  const auto rel = [&](const std::string& p) { return fs::path(p).is_absolute() ? fs::path(p) : base_dir / p; };

  const toml::node* out = t.get("out");
  if (out == nullptr || !out->is_string() || out->as_string()->get().empty()) fail(origin, "out = \"<folder>\" is required");
  s.out = rel(out->as_string()->get());
  if (const toml::node* c = t.get("config")) {
    if (!c->is_string()) throw SweepError(at(origin, *c) + ": config must be a path");
    s.config = rel(c->as_string()->get());
  }
  if (const toml::node* set = t.get("set")) {
    const toml::array* a = set->as_array();
    if (a == nullptr) throw SweepError(at(origin, *set) + ": set must be an array of \"key=value\"");
    for (const toml::node& x : *a) {
      if (!x.is_string() || x.as_string()->get().find('=') == std::string::npos)
        throw SweepError(at(origin, x) + ": each entry of set is \"section.key=value\"");
      const std::string& o = x.as_string()->get();
      if (o.rfind("run.seed=", 0) == 0 || o.rfind("run.output=", 0) == 0)
        throw SweepError(at(origin, x) + ": run.seed and run.output are the sweep's own (seeds, out)");
      s.sets.push_back(o);
    }
  }
  const toml::node* seeds = t.get("seeds");
  if (seeds == nullptr) fail(origin, "seeds = [...] (or { from = A, to = B }) is required");
  if (const toml::array* a = seeds->as_array()) {
    for (const toml::node& x : *a) {
      if (!x.is_integer()) throw SweepError(at(origin, x) + ": a seed is an integer");
      s.seeds.push_back(x.as_integer()->get());
    }
  } else if (const toml::table* r = seeds->as_table()) {
    const auto from = (*r)["from"].value<std::int64_t>(), to = (*r)["to"].value<std::int64_t>();
    if (!from || !to || *to < *from || *to - *from > 100000)
      throw SweepError(at(origin, *seeds) + ": seeds = { from = A, to = B } with integers A <= B");
    for (std::int64_t k = *from; k <= *to; ++k) s.seeds.push_back(k);
  } else {
    throw SweepError(at(origin, *seeds) + ": seeds is an array of integers or { from = A, to = B }");
  }
  if (s.seeds.empty()) fail(origin, "seeds is empty");
  if (std::set<std::int64_t>(s.seeds.begin(), s.seeds.end()).size() != s.seeds.size()) fail(origin, "seeds repeat");
  if (const toml::node* axes = t.get("axes")) {
    const toml::table* a = axes->as_table();
    if (a == nullptr) throw SweepError(at(origin, *axes) + ": axes must be a table ([axes])");
    collect_axes(*a, "", origin, s.axes);
  }

  // Names of the axes in run IDs: the key's last part, or the whole key where two share it.
  std::vector<std::string> names;
  for (const auto& [k, v] : s.axes) {
    int same = 0;
    for (const auto& [k2, v2] : s.axes) same += last_part(k2) == last_part(k);
    names.push_back(same > 1 ? safe(k) : last_part(k));
  }
  std::size_t combos = 1;
  for (const auto& [k, v] : s.axes) {
    combos *= v.size();
    if (combos > 1000000) fail(origin, "more than a million runs");
  }
  for (std::size_t c = 0; c < combos; ++c) {
    std::vector<std::pair<std::string, std::string>> assignment;
    std::size_t rest = c;
    std::vector<std::size_t> pick(s.axes.size());
    for (std::size_t a = s.axes.size(); a-- > 0;) {
      pick[a] = rest % s.axes[a].second.size();
      rest /= s.axes[a].second.size();
    }
    std::string stem;
    for (std::size_t a = 0; a < s.axes.size(); ++a) {
      const std::string& v = s.axes[a].second[pick[a]];
      assignment.emplace_back(s.axes[a].first, v);
      stem += names[a] + "-" + safe(v) + "_";
    }
    for (std::int64_t seed : s.seeds) {
      SweepRun r;
      r.index = s.runs.size();
      r.seed = seed;
      r.assignment = assignment;
      r.id = stem + "seed-" + std::to_string(seed);
      r.overrides = s.sets;
      for (const auto& [k, v] : assignment) r.overrides.push_back(k + "=" + v);
      r.folder = s.out / r.id;
      s.runs.push_back(std::move(r));
    }
  }
  std::set<std::string> ids;
  for (const SweepRun& r : s.runs)
    if (!ids.insert(r.id).second) fail(origin, "two runs would share the folder " + r.id + " (values that differ only in characters a folder name cannot hold)");
  return s;
}

Sweep load_sweep(const fs::path& manifest) {
  std::ifstream f(manifest);
  if (!f) throw SweepError(manifest.string() + ": cannot read the sweep manifest");
  std::stringstream ss;
  ss << f.rdbuf();
  const fs::path base = manifest.has_parent_path() ? manifest.parent_path() : fs::path(".");
  return parse_sweep(ss.str(), manifest.string(), base);
}

std::string train_command(const Sweep& sweep, const SweepRun& run, const std::string& lsps) {
  std::string cmd = shell_quote(lsps) + " train";
  if (!sweep.config.empty()) cmd += " --config " + shell_quote(sweep.config.string());
  for (const std::string& o : run.overrides) cmd += " --set " + shell_quote(o);
  cmd += " --seed " + std::to_string(run.seed) + " --out " + shell_quote(run.folder.string()) + " --quiet";
  return cmd;
}

std::string slurm_script(const Sweep& sweep, const std::string& lsps) {
  std::ostringstream s;
  const fs::path logs = sweep.out / "slurm";
  s << "#!/bin/bash\n"
    << "# One task of the sweep " << sweep.manifest.string() << " per array index (" << sweep.runs.size() << " runs).\n"
    << "#SBATCH --job-name=lsps-sweep\n"
    << "#SBATCH --array=0-" << (sweep.runs.empty() ? 0 : sweep.runs.size() - 1) << "\n"
    << "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << (logs / "%A_%a.out").string() << "\n"
    << "set -euo pipefail\n"
    << "mkdir -p " << shell_quote(logs.string()) << "\n"
    << "exec " << shell_quote(lsps) << " sweep " << shell_quote(fs::absolute(sweep.manifest).string())
    << " --index \"$SLURM_ARRAY_TASK_ID\"\n";
  return s.str();
}

}  // namespace lsps::run
