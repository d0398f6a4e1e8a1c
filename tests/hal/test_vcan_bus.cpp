// SocketCanBus on real SocketCAN (vcan0, vcan1) against lsps-drive-emu running as its own process,
// with can-utils as the independent peer: candump records the wire and the frames are checked
// against the protocol spec with bit arithmetic written here (not the codec's); cansend injects
// malformed and error frames. Run by the VM bench (tests/vm/run-vm.sh), or directly on a host
// that has vcan. Figures (round trip, frames/s) go to stdout lines starting with "FIGURE".
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "lsps/hal/can/candump_log.hpp"
#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/mit_codec.hpp"
#include "lsps/hal/can/mit_joint_bus.hpp"
#include "lsps/hal/can/socketcan_bus.hpp"
#include "lsps/hal/clock.hpp"
#include "lsps/rt/executor.hpp"

extern char** environ;

namespace {

namespace can = lsps::hal::can;
using lsps::hal::BusStatus;
using lsps::hal::JointCommand;
using lsps::hal::JointState;
using lsps::hal::JointStatus;
using lsps::hal::monotonic_ns;

std::string tmp_dir() {
  const char* d = std::getenv("LSPS_VCAN_TMP");
  return d ? d : "/tmp";
}

// A child process (sh -c "exec ..."), killed and reaped by the destructor.
struct Child {
  pid_t pid = -1;
  explicit Child(const std::string& command) {
    const std::string cmd = "exec " + command;
    char* argv[] = {const_cast<char*>("sh"), const_cast<char*>("-c"), const_cast<char*>(cmd.c_str()), nullptr};
    if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv, environ) != 0) pid = -1;
  }
  int stop(int sig = SIGINT) {
    if (pid < 0) return -1;
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    pid = -1;
    return status;
  }
  ~Child() { stop(SIGKILL); }
};

bool wait_for_file(const std::string& path, double seconds) {
  const std::int64_t end = monotonic_ns() + static_cast<std::int64_t>(seconds * 1e9);
  while (monotonic_ns() < end) {
    if (std::ifstream(path).good()) return true;
    ::usleep(10000);
  }
  return false;
}

int sh(const std::string& command) { return std::system(command.c_str()); }

struct Wire {
  std::string iface;
  std::uint32_t id = 0;
  bool rtr = false, eff = false, err = false;
  std::vector<std::uint8_t> data;
};

// Parses candump -L lines: "(sec.usec) iface ID#DATA".
std::vector<Wire> read_candump(const std::string& path, int* drop_reports = nullptr) {
  std::vector<Wire> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("DROPCOUNT", 0) == 0 && drop_reports != nullptr) ++*drop_reports;
    if (line.empty() || line[0] != '(') continue;
    std::istringstream fields(line);
    std::string stamp, iface, frame;
    if (!(fields >> stamp >> iface >> frame)) continue;
    Wire w;
    w.iface = iface;
    const auto hash = frame.find('#');
    const std::string id = frame.substr(0, hash);
    w.id = static_cast<std::uint32_t>(std::stoul(id, nullptr, 16));
    w.eff = id.size() == 8;
    w.err = w.eff && (w.id & CAN_ERR_FLAG);
    const std::string data = frame.substr(hash + 1);
    if (!data.empty() && data[0] == 'R') {
      w.rtr = true;
    } else {
      for (std::size_t i = 0; i + 1 < data.size(); i += 2)
        w.data.push_back(static_cast<std::uint8_t>(std::stoul(data.substr(i, 2), nullptr, 16)));
    }
    out.push_back(w);
  }
  return out;
}

// The field codes of an MIT command, by the README's layout (independent of mit_protocol.cpp).
struct Fields { unsigned p, v, kp, kd, t; };
Fields spec_command(const std::vector<std::uint8_t>& d) {
  return {unsigned(d[0]) * 256 + d[1], unsigned(d[2]) * 16 + (d[3] >> 4), (d[3] & 15U) * 256 + d[4],
          unsigned(d[5]) * 16 + (d[6] >> 4), (d[6] & 15U) * 256 + d[7]};
}
unsigned spec_code(double x, double lo, double hi, int bits) {
  const double top = std::pow(2.0, bits) - 1;
  x = std::min(std::max(x, lo), hi);
  return static_cast<unsigned>(std::floor((x - lo) / (hi - lo) * top + 0.5));
}

