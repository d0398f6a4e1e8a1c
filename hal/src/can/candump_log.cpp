#include "lsps/hal/can/candump_log.hpp"

#include <chrono>
#include <cstring>

namespace lsps::hal::can {

namespace {
constexpr char kHex[] = "0123456789ABCDEF";

std::size_t put_hex(char* p, std::uint32_t v, int digits) noexcept {
  for (int i = digits - 1; i >= 0; --i) {
    p[i] = kHex[v & 0xFU];
    v >>= 4;
  }
  return static_cast<std::size_t>(digits);
}
}  // namespace

std::size_t format_candump_line(char* buf, std::size_t cap, const Frame& f,
                                std::int64_t stamp_realtime_ns, const char* iface) noexcept {
  // Longest line: "(" 10+ "." 6 ") " IFNAMSIZ " " 8 "#" 16 "\n" well under 96 characters.
  if (cap < 96) return 0;
  const std::int64_t sec = stamp_realtime_ns / 1'000'000'000;
  const std::int64_t usec = (stamp_realtime_ns % 1'000'000'000) / 1000;
  int n = std::snprintf(buf, cap, "(%010lld.%06lld) %.15s ", static_cast<long long>(sec),
                        static_cast<long long>(usec), iface);
  if (n < 0) return 0;
  std::size_t len = static_cast<std::size_t>(n);
  if (is_error_frame(f)) {
    len += put_hex(buf + len, f.can_id & (CAN_ERR_MASK | CAN_ERR_FLAG), 8);
  } else if (is_extended_frame(f)) {
    len += put_hex(buf + len, f.can_id & CAN_EFF_MASK, 8);
  } else {
    len += put_hex(buf + len, f.can_id & CAN_SFF_MASK, 3);
  }
  buf[len++] = '#';
  const int dlc = f.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : f.len;
  if (is_remote_frame(f)) {
    buf[len++] = 'R';
    if (dlc > 0) buf[len++] = kHex[dlc];
  } else {
    for (int i = 0; i < dlc; ++i) {
      buf[len++] = kHex[f.data[i] >> 4];
      buf[len++] = kHex[f.data[i] & 0xFU];
    }
  }
  buf[len++] = '\n';
  buf[len] = '\0';
  return len;
}

CandumpLog::CandumpLog() : queue_(std::make_unique<rt::SpscQueue<Entry, kQueueSlots>>()) {}

CandumpLog::~CandumpLog() { close(); }

const char* CandumpLog::open(const char* path, const char* const* iface_names, int interfaces,
                             bool append) {
  close();
  if (interfaces < 1 || interfaces > kMaxInterfaces) return "CandumpLog: interfaces must be in [1, 4]";
  file_ = std::fopen(path, append ? "a" : "w");
  if (file_ == nullptr) return "CandumpLog: cannot open the log file";
  interfaces_ = interfaces;
  for (int i = 0; i < interfaces; ++i) {
    std::strncpy(names_[i], iface_names[i], sizeof names_[i] - 1);
    names_[i][sizeof names_[i] - 1] = '\0';
  }
  stop_.store(false, std::memory_order_relaxed);
  writer_ = std::thread([this] { writer_loop(); });
  return nullptr;
}

void CandumpLog::on_frame(int iface, const Frame& f, std::int64_t stamp_realtime_ns, bool) noexcept {
  Entry* slot = queue_->try_claim();
  if (slot == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  slot->frame = f;
  slot->stamp_realtime_ns = stamp_realtime_ns;
  slot->iface = iface;
  queue_->publish();
}

bool CandumpLog::write_pending() {
  bool any = false;
  char line[128];
  while (Entry* e = queue_->try_peek()) {
    const char* name = (e->iface >= 0 && e->iface < interfaces_) ? names_[e->iface] : "can?";
    const std::size_t len = format_candump_line(line, sizeof line, e->frame, e->stamp_realtime_ns, name);
    queue_->release();
    if (len == 0 || std::fwrite(line, 1, len, file_) != len) {
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    } else {
      written_.fetch_add(1, std::memory_order_relaxed);
    }
    any = true;
  }
  return any;
}

void CandumpLog::writer_loop() {
  while (!stop_.load(std::memory_order_acquire)) {
    if (!write_pending()) {
      std::fflush(file_);  // idle: what was logged is on disk
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  write_pending();
  std::fflush(file_);
}

void CandumpLog::close() {
  if (writer_.joinable()) {
    stop_.store(true, std::memory_order_release);
    writer_.join();
  }
  if (file_ != nullptr) {
    if (std::fclose(file_) != 0) write_errors_.fetch_add(1, std::memory_order_relaxed);
    file_ = nullptr;
  }
}

}  // namespace lsps::hal::can
