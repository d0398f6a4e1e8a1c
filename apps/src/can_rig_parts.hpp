// What every CAN rig of the command shares (arm-ik and nao-stand with backend can): the joints
// opened through hal::can::MitJointBus, and its counters for summary.json. Internal to apps/src
// (built only with hal).
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lsps/hal/can/mit_joint_bus.hpp"

namespace lsps::apps {

// Opens `iface` and maps joints 0..joints-1 to node ids first_node_id + j on it (replies on the
// host id 0). The returned bus keeps its socket and codec alive. The run activates the bus (enable
// frames) right before its RT thread starts. Throws std::runtime_error with hal's reason.
inline std::shared_ptr<hal::can::SocketCanBus> open_can_joints(const std::string& iface, int first_node_id, int joints) {
  auto owner = std::make_shared<hal::can::MitJointBus>();
  if (const char* err = owner->open(iface.c_str(), {joints, first_node_id, 0}))
    throw std::runtime_error("CAN interface " + iface + ": " + err);
  return std::shared_ptr<hal::can::SocketCanBus>(owner, &owner->bus());
}

// summary.json's "bus" section (read after the RT thread stopped): the HIL tests check from it that
// every command was answered and nothing was dropped, late or stale.
inline std::vector<std::pair<std::string, std::uint64_t>> can_bus_counters(const hal::can::SocketCanBus& b) {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const hal::can::CounterField& f : hal::can::counter_fields(b)) out.emplace_back(f.name, f.value);
  return out;
}

}  // namespace lsps::apps
