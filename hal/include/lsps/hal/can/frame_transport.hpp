// Where frames go in and out: one CAN interface (a PF_CAN raw socket) or, in tests, one end of a
// socketpair(AF_UNIX, SOCK_SEQPACKET) carrying struct can_frame datagrams. SocketCanBus and the
// drive emulator run unchanged over either, so the bus logic is unit-tested without kernel CAN.
//
// send/receive are non-blocking, allocation-free and never throw (RT path).
#pragma once

#include <cstdint>

#include "lsps/hal/can/frame.hpp"

namespace lsps::hal::can {

enum class IoResult : std::uint8_t {
  kOk = 0,
  kWouldBlock,  // EAGAIN: socket buffer full (send) or nothing pending (receive)
  kNoBuffer,    // ENOBUFS: the interface's TX queue is full (send); retry later in the cycle
  kClosed,      // the peer went away (socketpair) or the socket is not open
  kError,       // any other errno (see last_errno())
};

// Receive filter applied before frames reach the caller: either the kernel's CAN_RAW_FILTER (raw
// sockets) or the same rule evaluated in user space (socketpair), so both behave alike.
struct ReceiveFilter {
  static constexpr int kMaxIds = 32;
  bool accept_all_ids = false;  // true: no id filter (unknown ids reach the caller and are counted)
  int id_count = 0;
  std::uint32_t ids[kMaxIds] = {};  // 11-bit ids; data and remote frames with these ids pass
  std::uint32_t error_mask = 0;     // CAN_ERR_* classes of error frames to deliver (0: none)

  // The kernel's rule (can_rcv_filter / raw_rcv): error frames by class, others by id.
  bool passes(const Frame& f) const noexcept;
};

class FrameTransport {
 public:
  virtual ~FrameTransport() = default;
  virtual bool is_open() const noexcept = 0;
  virtual int fd() const noexcept = 0;  // for poll
  virtual IoResult send(const Frame& f) noexcept = 0;
  // One pending frame and its kernel receive time (CLOCK_REALTIME ns, SO_TIMESTAMP).
  virtual IoResult receive(Frame& f, std::int64_t& stamp_realtime_ns) noexcept = 0;
  // Set-up time only. Returns false (errno in last_errno()) if the filter could not be installed.
  virtual bool set_filter(const ReceiveFilter& filter) noexcept = 0;
  virtual int last_errno() const noexcept = 0;
  // Frames the kernel dropped because this socket's receive queue was full (SO_RXQ_OVFL; 0 where
  // the transport cannot tell). Cumulative since open.
  virtual std::uint32_t kernel_drops() const noexcept = 0;
  virtual const char* name() const noexcept = 0;  // interface name for logs ("vcan0", "pair0")
};

}  // namespace lsps::hal::can
