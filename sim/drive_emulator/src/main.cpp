// lsps-drive-emu: emulates MIT-mode drives on CAN interfaces (vcan in the VM bench, or real CAN).
//
//   lsps-drive-emu --map vcan0:1-13 --map vcan1:14-25 --mode lockstep --dt 0.001
//
// Joints are numbered in --map order; each drive answers on --reply-id (the host id, 0). Stops on
// SIGINT / SIGTERM and prints its counters as one JSON line on stderr (and to --stats-file).
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/sim/drive_emulator/drive_emulator.hpp"
#include "lsps/sim/drive_emulator/plant_factory.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct BusMap {
  std::string iface;
  int first = 0, last = 0;
};

bool parse_map(const std::string& text, BusMap& out, std::string& error) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0) {
    error = "--map wants IFACE:FIRST-LAST (e.g. vcan0:1-13), got '" + text + "'";
    return false;
  }
  out.iface = text.substr(0, colon);
  const std::string range = text.substr(colon + 1);
  const auto dash = range.find('-');
  try {
    out.first = std::stoi(range.substr(0, dash));
    out.last = dash == std::string::npos ? out.first : std::stoi(range.substr(dash + 1));
  } catch (...) {
    error = "--map: node range is not numeric in '" + text + "'";
    return false;
  }
  if (out.first < 1 || out.last > 255 || out.first > out.last) {
    error = "--map: node ids must be 1..255 and FIRST <= LAST in '" + text + "'";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lsps-drive-emu: MIT-mode drives emulated on CAN interfaces"};
  std::vector<std::string> maps;
  std::string mode = "lockstep", plant_name = "damped-inertia", ready_file, stats_file;
  double dt_s = 0.001, timeout_ms = -1.0, max_runtime_s = 0.0;  // timeout_ms < 0: the mode's default
  int reply_id = 0;
  bool start_enabled = false;
  lsps::sim::PlantOptions plant_options;
  app.add_option("--map", maps, "IFACE:FIRST-LAST drive node ids on an interface (repeatable)")->required();
  app.add_option("--mode", mode, "lockstep or realtime")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--dt", dt_s, "plant step per cycle (lockstep) or tick (realtime), seconds");
  app.add_option("--timeout-ms", timeout_ms, "drive-side command timeout (0: off; default 100 realtime, off lockstep)");
  app.add_option("--reply-id", reply_id, "CAN id the drives answer on (host id)")->check(CLI::Range(0, 0x7FF));
  app.add_flag("--enabled", start_enabled, "drives start enabled (default: wait for the enable frame)");
  app.add_option("--plant", plant_name, "plant behind the drives");
  bool reset_on_disable = false;
  app.add_flag("--reset-on-disable", reset_on_disable,
               "reset the plant when every drive has been disabled (simulated episodes)");
  bool sensor_frames = false;
  int sensor_id = static_cast<int>(lsps::sim::sensor::kDefaultBaseId);
  app.add_flag("--sensor-frames", sensor_frames,
               "after each lockstep step send the plant's task sensors (4 frames at --sensor-id + 0..3 on the "
               "first interface) and accept the plant-reset frame at --sensor-id + 0x0F");
  app.add_option("--sensor-id", sensor_id, "base CAN id of the sensor frames")->check(CLI::Range(0x100, 0x7F0));
  app.add_option("--inertia", plant_options.inertia_kg_m2, "damped-inertia: kg m^2 per joint");
  app.add_option("--damping", plant_options.damping_Nm_s_per_rad, "damped-inertia: N m s/rad per joint");
  app.add_option("--initial-position", plant_options.initial_position_rad, "initial joint position, rad");
  app.add_option("--model", plant_options.model_file, "model file for plants that need one");
  app.add_option("--ready-file", ready_file, "written once the sockets are bound");
  app.add_option("--stats-file", stats_file, "counters as JSON at exit");
  app.add_option("--max-runtime", max_runtime_s, "exit after this many seconds (0: run until signalled)");
  CLI11_PARSE(app, argc, argv);

  std::vector<BusMap> buses;
  for (const std::string& m : maps) {
    BusMap b;
    std::string error;
    if (!parse_map(m, b, error)) {
      std::fprintf(stderr, "lsps-drive-emu: %s\n", error.c_str());
      return 2;
    }
    buses.push_back(b);
  }
  lsps::sim::DriveEmulatorConfig config;
  config.mode = mode == "realtime" ? lsps::sim::EmulatorMode::kRealtime : lsps::sim::EmulatorMode::kLockstep;
  config.dt_s = dt_s;
  // Lockstep default: no watchdog. The plant only advances on commands, so a silent controller
  // already freezes it; a wall-clock watchdog would only fire when the controller is slow (a
  // learner update, a slow VM), which lockstep promises to tolerate, and silently disable the
  // drives mid-run (seen in the VM HIL test: 96 % of the commands then went to disabled drives).
  if (timeout_ms < 0.0) timeout_ms = config.mode == lsps::sim::EmulatorMode::kRealtime ? 100.0 : 0.0;
  config.command_timeout_ns = static_cast<std::int64_t>(timeout_ms * 1e6);
  config.start_enabled = start_enabled;
  config.reset_plant_when_all_disabled = reset_on_disable;
  config.sensor_frames = sensor_frames;
  config.sensor_base_id = static_cast<std::uint32_t>(sensor_id);
  std::vector<std::string> ifaces;
  for (const BusMap& b : buses) {
    int iface = -1;
    for (std::size_t i = 0; i < ifaces.size(); ++i)
      if (ifaces[i] == b.iface) iface = static_cast<int>(i);
    if (iface < 0) {
      ifaces.push_back(b.iface);
      iface = static_cast<int>(ifaces.size()) - 1;
    }
    for (int node = b.first; node <= b.last; ++node) {
      if (config.drives >= lsps::hal::kMaxJoints || iface >= lsps::hal::can::kMaxInterfaces) {
        std::fprintf(stderr, "lsps-drive-emu: at most %d drives on %d interfaces\n", lsps::hal::kMaxJoints,
                     lsps::hal::can::kMaxInterfaces);
        return 2;
      }
      lsps::sim::EmulatedDrive& d = config.drive[config.drives++];
      d.address.interface = iface;
      d.address.node_id = static_cast<std::uint8_t>(node);
      d.address.reply_can_id = static_cast<std::uint32_t>(reply_id);
    }
  }
  config.interfaces = static_cast<int>(ifaces.size());

  plant_options.joints = config.drives;
  plant_options.dt_s = dt_s;
  std::string error;
  std::unique_ptr<lsps::sim::Plant> plant = lsps::sim::make_plant(plant_name, plant_options, error);
  if (!plant) {
    std::fprintf(stderr, "lsps-drive-emu: %s\n", error.c_str());
    return 2;
  }
  std::vector<lsps::hal::can::RawCanSocket> sockets(ifaces.size());
  lsps::hal::can::FrameTransport* transports[lsps::hal::can::kMaxInterfaces] = {};
  for (std::size_t i = 0; i < ifaces.size(); ++i) {
    if (!sockets[i].open(ifaces[i].c_str())) {
      std::fprintf(stderr, "lsps-drive-emu: cannot open CAN interface %s: %s\n", ifaces[i].c_str(),
                   std::strerror(sockets[i].last_errno()));
      return 1;
    }
    transports[i] = &sockets[i];
  }
  lsps::sim::DriveEmulator emulator;
  if (const char* msg = emulator.init(config, *plant, transports)) {
    std::fprintf(stderr, "lsps-drive-emu: %s\n", msg);
    return 2;
  }
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  if (!ready_file.empty()) std::ofstream(ready_file) << getpid() << "\n";

  const std::int64_t start_ns = lsps::hal::monotonic_ns();
  while (!g_stop.load() && !emulator.closed()) {
    // The loop of DriveEmulator::run(), here so --max-runtime and signals are honoured.
    emulator.service(lsps::hal::monotonic_ns());
    pollfd fds[lsps::hal::can::kMaxInterfaces];
    for (std::size_t i = 0; i < ifaces.size(); ++i) fds[i] = pollfd{sockets[i].fd(), POLLIN, 0};
    ::poll(fds, static_cast<nfds_t>(ifaces.size()), 1);
    if (max_runtime_s > 0 && lsps::hal::monotonic_ns() - start_ns > static_cast<std::int64_t>(max_runtime_s * 1e9))
      break;
  }
  const auto& c = emulator.counters();
  char json[1024];
  std::snprintf(json, sizeof json,
                "{\"frames_received\":%llu,\"commands\":%llu,\"commands_while_disabled\":%llu,"
                "\"enables\":%llu,\"disables\":%llu,\"zeroes\":%llu,\"replies_sent\":%llu,"
                "\"reply_send_failures\":%llu,\"foreign_frames\":%llu,\"malformed_frames\":%llu,"
                "\"timeouts\":%llu,\"plant_steps\":%llu,\"early_cycles\":%llu,\"plant_resets\":%llu,"
                "\"reset_frames\":%llu,\"sensor_frames_sent\":%llu,\"sensor_send_failures\":%llu,\"skipped_ms\":%.3f}",
                (unsigned long long)c.frames_received, (unsigned long long)c.commands,
                (unsigned long long)c.commands_while_disabled, (unsigned long long)c.enables,
                (unsigned long long)c.disables, (unsigned long long)c.zeroes,
                (unsigned long long)c.replies_sent, (unsigned long long)c.reply_send_failures,
                (unsigned long long)c.foreign_frames, (unsigned long long)c.malformed_frames,
                (unsigned long long)c.timeouts, (unsigned long long)c.plant_steps,
                (unsigned long long)c.early_cycles, (unsigned long long)c.plant_resets,
                (unsigned long long)c.reset_frames, (unsigned long long)c.sensor_frames_sent,
                (unsigned long long)c.sensor_send_failures,
                static_cast<double>(c.skipped_ns) / 1e6);
  std::fprintf(stderr, "lsps-drive-emu: %s\n", json);
  if (!stats_file.empty()) std::ofstream(stats_file) << json << "\n";
  return 0;
}