// 25 joints: 13 on vcan0 (nodes 1..13), 12 on vcan1 (nodes 1..12).
constexpr int kJoints = 25;
can::JointAddress address_of(int j) {
  return j < 13 ? can::JointAddress{0, static_cast<std::uint8_t>(j + 1), 0}
                : can::JointAddress{1, static_cast<std::uint8_t>(j - 12), 0};
}

struct VcanBench {
  can::RawCanSocket sockets[2];
  can::MitCodec codec;
  can::SocketCanBus bus;
  JointCommand cmd;
  JointState state;
  explicit VcanBench(int joints = kJoints, bool accept_all_ids = false, int stale_to_fault = 2) {
    for (int i = 0; i < 2; ++i)
      EXPECT_TRUE(sockets[i].open(i == 0 ? "vcan0" : "vcan1")) << std::strerror(sockets[i].last_errno());
    can::MitCodecConfig cc;
    cc.joints = joints;
    for (int j = 0; j < joints; ++j) cc.joint[j].address = address_of(j);
    EXPECT_EQ(codec.configure(cc), nullptr);
    can::SocketCanBusConfig bc;
    bc.interfaces = 2;
    bc.accept_all_ids = accept_all_ids;
    bc.stale_cycles_to_fault = stale_to_fault;
    can::FrameTransport* t[2] = {&sockets[0], &sockets[1]};
    EXPECT_EQ(bus.init(bc, codec, t), nullptr);
    cmd.joints = joints;
  }
  void set_all(double q, double kp, double kd) {
    for (int j = 0; j < cmd.joints; ++j) {
      cmd.joint[j].position_rad = q;
      cmd.joint[j].velocity_rad_s = 0;
      cmd.joint[j].kp_Nm_per_rad = kp;
      cmd.joint[j].kd_Nm_s_per_rad = kd;
      cmd.joint[j].torque_ff_Nm = 0;
    }
  }
  BusStatus cycle(std::int64_t budget_ns = 500'000'000) {
    bus.write(cmd);
    return bus.read(state, monotonic_ns() + budget_ns);
  }
};

std::string emulator(const std::string& mode, const std::string& ready, int joints = kJoints) {
  std::ostringstream s;
  s << LSPS_DRIVE_EMU << " --map vcan0:1-" << std::min(joints, 13);
  if (joints > 13) s << " --map vcan1:1-" << joints - 13;
  s << " --mode " << mode << " --timeout-ms 10000 --ready-file " << ready;
  return s.str();
}

void figure(const std::string& line) {
  std::printf("FIGURE %s\n", line.c_str());
  if (const char* f = std::getenv("LSPS_VM_FIGURES")) std::ofstream(f, std::ios::app) << line << "\n";
}

}  // namespace

TEST(Vcan, KernelHasCanAndTheInterfacesExist) {
  ASSERT_TRUE(can::kernel_has_can()) << "socket(PF_CAN) failed: run inside the VM bench";
  can::RawCanSocket s;
  ASSERT_TRUE(s.open("vcan0"));
  ASSERT_TRUE(s.open("vcan1"));
  EXPECT_FALSE(s.open("vcan9")) << "a missing interface is an error";
}

