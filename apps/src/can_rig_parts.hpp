// Pieces every CAN rig shares (arm-ik and nao-stand with backend can): the socket and MIT codec the
// bus refers to, and the bus's counters for summary.json. Internal to apps/src (built only with hal).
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

namespace lsps::apps {

// The CAN side of a run: one raw socket and the MIT codec, owned by the rig (the bus refers to them).
struct CanParts {
  hal::can::RawCanSocket socket;
  hal::can::MitCodec codec;
};

// Opens `iface` and maps joints 0..joints-1 to node ids first_node_id + j on it (replies on the
// host id 0). The run activates the bus (enable frames) right before its RT thread starts.
// Throws std::runtime_error with a clear message.
inline std::shared_ptr<hal::can::SocketCanBus> open_can_joints(const std::string& iface, int first_node_id, int joints,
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
  auto bus = std::make_shared<hal::can::SocketCanBus>();
  hal::can::SocketCanBusConfig bc;
  bc.interfaces = 1;
  hal::can::FrameTransport* transports[1] = {&parts.socket};
  if (const char* err = bus->init(bc, parts.codec, transports)) throw std::runtime_error(std::string("SocketCAN bus: ") + err);
  return bus;
}

// The bus's counters for summary.json's "bus" section (read after the RT thread stopped): the HIL
// tests check from them that every command was answered and nothing was dropped, late or stale.
inline std::vector<std::pair<std::string, std::uint64_t>> can_bus_counters(const hal::can::SocketCanBus& b) {
  const hal::can::BusCounters& c = b.counters();
  return {
      {"cycles", c.cycles},
      {"repeated_reads", c.repeated_reads},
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
      {"wrong_length", c.wrong_length},
      {"unknown_id", c.unknown_id},
      {"unknown_drive", c.unknown_drive},
      {"remote_frames", c.remote_frames},
      {"extended_frames", c.extended_frames},
      {"error_frames", b.health(0).errors.error_frames},
      {"error_passive", b.health(0).errors.error_passive},
      {"bus_off", b.health(0).errors.bus_off},
      {"stale_joint_cycles", c.stale_joint_cycles},
      {"faults_raised", c.faults_raised},
      {"partial_cycles", c.partial_cycles},
      {"timeout_cycles", c.timeout_cycles},
      {"kernel_drops", b.kernel_drops(0)},
  };
}

}  // namespace lsps::apps
