// hal::can::MitJointBus: the usual set-up of a robot on one SocketCAN interface in one owner — a raw
// CAN socket bound to the interface, the MIT codec with joints 0..N−1 on consecutive node ids, and
// the SocketCanBus over the two. The bus refers to the socket and the codec, so the three are kept
// together here and the owner is neither copied nor moved: hold it in a std::shared_ptr and hand
// the bus on with the aliasing constructor, std::shared_ptr<SocketCanBus>(owner, &owner->bus()),
// which keeps the socket and the codec alive as long as anyone holds the bus.
//
// counter_fields(bus) names every counter of a SocketCanBus (and of its interfaces' error frames)
// for a run's summary or a log line, in a fixed-size array: it neither allocates nor locks.
#pragma once

#include <array>
#include <cstdint>

#include "lsps/hal/can/frame_socket.hpp"
#include "lsps/hal/can/mit_codec.hpp"
#include "lsps/hal/can/socketcan_bus.hpp"

namespace lsps::hal::can {

// Joint j is the drive with node id first_node_id + j; every drive replies on reply_can_id (the
// MIT protocol's host id; the reply carries the drive's id in its first byte).
struct MitJointMap {
  int joints = 0;
  int first_node_id = 1;
  std::uint32_t reply_can_id = 0;
};

class MitJointBus {
 public:
  MitJointBus() = default;
  MitJointBus(const MitJointBus&) = delete;
  MitJointBus& operator=(const MitJointBus&) = delete;

  // Set-up (not RT): opens `ifname`, configures the codec from `map` (MitCodec's default ranges)
  // and initialises the bus. Returns nullptr, or a static message that says what failed: the
  // kernel has no CAN, no such interface, a bad joint map (node ids past 255 included), or the
  // bus's own set-up. Call it once.
  const char* open(const char* ifname, const MitJointMap& map, const SocketCanBusConfig& bus_config = {}) noexcept;

  SocketCanBus& bus() noexcept { return bus_; }
  const SocketCanBus& bus() const noexcept { return bus_; }
  const RawCanSocket& socket() const noexcept { return socket_; }

 private:
  RawCanSocket socket_;
  MitCodec codec_;
  SocketCanBus bus_;
};

struct CounterField {
  const char* name;
  std::uint64_t value;
};

// BusCounters (but polls and send_retries, which count work, not events), then the error-frame
// counters of every interface summed (error_frames, error_passive, bus_off), then the frames the
// kernel dropped on all interfaces. Read from the RT thread, or after it stopped.
inline constexpr int kCounterFields = 29;
std::array<CounterField, kCounterFields> counter_fields(const SocketCanBus& bus) noexcept;

}  // namespace lsps::hal::can
