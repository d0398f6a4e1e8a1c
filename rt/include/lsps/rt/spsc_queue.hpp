// Lock-free single-producer / single-consumer queue of N preallocated slots (ETL / Lamport style).
// Large records are written in place: the producer claims a slot, fills it, publishes it; the
// consumer peeks the front slot, reads it, releases it. No copies of big payloads, no heap, no locks.
//
// Memory orders: the producer publishes with a release store of tail_ after writing the slot; the
// consumer's acquire load of tail_ makes that write visible before it reads the slot. Symmetrically
// the consumer releases a slot with a release store of head_, which the producer acquires before it
// reuses the slot. Each index has one writer; each side caches the other's index so the common case
// touches only its own cache line. Indices are size_t (32-bit atomics on 32-bit microcontrollers,
// which have no 64-bit atomic instructions); they wrap, and with a power-of-two N the slot index
// (index % N) stays continuous across the wrap.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace lsps::rt {

template <class T, std::size_t N>
class SpscQueue {
  static_assert(N >= 1 && (N & (N - 1)) == 0,
                "SpscQueue: the slot count must be a power of two (indices wrap modulo 2^bits)");

 public:
  static constexpr std::size_t kCapacity = N;

  // --- producer side -------------------------------------------------------------------------
  // A free slot to fill, or nullptr when the queue is full. Call publish() once it is filled.
  T* try_claim() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_cache_ >= N) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail - head_cache_ >= N) return nullptr;
    }
    return &slots_[tail % N];
  }
  // Makes the claimed slot visible to the consumer.
  void publish() noexcept {
    tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }
  bool try_push(const T& value) noexcept {
    T* slot = try_claim();
    if (slot == nullptr) return false;
    *slot = value;
    publish();
    return true;
  }

  // --- consumer side -------------------------------------------------------------------------
  // The oldest published slot, or nullptr when empty. Call release() when done with it.
  T* try_peek() noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return nullptr;
    }
    return &slots_[head % N];
  }
  void release() noexcept {
    head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }
  bool try_pop(T& out) noexcept {
    T* slot = try_peek();
    if (slot == nullptr) return false;
    out = *slot;
    release();
    return true;
  }

  // Approximate when called concurrently; exact when both sides are quiet.
  std::size_t size_approx() const noexcept {
    return static_cast<std::size_t>(tail_.load(std::memory_order_acquire) -
                                    head_.load(std::memory_order_acquire));
  }

 private:
  static constexpr std::size_t kLine = 64;
  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the consumer
  std::size_t tail_cache_ = 0;                       // consumer's copy of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the producer
  std::size_t head_cache_ = 0;                       // producer's copy of head_
  alignas(kLine) T slots_[N]{};
};

}  // namespace lsps::rt
