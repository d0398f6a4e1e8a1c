// lsps_fw_check <report.txt> <tolerance>: runs the firmware scenario on the host (same seed, same
// parameters, same code) in float and in double, parses the chip's report (report.hpp; values as
// IEEE-754 float bits "0x........" or as decimals) and requires, line by line, the same records and
// integers and every value within |chip - host| <= tolerance * max(1, |host|). Also requires that the
// scenario exercised what it is meant to (an aborted episode, completed ones, clamps).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "report.hpp"
#include "scenario.hpp"

namespace {

struct Line {
  std::string tag;
  std::vector<long> integers;
  std::vector<double> values;
};

// How many integer fields lead each record (the rest are scalar values); -1: unknown tag.
int leading_integers(const std::string& tag) {
  if (tag == "lsps-fw" || tag == "rollout") return 5;
  if (tag == "a" || tag == "q" || tag == "stack") return 2;
  if (tag == "r") return 1;
  if (tag == "counters") return 11;
  if (tag == "end") return 0;
  return -1;
}

struct HostWriter {
  std::vector<Line> lines;
  void begin(const char* tag) { lines.push_back(Line{tag, {}, {}}); }
  void value(double v) { lines.back().values.push_back(v); }
  void integer(long v) { lines.back().integers.push_back(v); }
  void end() {}
};

template <class Scalar>
bool run_host(std::vector<Line>& out) {
  using Cap = lsps::fw::FirmwareCapacity<Scalar>;
  auto scenario = std::make_unique<lsps::fw::Scenario<Cap>>();
  auto learner = std::make_unique<lsps::fw::LearnerSide<Cap>>();
  HostWriter writer;
  lsps::fw::RolloutPrinter<Cap, HostWriter> printer{writer};
  writer.begin("lsps-fw");
  for (const int n : {lsps::fw::kJoints, lsps::fw::kFeatures, lsps::fw::kLatent, lsps::fw::kSteps,
                      lsps::fw::kEpisodes})
    writer.integer(n);
  if (!lsps::rt::ok(scenario->setup(*learner)) || !lsps::rt::ok(scenario->run(*learner, printer))) return false;
  printer.counters(scenario->executor.counters());
  writer.begin("end");
  out = std::move(writer.lines);
  return true;
}

bool parse_value(const std::string& token, double& v) {
  char* end = nullptr;
  if (token.size() == 10 && token.compare(0, 2, "0x") == 0) {
    const auto bits = static_cast<std::uint32_t>(std::strtoul(token.c_str() + 2, &end, 16));
    float f = 0.0f;
    std::memcpy(&f, &bits, sizeof f);
    v = f;
  } else {
    v = std::strtod(token.c_str(), &end);
  }
  return end != nullptr && *end == '\0';
}

bool parse_report(const char* path, std::vector<Line>& out, long& stack_used, long& stack_reserve) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "cannot read the report %s\n", path);
    return false;
  }
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    std::istringstream fields(text);
    Line line;
    fields >> line.tag;
    const int integers = leading_integers(line.tag);
    if (integers < 0) {
      std::fprintf(stderr, "report line %d: unknown record '%s'\n", number, text.c_str());
      return false;
    }
    std::string token;
    while (fields >> token) {
      if (static_cast<int>(line.integers.size()) < integers) {
        char* end = nullptr;
        line.integers.push_back(std::strtol(token.c_str(), &end, 10));
        if (*end != '\0') return std::fprintf(stderr, "report line %d: bad integer '%s'\n", number, token.c_str()), false;
      } else {
        double v = 0;
        if (!parse_value(token, v)) return std::fprintf(stderr, "report line %d: bad value '%s'\n", number, token.c_str()), false;
        line.values.push_back(v);
      }
    }
    if (static_cast<int>(line.integers.size()) != integers) {
      std::fprintf(stderr, "report line %d: expected %d integers: '%s'\n", number, integers, text.c_str());
      return false;
    }
    if (line.tag == "stack") {
      stack_used = line.integers[0];
      stack_reserve = line.integers[1];
      continue;  // the host has no such record
    }
    out.push_back(std::move(line));
  }
  return true;
}

struct Deviation {
  std::size_t values = 0;
  double max_abs = 0;
  double max_scaled = 0;  // |chip - host| / max(1, |host|)
};

bool compare(const std::vector<Line>& chip, const std::vector<Line>& host, double tolerance,
             const char* name, Deviation& dev) {
  if (chip.size() != host.size()) {
    std::fprintf(stderr, "%s: the chip reported %zu records, the host %zu\n", name, chip.size(), host.size());
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < chip.size(); ++i) {
    const Line& c = chip[i];
    const Line& h = host[i];
    if (c.tag != h.tag || c.integers != h.integers || c.values.size() != h.values.size()) {
      std::fprintf(stderr, "%s: record %zu differs in kind or integers (chip '%s', host '%s')\n", name, i,
                   c.tag.c_str(), h.tag.c_str());
      return false;
    }
    for (std::size_t k = 0; k < c.values.size(); ++k) {
      const double diff = std::fabs(c.values[k] - h.values[k]);
      const double scaled = diff / std::fmax(1.0, std::fabs(h.values[k]));
      ++dev.values;
      dev.max_abs = std::fmax(dev.max_abs, diff);
      dev.max_scaled = std::fmax(dev.max_scaled, scaled);
      if (!(scaled <= tolerance)) {
        if (ok)
          std::fprintf(stderr, "%s: record %zu ('%s'), value %zu: chip %.9g, host %.17g\n", name, i,
                       c.tag.c_str(), k, c.values[k], h.values[k]);
        ok = false;
      }
    }
  }
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <report.txt> <tolerance>\n", argv[0]);
    return 2;
  }
  const double tolerance = std::strtod(argv[2], nullptr);
  std::vector<Line> chip, host_double, host_float;
  long stack_used = -1, stack_reserve = -1;
  if (!parse_report(argv[1], chip, stack_used, stack_reserve)) return 1;
  if (!run_host<double>(host_double) || !run_host<float>(host_float)) {
    std::fprintf(stderr, "the host run of the scenario failed\n");
    return 1;
  }
  // The scenario must exercise the paths it is there for, else matching proves little.
  const Line& counters = host_double[host_double.size() - 2];
  if (counters.tag != "counters" || counters.integers[3] < 1 || counters.integers[2] < 2 ||
      counters.integers[7] + counters.integers[8] < 1) {
    std::fprintf(stderr, "the scenario no longer aborts an episode, completes two, and clamps\n");
    return 1;
  }
  Deviation vs_double, vs_float;
  const bool ok_double = compare(chip, host_double, tolerance, "chip vs host double", vs_double);
  const bool ok_float = compare(chip, host_float, tolerance, "chip vs host float", vs_float);
  std::printf("records %zu, values %zu; tolerance %.3g of max(1, |host|)\n", chip.size(), vs_double.values, tolerance);
  std::printf("chip vs host double: max |diff| %.3g, max scaled %.3g\n", vs_double.max_abs, vs_double.max_scaled);
  std::printf("chip vs host float:  max |diff| %.3g, max scaled %.3g\n", vs_float.max_abs, vs_float.max_scaled);
  std::printf("executor counters (ticks started completed aborted late backpressure rejected pos_clamps "
              "vel_clamps nonfinite fault_ticks):");
  for (long n : counters.integers) std::printf(" %ld", n);
  std::printf("\nstack high-water %ld of %ld bytes reserved\n", stack_used, stack_reserve);
  if (stack_used < 0) {
    std::fprintf(stderr, "the report has no stack record\n");
    return 1;
  }
  return ok_double && ok_float ? 0 : 1;
}