TEST(Vcan, ClosedLoopWithTheEmulatorAndTheWireMatchesTheSpec) {
  const std::string dir = tmp_dir(), ready = dir + "/emu1.ready", wire = dir + "/wire1.log",
                    ours = dir + "/ours1.log";
  std::remove(ready.c_str());
  // A big receive buffer so the (emulated, slow) candump keeps every frame; -d reports any drop.
  Child dump("candump -L -d -r 16777216 vcan0 vcan1 > " + wire);
  Child emu(emulator("lockstep", ready));
  ASSERT_TRUE(wait_for_file(ready, 10.0));
  ::usleep(300000);  // candump bound
  VcanBench b;
  can::CandumpLog log;
  const char* names[2] = {"vcan0", "vcan1"};
  ASSERT_EQ(log.open(ours.c_str(), names, 2), nullptr);
  b.bus.set_tap(&log);
  ASSERT_EQ(b.bus.send_special(can::SpecialCommand::kEnable), BusStatus::kOk);
  ::usleep(100000);
  b.set_all(0.5, 20.0, 0.5);
  const int cycles = 300;
  int ok = 0;
  for (int k = 0; k < cycles; ++k) ok += b.cycle() == BusStatus::kOk;
  EXPECT_EQ(ok, cycles);
  for (int j = 0; j < kJoints; ++j) {
    EXPECT_EQ(b.state.status[j], JointStatus::kOk);
    EXPECT_NEAR(b.state.position_rad[j], 0.5, 3e-3) << j;
  }
  ::usleep(200000);
  log.close();
  dump.stop();
  // The wire, as candump saw it.
  int candump_drops = 0;
  const std::vector<Wire> frames = read_candump(wire, &candump_drops);
  ASSERT_EQ(candump_drops, 0) << "candump itself lost frames: the wire record is incomplete";
  std::map<std::string, int> commands, replies, enables;
  const unsigned p = spec_code(0.5, -12.5, 12.5, 16), v = spec_code(0, -65, 65, 12),
                 kp = spec_code(20, 0, 500, 12), kd = spec_code(0.5, 0, 5, 12), t = spec_code(0, -18, 18, 12);
  int spec_violations = 0;
  for (const Wire& w : frames) {
    ASSERT_FALSE(w.eff || w.rtr || w.err);
    if (w.id != 0) {  // controller -> drive
      ASSERT_EQ(w.data.size(), 8U) << "command frames have DLC 8";
      const std::string key = w.iface + ":" + std::to_string(w.id);
      if (std::all_of(w.data.begin(), w.data.begin() + 7, [](std::uint8_t x) { return x == 0xFF; }) &&
          w.data[7] == 0xFC) {
        ++enables[key];
        continue;
      }
      const Fields f = spec_command(w.data);
      spec_violations += !(f.p == p && f.v == v && f.kp == kp && f.kd == kd && f.t == t);
      ++commands[key];
    } else {  // drive -> controller
      ASSERT_EQ(w.data.size(), 6U) << "replies have DLC 6";
      ++replies[w.iface + ":" + std::to_string(w.data[0])];
    }
  }
  EXPECT_EQ(spec_violations, 0);
  ASSERT_EQ(commands.size(), static_cast<std::size_t>(kJoints));
  for (int j = 0; j < kJoints; ++j) {
    const can::JointAddress a = address_of(j);
    const std::string key = std::string(a.interface ? "vcan1" : "vcan0") + ":" + std::to_string(a.node_id);
    EXPECT_EQ(commands[key], cycles) << key;
    EXPECT_EQ(enables[key], 1) << key;
    EXPECT_EQ(replies[key], cycles + 1) << key << ": one reply per command and per enable";
  }
  // Our own log holds exactly the wire's frames: per interface and direction the same sequence
  // (the interleaving of TX and RX differs: we log RX when we drain it).
  const std::vector<Wire> logged = read_candump(ours);
  ASSERT_EQ(logged.size(), frames.size());
  std::map<std::string, std::vector<std::string>> seq_wire, seq_ours;
  auto key = [](const Wire& w) {
    std::ostringstream s;
    s << std::hex << w.id << "#";
    for (auto x : w.data) s << int(x) << ".";
    return s.str();
  };
  auto stream = [](const Wire& w) { return w.iface + (w.id == 0 ? " rx" : " tx"); };
  for (const Wire& w : frames) seq_wire[stream(w)].push_back(key(w));
  for (const Wire& w : logged) seq_ours[stream(w)].push_back(key(w));
  EXPECT_EQ(seq_wire.size(), 4U);
  EXPECT_TRUE(seq_wire == seq_ours);
  emu.stop(SIGINT);
  EXPECT_EQ(log.dropped(), 0U);
}

