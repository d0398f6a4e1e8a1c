// Pieces every CAN rig shares (arm-ik and nao-stand with backend can): the socket and MIT codec
// the bus refers to, the enabling probe in front of SocketCanBus, and its counters for
// summary.json. Internal to apps/src (built only with hal).
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/mit_codec.hpp"
#include "lsps/hal/can/socketcan_bus.hpp"
#include "lsps/hal/joint_bus.hpp"

namespace lsps::apps {

// The CAN side of a run: one raw socket and the MIT codec, owned by the rig (the bus refers to them).
struct CanParts {
  hal::can::RawCanSocket socket;
  hal::can::MitCodec codec;
};

// SocketCanBus counts as a cycle's answer only replies to frames sent in that cycle, so a read()
// without a write() before it (the silent-bus check at start, then the RT loop's first tick) would
// wait for its deadline and count every joint stale. Such a read sends the enable frame first
// (drives answer it with their state): it is the liveness probe, and it enables the drives right
// before the first command, so a drive-side command watchdog (100 ms on lsps-drive-emu and the
// mini-cheetah firmware) cannot disable them in the gap between the rig's set-up and the RT
// thread's start (seconds in a slow VM). After that the RT loop alternates write/read.
class EnablingCanBus final : public hal::JointBus {
 public:
  int joints() const noexcept override { return bus.joints(); }
  hal::BusStatus write(const hal::JointCommand& cmd) noexcept override {
    written_ = true;
    return bus.write(cmd);
  }
  hal::BusStatus read(hal::JointState& state, std::int64_t deadline_ns) noexcept override {
    if (!written_) {
      bus.send_special(hal::can::SpecialCommand::kEnable, -1);
      ++enable_probes;
    }
    written_ = false;
    return bus.read(state, deadline_ns);
  }
  hal::can::SocketCanBus bus;
  std::uint64_t enable_probes = 0;

 private:
  bool written_ = false;
};

// Opens `iface` and maps joints 0..joints-1 to node ids first_node_id + j on it (replies on the
// host id 0): the bus behind the enabling probe. Throws std::runtime_error with a clear message.
inline std::unique_ptr<EnablingCanBus> open_can_joints(const std::string& iface, int first_node_id, int joints,
                                                       CanParts& parts) {
  if (!parts.socket.open(iface.c_str()))
    throw std::runtime_error("cannot open CAN interface " + iface +
                             " (does it exist and is it up? e.g. ip link add dev vcan0 type vcan && ip link set up vcan0)");
  hal::can::MitCodecConfig cc;
  cc.joints = joints;
  for (int j = 0; j < joints; ++j) {
    auto& jc = cc.joint[static_cast<std::size_t>(j)];
    jc.address.interface = 0;
    jc.address.node_id = static_cast<std::uint8_t>(first_node_id + j);
    jc.address.reply_can_id = 0;
  }
  if (const char* err = parts.codec.configure(cc)) throw std::runtime_error(std::string("CAN joint map: ") + err);
  auto bus = std::make_unique<EnablingCanBus>();
  hal::can::SocketCanBusConfig bc;
  bc.interfaces = 1;
  hal::can::FrameTransport* transports[1] = {&parts.socket};
  if (const char* err = bus->bus.init(bc, parts.codec, transports))
    throw std::runtime_error(std::string("SocketCAN bus: ") + err);
  return bus;
}

// The bus's counters for summary.json's "bus" section (read after the RT thread stopped): the HIL
// tests check from them that every command was answered and nothing was dropped, late or stale.
inline std::vector<std::pair<std::string, std::uint64_t>> can_bus_counters(const EnablingCanBus& b) {
  const hal::can::BusCounters& c = b.bus.counters();
  return {
      {"cycles", c.cycles},
      {"enable_probes", b.enable_probes},
      {"frames_sent", c.frames_sent},
      {"frames_received", c.frames_received},
      {"replies", c.replies},
      {"duplicate_replies", c.duplicate_replies},
      {"late_replies", c.late_replies},
      {"send_would_block", c.send_would_block},
      {"send_no_buffer", c.send_no_buffer},
      {"send_dropped", c.send_dropped},
      {"send_superseded", c.send_superseded},
      {"send_errors", c.send_errors},
      {"receive_errors", c.receive_errors},
      {"rejected_commands", c.rejected_commands},
      {"malformed", c.malformed()},
      {"stale_joint_cycles", c.stale_joint_cycles},
      {"faults_raised", c.faults_raised},
      {"partial_cycles", c.partial_cycles},
      {"timeout_cycles", c.timeout_cycles},
      {"kernel_drops", b.bus.kernel_drops(0)},
  };
}

}  // namespace lsps::apps
