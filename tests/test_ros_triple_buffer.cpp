// The lock-free channel between the ROS callbacks and the control loop: single-threaded semantics,
// and a two-thread stress test in which every value the consumer sees must be one the producer wrote
// completely (no torn reads), and values must never go backwards.
#include "triple_buffer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

namespace {

using sharc::ros1::TripleBuffer;

TEST(RosTripleBuffer, ConsumerSeesInitialValueUntilAWrite) {
  TripleBuffer<int> b(7);
  EXPECT_FALSE(b.fresh());
  EXPECT_FALSE(b.update());
  EXPECT_EQ(b.front(), 7);
}

TEST(RosTripleBuffer, LatestWriteWinsAndIsTakenOnce) {
  TripleBuffer<int> b(0);
  b.write(1);
  b.write(2);
  b.write(3);  // the consumer was away for three writes: it gets the newest, not a queue
  EXPECT_TRUE(b.fresh());
  EXPECT_TRUE(b.update());
  EXPECT_EQ(b.front(), 3);
  EXPECT_FALSE(b.update());  // nothing new: front stays
  EXPECT_EQ(b.front(), 3);
  b.back() = 4;  // in-place fill, then commit
  b.commit();
  EXPECT_TRUE(b.update());
  EXPECT_EQ(b.front(), 4);
}

TEST(RosTripleBuffer, ProducerNeverOverwritesTheSlotBeingRead) {
  TripleBuffer<int> b(0);
  b.write(1);
  ASSERT_TRUE(b.update());
  const int* reading = &b.front();
  for (int i = 2; i < 50; ++i) b.write(i);  // however many writes, the consumer's slot is untouched
  EXPECT_EQ(*reading, 1);
  EXPECT_TRUE(b.update());
  EXPECT_EQ(b.front(), 49);
}

// A value large enough that a torn copy would show: every word carries the same sequence number.
struct Block {
  std::array<std::uint64_t, 64> words{};
};

TEST(RosTripleBuffer, TwoThreadsNoTornOrStaleReads) {
  TripleBuffer<Block> b;
  constexpr std::uint64_t kWrites = 200000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t seq = 1; seq <= kWrites; ++seq) {
      Block& slot = b.back();
      for (auto& w : slot.words) w = seq;
      b.commit();
    }
    done.store(true);
  });
  std::uint64_t last = 0;
  std::uint64_t taken = 0;
  bool torn = false;
  bool backwards = false;
  while (true) {
    const bool was_done = done.load();
    if (b.update()) {
      ++taken;
      const Block& v = b.front();
      for (auto w : v.words) torn = torn || w != v.words[0];
      backwards = backwards || v.words[0] <= last;
      last = v.words[0];
    }
    if (was_done && !b.fresh()) break;
  }
  producer.join();
  EXPECT_FALSE(torn);
  EXPECT_FALSE(backwards);
  EXPECT_EQ(last, kWrites);  // the final value always arrives
  EXPECT_GT(taken, 0U);
}

}  // namespace