// MitJointBus (the one-interface set-up lsps train's CAN rigs use) on vcan0 with node ids 5..7:
// the emulator answers only those ids, so every joint OK proves the map; counter_fields names
// what happened on the wire (the replies, a cansend frame of the wrong length, an error frame).
TEST(Vcan, MitJointBusOpensTheInterfaceWithItsNodeIdsAndNamesItsCounters) {
  can::MitJointBus missing;
  const char* err = missing.open("vcan9", {3, 5, 0});
  ASSERT_NE(err, nullptr);
  EXPECT_NE(std::string(err).find("no such CAN interface"), std::string::npos) << err;

  const std::string dir = tmp_dir(), ready = dir + "/emu-mjb.ready";
  std::remove(ready.c_str());
  Child emu(std::string(LSPS_DRIVE_EMU) + " --map vcan0:5-7 --mode lockstep --timeout-ms 10000 --ready-file " + ready);
  ASSERT_TRUE(wait_for_file(ready, 10.0));
  auto owner = std::make_shared<can::MitJointBus>();
  ASSERT_EQ(owner->open("vcan0", {3, 5, 0}), nullptr);
  std::shared_ptr<can::SocketCanBus> bus(owner, &owner->bus());
  owner.reset();  // the bus keeps its socket and codec alive
  ASSERT_EQ(bus->joints(), 3);
  ASSERT_EQ(bus->send_special(can::SpecialCommand::kEnable), BusStatus::kOk);
  JointCommand cmd;
  JointState state;
  cmd.joints = 3;
  for (int j = 0; j < 3; ++j) {
    cmd.joint[j].position_rad = 0.3;
    cmd.joint[j].kp_Nm_per_rad = 20.0;
    cmd.joint[j].kd_Nm_s_per_rad = 0.5;
  }
  const int cycles = 200;
  for (int k = 0; k < cycles; ++k) {
    ASSERT_EQ(bus->write(cmd), BusStatus::kOk);
    ASSERT_EQ(bus->read(state, monotonic_ns() + 500'000'000), BusStatus::kOk) << "cycle " << k;
  }
  EXPECT_TRUE(state.all_ok());
  EXPECT_NEAR(state.position_rad[2], 0.3, 2e-3) << "joint 2 is node 7 and it followed its command";
  ASSERT_EQ(sh("cansend vcan0 000#0102030405060708"), 0);  // the reply id with 8 bytes
  ASSERT_EQ(sh("cansend vcan0 20000040#0000000000000000"), 0);  // bus-off error frame
  ::usleep(100000);
  bus->write(cmd);
  bus->read(state, monotonic_ns() + 500'000'000);
  const auto f = can::counter_fields(*bus);
  auto value = [&f](const char* name) -> std::uint64_t {
    for (const auto& x : f)
      if (std::strcmp(x.name, name) == 0) return x.value;
    ADD_FAILURE() << name;
    return ~0ULL;
  };
  EXPECT_GE(value("replies"), cycles * 3U);
  EXPECT_EQ(value("wrong_length"), 1U);
  EXPECT_EQ(value("malformed"), 1U);
  EXPECT_EQ(value("error_frames"), 1U);
  EXPECT_EQ(value("bus_off"), 1U);
  EXPECT_EQ(value("kernel_drops"), 0U);
  emu.stop(SIGINT);
}

