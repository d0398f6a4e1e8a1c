// hal::can::CandumpLog: the bus traffic in can-utils' candump log format (`candump -l`):
//
//   (1436509052.249713) vcan0 044#2A366C2BBA
//
// one line per frame: CLOCK_REALTIME seconds.microseconds, interface name, id#data (3 hex digits
// for 11-bit ids, 8 for 29-bit ids, 8 with the 0x20000000 flag for error frames, R for remote
// frames), so `log2long`, `log2asc` and `canplayer` read and replay it.
//
// The RT thread only calls on_frame(), which copies the frame into a lock-free SPSC queue
// (rt::SpscQueue); a writer thread formats and writes the lines. A full queue drops the frame and
// counts it: the RT thread never waits for the disk.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <thread>

#include "lsps/hal/can/frame_tap.hpp"
#include "lsps/rt/spsc_queue.hpp"

namespace lsps::hal::can {

// Formats one line (with '\n') into buf; returns its length (0 if cap is too small).
std::size_t format_candump_line(char* buf, std::size_t cap, const Frame& f,
                                std::int64_t stamp_realtime_ns, const char* iface) noexcept;

class CandumpLog final : public FrameTap {
 public:
  static constexpr std::size_t kQueueSlots = 8192;

  CandumpLog();
  ~CandumpLog() override;
  CandumpLog(const CandumpLog&) = delete;
  CandumpLog& operator=(const CandumpLog&) = delete;

  // Opens (truncates, or appends) `path` and starts the writer thread. `iface_names[i]` names bus
  // interface i in the log. Not RT. Returns nullptr or a message.
  const char* open(const char* path, const char* const* iface_names, int interfaces,
                   bool append = false);
  // RT side: queue the frame (or count it dropped).
  void on_frame(int iface, const Frame& f, std::int64_t stamp_realtime_ns, bool tx) noexcept override;
  // Writes everything still queued, flushes, closes the file, joins the writer.
  void close();

  std::uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t write_errors() const noexcept { return write_errors_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    Frame frame;
    std::int64_t stamp_realtime_ns;
    int iface;
  };
  void writer_loop();
  bool write_pending();

  std::unique_ptr<rt::SpscQueue<Entry, kQueueSlots>> queue_;
  std::FILE* file_ = nullptr;
  char names_[kMaxInterfaces][16] = {};
  int interfaces_ = 0;
  std::thread writer_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0}, dropped_{0}, write_errors_{0};
};

}  // namespace lsps::hal::can
