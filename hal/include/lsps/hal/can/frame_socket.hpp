// The two concrete transports: RawCanSocket (PF_CAN, SOCK_RAW, CAN_RAW bound to a named interface)
// and SeqpacketFrameSocket (one end of socketpair(AF_UNIX, SOCK_SEQPACKET), for tests). Both are
// RAII owners of a non-blocking fd with SO_TIMESTAMP enabled and share the datagram I/O code.
#pragma once

#include <net/if.h>

#include "lsps/hal/can/frame_transport.hpp"

namespace lsps::hal::can {

class FrameSocket : public FrameTransport {
 public:
  FrameSocket() = default;
  ~FrameSocket() override;
  FrameSocket(const FrameSocket&) = delete;
  FrameSocket& operator=(const FrameSocket&) = delete;

  bool is_open() const noexcept override { return fd_ >= 0; }
  int fd() const noexcept override { return fd_; }
  IoResult send(const Frame& f) noexcept override;
  IoResult receive(Frame& f, std::int64_t& stamp_realtime_ns) noexcept override;
  int last_errno() const noexcept override { return errno_; }
  std::uint32_t kernel_drops() const noexcept override { return drops_; }
  const char* name() const noexcept override { return name_; }
  void close() noexcept;

 protected:
  // Takes ownership of fd: makes it non-blocking and turns on SO_TIMESTAMP.
  bool adopt(int fd, const char* name) noexcept;
  virtual bool software_filter() const noexcept { return false; }
  int fd_ = -1;
  int errno_ = 0;
  std::uint32_t drops_ = 0;
  char name_[IFNAMSIZ] = {};
  ReceiveFilter filter_{};
};

class RawCanSocket final : public FrameSocket {
 public:
  // socket(PF_CAN, SOCK_RAW, CAN_RAW), bound to `ifname`. False (errno kept) when the kernel has no
  // CAN (EAFNOSUPPORT) or the interface does not exist (ENODEV).
  bool open(const char* ifname) noexcept;
  // Installs CAN_RAW_FILTER and CAN_RAW_ERR_FILTER in the kernel.
  bool set_filter(const ReceiveFilter& filter) noexcept override;
  // Socket send buffer (SO_SNDBUF) for experiments with EAGAIN; 0 keeps the default.
  bool set_send_buffer(int bytes) noexcept;
};

class SeqpacketFrameSocket final : public FrameSocket {
 public:
  // Creates both ends of a socketpair(AF_UNIX, SOCK_SEQPACKET). `sndbuf_bytes` > 0 shrinks the
  // send buffers so tests can provoke EAGAIN.
  static bool make_pair(SeqpacketFrameSocket& a, const char* name_a, SeqpacketFrameSocket& b,
                        const char* name_b, int sndbuf_bytes = 0) noexcept;
  bool set_filter(const ReceiveFilter& filter) noexcept override;

 protected:
  bool software_filter() const noexcept override { return true; }
};

// True when this kernel can open a PF_CAN raw socket at all.
bool kernel_has_can() noexcept;

}  // namespace lsps::hal::can