TEST(Vcan, CansendMalformedFramesAreCountedAndIgnored) {
  const std::string dir = tmp_dir(), ready = dir + "/emu2.ready";
  std::remove(ready.c_str());
  Child emu(emulator("lockstep", ready, 2));
  ASSERT_TRUE(wait_for_file(ready, 10.0));
  VcanBench counting(2, /*accept_all_ids=*/true);
  ASSERT_EQ(counting.bus.send_special(can::SpecialCommand::kEnable), BusStatus::kOk);
  counting.set_all(0.25, 20.0, 0.5);
  for (int k = 0; k < 300; ++k) ASSERT_EQ(counting.cycle(), BusStatus::kOk);
  EXPECT_NEAR(counting.state.position_rad[0], 0.25, 2e-3) << "settled before the injection";
  VcanBench filtered(2, /*accept_all_ids=*/false);  // a second controller's sockets, default filter
  const char* injections[] = {
      "000#0102030405060708",       // reply id, DLC 8
      "000#01",                     // reply id, DLC 1
      "000#630000000000",           // drive id 0x63: not mapped
      "123#112233",                 // unknown id
      "000#R",                      // remote frame on the reply id
      "00000000#010203040506",      // 29-bit id 0
      "20000004#0010000000000000",  // error frame: controller problem, RX error-passive
      "20000040#0000000000000000",  // error frame: bus-off
  };
  for (const char* f : injections) ASSERT_EQ(sh(std::string("cansend vcan0 ") + f), 0) << f;
  ::usleep(100000);
  // The injected frames are drained by the next cycles and must not disturb them.
  for (int k = 0; k < 5; ++k) EXPECT_EQ(counting.cycle(), BusStatus::kOk);
  EXPECT_NEAR(counting.state.position_rad[0], 0.25, 2e-3) << "the injected frames changed nothing";
  const auto& c = counting.bus.counters();
  EXPECT_EQ(c.wrong_length, 2U);
  EXPECT_EQ(c.unknown_drive, 1U);
  EXPECT_EQ(c.unknown_id, 1U);
  EXPECT_EQ(c.remote_frames, 1U);
  EXPECT_EQ(c.extended_frames, 1U);
  const can::InterfaceHealth& h = counting.bus.health(0);
  EXPECT_EQ(h.errors.error_frames, 2U);
  EXPECT_EQ(h.errors.error_passive, 1U);
  EXPECT_EQ(h.errors.bus_off, 1U);
  EXPECT_EQ(h.state, can::ControllerState::kBusOff);
  // The filtered socket saw the same traffic: the kernel filter dropped the unknown id and the
  // 29-bit frame; it still counts the malformed frames on the reply id.
  filtered.bus.write(filtered.cmd);  // drains what queued up on its sockets (as late/malformed)
  const auto& fc = filtered.bus.counters();
  EXPECT_EQ(fc.unknown_id, 0U);
  EXPECT_EQ(fc.extended_frames, 0U);
  EXPECT_EQ(fc.wrong_length, 2U);
  EXPECT_EQ(fc.remote_frames, 1U);
  EXPECT_EQ(filtered.bus.health(0).errors.error_frames, 2U);
  EXPECT_EQ(counting.bus.kernel_drops(0), 0U);
  EXPECT_EQ(filtered.bus.kernel_drops(0), 0U);
  emu.stop(SIGINT);
  std::printf("counting bus: malformed=%llu error_frames=%llu\n", (unsigned long long)c.malformed(),
              (unsigned long long)h.errors.error_frames);
}

namespace {
using Cap = lsps::rt::Capacity<double, 32, 4, 1, 512, 4, 4>;
using Exec = lsps::rt::Executor<Cap>;
}  // namespace

TEST(Vcan, StoppingTheEmulatorFaultsTheExecutorWithinTwoCycles) {
  const std::string dir = tmp_dir(), ready = dir + "/emu3.ready";
  std::remove(ready.c_str());
  Child emu(emulator("lockstep", ready));
  ASSERT_TRUE(wait_for_file(ready, 10.0));
  VcanBench b(kJoints, false, /*stale_to_fault=*/2);
  ASSERT_EQ(b.bus.send_special(can::SpecialCommand::kEnable), BusStatus::kOk);
  lsps::rt::ExecutorModel<Cap> model;
  lsps::rt::FeatureSettings fs;
  fs.features = 4;
  fs.steps = 500;
  // Lockstep, each cycle with a 300 ms reply deadline: under TCG software emulation on a shared
  // host one 25-joint cycle takes ~5-15 ms with occasional stalls of tens of ms, so a real-time
  // period would test the emulator's speed; the requirement is about cycles, which this counts.
  const double period_s = 0.01;
  const std::int64_t deadline_budget_ns = 300'000'000;
  ASSERT_EQ(model.init({kJoints, 4, 1}, fs, period_s), lsps::rt::Status::kOk);
  model.reset_mode = lsps::rt::ResetMode::kHoldLast;
  auto params = std::make_unique<Exec::ParamsChannel>();
  auto rollouts = std::make_unique<Exec::RolloutChannel>();
  auto exec = std::make_unique<Exec>();
  Cap::JointVector q_meas, q_cmd;
  q_meas.setZero(kJoints);
  q_cmd.setZero(kJoints);
  ASSERT_EQ(exec->init(model, *params, *rollouts, q_meas), lsps::rt::Status::kOk);
  auto* ep = params->try_claim();
  ep->resize(model.size);
  ep->episode_id = 7;
  ep->theta.setConstant(0.2);
  ASSERT_EQ(ep->plan_actions(model.features), lsps::rt::Status::kOk);
  params->publish();
  lsps::rt::NoReward<Cap> reward;
  b.set_all(0.0, 20.0, 0.5);
  const int kill_at = 30;
  int first_stale = -1, first_fault_tick = -1;
  for (int k = 0; k < kill_at + 4; ++k) {
    if (k == kill_at) emu.stop(SIGKILL);  // reaped before the next command goes out
    b.bus.write(b.cmd);
    b.bus.read(b.state, monotonic_ns() + deadline_budget_ns);
    bool all_stale = true;
    for (int j = 0; j < kJoints; ++j) all_stale = all_stale && b.state.status[j] != JointStatus::kOk;
    if (k < kill_at) {
      EXPECT_TRUE(b.state.all_ok()) << "cycle " << k << ": replies " << b.bus.counters().replies
                                    << ", late " << b.bus.counters().late_replies;
    } else if (all_stale && first_stale < 0) {
      first_stale = k;
    }
    for (int j = 0; j < kJoints; ++j) q_meas(j) = b.state.position_rad[j];
    const auto ts = exec->tick(q_meas, !b.state.any_fault(), reward, q_cmd);
    if (k >= kill_at && ts == lsps::rt::TickStatus::kFault && first_fault_tick < 0) first_fault_tick = k;
    for (int j = 0; j < kJoints; ++j) b.cmd.joint[j].position_rad = q_cmd(j);
  }
  EXPECT_EQ(first_stale, kill_at) << "the first cycle after the kill is stale";
  ASSERT_GE(first_fault_tick, kill_at);
  EXPECT_LE(first_fault_tick - kill_at + 1, 2) << "executor in the safe posture within 2 cycles";
  EXPECT_EQ(exec->phase(), lsps::rt::Phase::kFault);
  figure("stale_to_safe_posture_cycles=" + std::to_string(first_fault_tick - kill_at + 1));
}

