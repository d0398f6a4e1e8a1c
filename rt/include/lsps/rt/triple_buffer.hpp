// Lock-free triple buffer: one writer always has a buffer to write, one reader always has a
// complete snapshot, and the newest published snapshot is handed over by one atomic exchange.
// Suited to "latest value wins" data (the current mean policy, sensor snapshots, statistics);
// use SpscQueue where every item must arrive.
//
// The shared index holds the middle buffer and a "fresh" bit. publish() exchanges the writer's
// buffer into the middle (acq_rel: release the written data, acquire the buffer it gets back);
// update() exchanges the reader's buffer with the middle when it is fresh.
#pragma once

#include <atomic>
#include <cstdint>

namespace lsps::rt {

template <class T>
class TripleBuffer {
 public:
  // --- writer ---
  T& write_buffer() noexcept { return buffers_[back_]; }
  void publish() noexcept {
    const std::uint8_t previous =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(previous & kIndexMask);
  }

  // --- reader ---
  // Takes the newest snapshot if one was published since the last call; true if it changed.
  bool update() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = static_cast<std::uint8_t>(previous & kIndexMask);
    return true;
  }
  const T& read_buffer() const noexcept { return buffers_[front_]; }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;
  T buffers_[3]{};
  alignas(64) std::atomic<std::uint8_t> middle_{1};
  alignas(64) std::uint8_t back_ = 0;   // writer's
  alignas(64) std::uint8_t front_ = 2;  // reader's
};

}  // namespace lsps::rt
