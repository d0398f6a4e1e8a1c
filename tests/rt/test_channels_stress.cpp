// The lock-free channels under two real threads: every item arrives once, in order, never torn.
// Payloads are arrays whose every element carries the sequence number, so a torn read (a slot read
// while it is being written) shows up as mixed values. Run under the tsan preset too.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <memory>
#include <thread>

#include "lsps/rt/spsc_queue.hpp"
#include "lsps/rt/triple_buffer.hpp"

namespace {
struct Payload {
  std::array<std::uint64_t, 64> words{};
  void fill(std::uint64_t v) noexcept { words.fill(v); }
  bool consistent(std::uint64_t& v) const noexcept {
    v = words[0];
    for (auto w : words)
      if (w != v) return false;
    return true;
  }
};
#if defined(__SANITIZE_THREAD__)
constexpr std::uint64_t kItems = 200'000;
#else
constexpr std::uint64_t kItems = 2'000'000;
#endif
}  // namespace

TEST(SpscQueue, SingleThreadSemanticsFifoFullEmpty) {
  lsps::rt::SpscQueue<int, 4> q;
  int out = 0;
  EXPECT_FALSE(q.try_pop(out));
  EXPECT_TRUE(q.try_push(1));
  EXPECT_TRUE(q.try_push(2));
  EXPECT_TRUE(q.try_push(3));
  EXPECT_TRUE(q.try_push(4));
  EXPECT_FALSE(q.try_push(5));
  EXPECT_EQ(q.size_approx(), 4u);
  ASSERT_TRUE(q.try_pop(out));
  EXPECT_EQ(out, 1);
  EXPECT_TRUE(q.try_push(5));
  for (int expected : {2, 3, 4, 5}) {
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, expected);
  }
  EXPECT_FALSE(q.try_pop(out));
}

TEST(SpscQueue, IndicesWrapAroundWithoutLosingOrder) {
  // Start both indices just below the wrap of size_t by pushing/popping through a queue that began
  // there: emulate with many cycles on a small queue and check the FIFO order across every wrap of
  // the slot index (index % N).
  lsps::rt::SpscQueue<int, 2> q;
  int out = 0;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(q.try_push(2 * i));
    ASSERT_TRUE(q.try_push(2 * i + 1));
    ASSERT_FALSE(q.try_push(-1));
    ASSERT_TRUE(q.try_pop(out));
    ASSERT_EQ(out, 2 * i);
    ASSERT_TRUE(q.try_pop(out));
    ASSERT_EQ(out, 2 * i + 1);
  }
}

TEST(SpscQueue, TwoThreadsNoLossNoReorderNoTornSlots) {
  auto q = std::make_unique<lsps::rt::SpscQueue<Payload, 16>>();
  std::atomic<bool> failed{false};
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems;) {
      Payload* slot = q->try_claim();
      if (slot == nullptr) {
        std::this_thread::yield();
        continue;
      }
      slot->fill(i);
      q->publish();
      ++i;
    }
  });
  std::uint64_t expected = 0;
  while (expected < kItems) {
    Payload* slot = q->try_peek();
    if (slot == nullptr) {
      std::this_thread::yield();
      continue;
    }
    std::uint64_t v = 0;
    if (!slot->consistent(v) || v != expected) failed = true;
    q->release();
    ++expected;
  }
  producer.join();
  EXPECT_FALSE(failed.load());
  EXPECT_EQ(expected, kItems);
  EXPECT_EQ(q->size_approx(), 0u);
}

TEST(TripleBuffer, ReaderSeesOnlyWholeSnapshotsNewerAndNewer) {
  auto tb = std::make_unique<lsps::rt::TripleBuffer<Payload>>();
  std::atomic<bool> done{false}, torn{false}, backwards{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kItems; ++i) {
      tb->write_buffer().fill(i);
      tb->publish();
    }
    done = true;
  });
  std::uint64_t last = 0, updates = 0;
  for (;;) {
    const bool finished = done.load();
    if (tb->update()) {
      ++updates;
      std::uint64_t v = 0;
      if (!tb->read_buffer().consistent(v)) torn = true;
      if (v <= last) backwards = true;
      last = v;
    }
    if (finished && !tb->update()) break;
  }
  writer.join();
  EXPECT_FALSE(torn.load());
  EXPECT_FALSE(backwards.load());
  EXPECT_EQ(last, kItems);  // the newest snapshot is never lost
  EXPECT_GT(updates, 0u);
}