TEST(Vcan, RoundTripAndSustainedFrameRate) {
  const std::string dir = tmp_dir(), ready = dir + "/emu4.ready";
  std::remove(ready.c_str());
  Child emu(emulator("realtime", ready));
  ASSERT_TRUE(wait_for_file(ready, 10.0));
  // Round trip: one joint, one command, wait for its reply; reply time is the kernel stamp.
  {
    VcanBench one(1);
    ASSERT_EQ(one.bus.send_special(can::SpecialCommand::kEnable), BusStatus::kOk);
    one.set_all(0.0, 5.0, 0.1);
    std::vector<double> rtt_us;
    for (int k = 0; k < 2000; ++k) {
      const std::int64_t t0 = monotonic_ns();
      one.bus.write(one.cmd);
      if (one.bus.read(one.state, t0 + 100'000'000) == BusStatus::kOk)
        rtt_us.push_back(static_cast<double>(one.bus.reply_stamp_ns(0) - t0) / 1e3);
    }
    ASSERT_GT(rtt_us.size(), 1900U);
    std::sort(rtt_us.begin(), rtt_us.end());
    const double median = rtt_us[rtt_us.size() / 2], p99 = rtt_us[rtt_us.size() * 99 / 100];
    figure("rtt_samples=" + std::to_string(rtt_us.size()));
    figure("rtt_median_us=" + std::to_string(median));
    figure("rtt_p99_us=" + std::to_string(p99));
    EXPECT_GT(median, 0.0);
  }
  // Sustained rate: 25 joints on two interfaces, cycles back to back for 2 s.
  VcanBench b;
  ASSERT_EQ(b.bus.send_special(can::SpecialCommand::kEnable), BusStatus::kOk);
  b.set_all(0.0, 5.0, 0.1);
  const std::int64_t t0 = monotonic_ns();
  int cycles = 0, ok = 0;
  while (monotonic_ns() - t0 < 2'000'000'000) {
    ok += b.cycle(100'000'000) == BusStatus::kOk;
    ++cycles;
  }
  const double seconds = static_cast<double>(monotonic_ns() - t0) / 1e9;
  const auto& c = b.bus.counters();
  const double fps = static_cast<double>(c.frames_sent + c.frames_received) / seconds;
  figure("sustained_cycles_per_s_25_joints=" + std::to_string(cycles / seconds));
  figure("sustained_frames_per_s=" + std::to_string(fps));
  figure("sustained_ok_cycles=" + std::to_string(ok) + "/" + std::to_string(cycles));
  EXPECT_EQ(c.send_dropped, 0U);
  EXPECT_GE(ok, cycles - 1);
  emu.stop(SIGINT);
}

