#include "lsps/hal/can/mit_joint_bus.hpp"

#include <cerrno>

namespace lsps::hal::can {

const char* MitJointBus::open(const char* ifname, const MitJointMap& map, const SocketCanBusConfig& bus_config) noexcept {
  if (socket_.is_open()) return "MitJointBus: already open";
  if (bus_config.interfaces != 1) return "MitJointBus: one interface only (bus_config.interfaces must be 1)";
  if (map.joints < 1 || map.joints > kMaxJoints) return "CAN joint map: joints must be in [1, hal::kMaxJoints]";
  if (map.first_node_id < 1 || map.first_node_id + map.joints - 1 > 255)
    return "CAN joint map: node ids first_node_id .. first_node_id + joints - 1 must lie in 1 .. 255";
  MitCodecConfig cc;
  cc.joints = map.joints;
  for (int j = 0; j < map.joints; ++j) {
    JointAddress& a = cc.joint[static_cast<std::size_t>(j)].address;
    a.interface = 0;
    a.node_id = static_cast<std::uint8_t>(map.first_node_id + j);
    a.reply_can_id = map.reply_can_id;
  }
  // The map first: a bad one is the caller's to fix whatever the machine has.
  if (const char* err = codec_.configure(cc)) return err;
  if (!socket_.open(ifname)) {
    switch (socket_.last_errno()) {
      case EAFNOSUPPORT:
      case EPROTONOSUPPORT:
        return "this kernel has no SocketCAN (socket(PF_CAN) failed; modprobe can-raw, or use a kernel with CAN)";
      case ENODEV:
        return "no such CAN interface (e.g. ip link add dev vcan0 type vcan && ip link set up vcan0)";
      default:
        return "cannot open the CAN interface (does it exist and is it up?)";
    }
  }
  FrameTransport* transports[1] = {&socket_};
  if (const char* err = bus_.init(bus_config, codec_, transports)) {
    socket_.close();
    return err;
  }
  return nullptr;
}

std::array<CounterField, kCounterFields> counter_fields(const SocketCanBus& b) noexcept {
  const BusCounters& c = b.counters();
  std::uint64_t error_frames = 0, error_passive = 0, bus_off = 0, kernel_drops = 0;
  for (int i = 0; i < b.interfaces(); ++i) {
    error_frames += b.health(i).errors.error_frames;
    error_passive += b.health(i).errors.error_passive;
    bus_off += b.health(i).errors.bus_off;
    kernel_drops += b.kernel_drops(i);
  }
  return {{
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
      {"error_frames", error_frames},
      {"error_passive", error_passive},
      {"bus_off", bus_off},
      {"stale_joint_cycles", c.stale_joint_cycles},
      {"faults_raised", c.faults_raised},
      {"partial_cycles", c.partial_cycles},
      {"timeout_cycles", c.timeout_cycles},
      {"read_budget_exhausted", c.read_budget_exhausted},
      {"kernel_drops", kernel_drops},
  }};
}

}  // namespace lsps::hal::can
