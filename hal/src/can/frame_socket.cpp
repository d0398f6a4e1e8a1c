#include "lsps/hal/can/frame_socket.hpp"

#include <fcntl.h>
#include <linux/can/raw.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <time.h>

#include <cerrno>
#include <cstring>

namespace lsps::hal::can {

bool ReceiveFilter::passes(const Frame& f) const noexcept {
  if (is_error_frame(f)) return (f.can_id & CAN_ERR_MASK & error_mask) != 0;
  if (accept_all_ids) return true;
  // Kernel filter semantics with mask CAN_SFF_MASK | CAN_EFF_FLAG: 11-bit id must match and the
  // frame must not be extended; the RTR bit is not in the mask, so remote frames pass (and are
  // counted by the decoder).
  if (is_extended_frame(f)) return false;
  for (int k = 0; k < id_count; ++k)
    if (standard_id(f) == ids[k]) return true;
  return false;
}

FrameSocket::~FrameSocket() { close(); }

void FrameSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool FrameSocket::adopt(int fd, const char* name) noexcept {
  close();
  fd_ = fd;
  std::strncpy(name_, name, IFNAMSIZ - 1);
  name_[IFNAMSIZ - 1] = '\0';
  const int flags = ::fcntl(fd_, F_GETFL, 0);
  const int on = 1;
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) < 0 ||
      ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) {
    errno_ = errno;
    close();
    return false;
  }
  // Receive-queue overflow counter in every message (CAN raw sockets; AF_UNIX ignores it).
  ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
  drops_ = 0;
  return true;
}

IoResult FrameSocket::send(const Frame& f) noexcept {
  if (fd_ < 0) return IoResult::kClosed;
  for (;;) {
    const ssize_t n = ::send(fd_, &f, sizeof f, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof f)) return IoResult::kOk;
    if (n >= 0) {
      errno_ = EMSGSIZE;
      return IoResult::kError;
    }
    errno_ = errno;
    if (errno_ == EINTR) continue;
    if (errno_ == EAGAIN || errno_ == EWOULDBLOCK) return IoResult::kWouldBlock;
    if (errno_ == ENOBUFS) return IoResult::kNoBuffer;
    if (errno_ == EPIPE || errno_ == ECONNRESET || errno_ == ENOTCONN) return IoResult::kClosed;
    return IoResult::kError;
  }
}

IoResult FrameSocket::receive(Frame& f, std::int64_t& stamp_realtime_ns) noexcept {
  if (fd_ < 0) return IoResult::kClosed;
  for (;;) {
    iovec iov{&f, sizeof f};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      errno_ = errno;
      if (errno_ == EINTR) continue;
      if (errno_ == EAGAIN || errno_ == EWOULDBLOCK) return IoResult::kWouldBlock;
      if (errno_ == ECONNRESET) return IoResult::kClosed;
      return IoResult::kError;
    }
    if (n == 0) return IoResult::kClosed;  // SOCK_SEQPACKET: the peer closed its end
    if (n != static_cast<ssize_t>(sizeof f) || (msg.msg_flags & MSG_TRUNC) != 0) {
      // CAN FD frames (72 bytes) or garbage on the test pair: not a classic frame.
      errno_ = EMSGSIZE;
      return IoResult::kError;
    }
    stamp_realtime_ns = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
        timeval tv;
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        stamp_realtime_ns = static_cast<std::int64_t>(tv.tv_sec) * 1'000'000'000 +
                            static_cast<std::int64_t>(tv.tv_usec) * 1000;
      } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::memcpy(&drops_, CMSG_DATA(c), sizeof drops_);
      }
    }
    if (stamp_realtime_ns == 0) {
      timespec ts;
      ::clock_gettime(CLOCK_REALTIME, &ts);
      stamp_realtime_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    }
    if (software_filter() && !filter_.passes(f)) continue;  // as the kernel filter would drop it
    return IoResult::kOk;
  }
}

bool RawCanSocket::open(const char* ifname) noexcept {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    errno_ = errno;
    return false;
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    errno_ = errno;
    ::close(fd);
    return false;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    errno_ = errno;
    ::close(fd);
    return false;
  }
  return adopt(fd, ifname);
}

bool RawCanSocket::set_filter(const ReceiveFilter& filter) noexcept {
  if (fd_ < 0) return false;
  filter_ = filter;
  can_filter rules[ReceiveFilter::kMaxIds];
  int n = 0;
  if (filter.accept_all_ids) {
    rules[n++] = can_filter{0, 0};  // mask 0: every id
  } else {
    for (int k = 0; k < filter.id_count && k < ReceiveFilter::kMaxIds; ++k)
      rules[n++] = can_filter{filter.ids[k], CAN_SFF_MASK | CAN_EFF_FLAG};
  }
  // n == 0 installs an empty filter list: no data frames at all (only error frames, if masked).
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, n > 0 ? rules : nullptr,
                   static_cast<socklen_t>(n * sizeof(can_filter))) < 0) {
    errno_ = errno;
    return false;
  }
  const can_err_mask_t mask = filter.error_mask & CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) {
    errno_ = errno;
    return false;
  }
  return true;
}

bool RawCanSocket::set_send_buffer(int bytes) noexcept {
  if (fd_ < 0) return false;
  if (bytes > 0 && ::setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes) < 0) {
    errno_ = errno;
    return false;
  }
  return true;
}

bool SeqpacketFrameSocket::make_pair(SeqpacketFrameSocket& a, const char* name_a,
                                     SeqpacketFrameSocket& b, const char* name_b,
                                     int sndbuf_bytes) noexcept {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds) < 0) {
    a.errno_ = b.errno_ = errno;
    return false;
  }
  if (sndbuf_bytes > 0) {
    ::setsockopt(fds[0], SOL_SOCKET, SO_SNDBUF, &sndbuf_bytes, sizeof sndbuf_bytes);
    ::setsockopt(fds[1], SOL_SOCKET, SO_SNDBUF, &sndbuf_bytes, sizeof sndbuf_bytes);
  }
  if (!a.adopt(fds[0], name_a)) {
    ::close(fds[1]);
    return false;
  }
  if (!b.adopt(fds[1], name_b)) {
    a.close();
    return false;
  }
  // Until a filter is set, pass everything (like a fresh CAN_RAW socket's default filter).
  a.filter_.accept_all_ids = b.filter_.accept_all_ids = true;
  return true;
}

bool SeqpacketFrameSocket::set_filter(const ReceiveFilter& filter) noexcept {
  filter_ = filter;
  return fd_ >= 0;
}

bool kernel_has_can() noexcept {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

}  // namespace lsps::hal::can