TEST(Vcan, ReceiveQueueOverflowIsCountedNotSilent) {
  // A controller that stops reading while 3000 frames arrive: the kernel drops what does not fit
  // in the socket's receive buffer, and SO_RXQ_OVFL tells us exactly how many.
  VcanBench b(1);
  can::RawCanSocket sender;
  ASSERT_TRUE(sender.open("vcan0"));
  const int sent_total = 3000;
  int sent = 0;
  can::Frame f = can::make_frame(0x000, 6);
  f.data[0] = 0x42;  // unknown drive: counted, ignored
  while (sent < sent_total) {
    const can::IoResult r = sender.send(f);
    if (r == can::IoResult::kOk) {
      ++sent;
    } else {
      ASSERT_TRUE(r == can::IoResult::kWouldBlock || r == can::IoResult::kNoBuffer);
      ::usleep(100);
    }
  }
  b.bus.write(b.cmd);  // drains everything that was kept
  // The kernel reports the drop count with the next frame it queues after the drops.
  ASSERT_EQ(sender.send(f), can::IoResult::kOk);
  ::usleep(10000);
  b.bus.write(b.cmd);
  const auto received = b.bus.counters().frames_received;
  const auto dropped = b.bus.kernel_drops(0);
  figure("rx_overflow_kept=" + std::to_string(received) + " dropped=" + std::to_string(dropped));
  EXPECT_GT(dropped, 0U) << "3000 frames exceed the default receive buffer";
  EXPECT_EQ(received + dropped, static_cast<std::uint64_t>(sent_total + 1));
  EXPECT_EQ(b.bus.counters().unknown_drive, received);
}

TEST(Vcan, CanplayerReplaysOurLogOntoTheBus) {
  const std::string dir = tmp_dir(), ours = dir + "/replay-src.log", wire = dir + "/replay-wire.log";
  std::vector<can::Frame> frames;
  {
    can::CandumpLog log;
    const char* names[2] = {"vcan0", "vcan1"};
    ASSERT_EQ(log.open(ours.c_str(), names, 2), nullptr);
    for (int k = 0; k < 200; ++k) {
      can::Frame f = can::make_frame(static_cast<std::uint32_t>((k * 37) % 0x7FF), static_cast<std::uint8_t>(k % 9));
      for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(k + 3 * i);
      if (k % 50 == 7) f.can_id = 0x1ABCDE0 | CAN_EFF_FLAG;
      frames.push_back(f);
      log.on_frame(k % 2, f, lsps::hal::realtime_ns(), true);
    }
    log.close();
  }
  Child dump("candump -L -d -r 16777216 vcan0 vcan1 > " + wire);
  ::usleep(300000);
  ASSERT_EQ(sh("canplayer -I " + ours), 0);
  ::usleep(300000);
  dump.stop();
  int drops = 0;
  const std::vector<Wire> seen = read_candump(wire, &drops);
  ASSERT_EQ(drops, 0);
  ASSERT_EQ(seen.size(), frames.size());
  // candump reads each interface on its own socket: the order holds per interface.
  for (const char* iface : {"vcan0", "vcan1"}) {
    std::vector<const Wire*> got;
    std::vector<const can::Frame*> want;
    for (const Wire& w : seen)
      if (w.iface == iface) got.push_back(&w);
    for (std::size_t k = 0; k < frames.size(); ++k)
      if ((k % 2 ? "vcan1" : "vcan0") == std::string(iface)) want.push_back(&frames[k]);
    ASSERT_EQ(got.size(), want.size()) << iface;
    for (std::size_t k = 0; k < want.size(); ++k) {
      EXPECT_EQ(got[k]->id, want[k]->can_id & CAN_EFF_MASK) << iface << " " << k;
      EXPECT_EQ(got[k]->eff, (want[k]->can_id & CAN_EFF_FLAG) != 0) << iface << " " << k;
      ASSERT_EQ(got[k]->data.size(), want[k]->len) << iface << " " << k;
      for (int i = 0; i < want[k]->len; ++i) EXPECT_EQ(got[k]->data[i], want[k]->data[i]) << k;
    }
  }
}
