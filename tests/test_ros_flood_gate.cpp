// Log throttling of sharc_node (ros/src/flood_gate.hpp): a sensor alternating NaN and valid every
// 10 ms, or 100 service toggles, must not give a log line each.
#include "flood_gate.hpp"

#include <gtest/gtest.h>

namespace {

using sharc::ros1::FloodGate;

constexpr std::int64_t kMs = 1'000'000;

TEST(RosFloodGate, AFloodIsOneLinePerPeriodAndNothingIsLost) {
  FloodGate gate(1.0);
  int lines = 0;
  std::uint64_t told = 0;  // occurrences a line accounted for
  for (std::int64_t t = 0; t < 3000 * kMs; t += 10 * kMs) {  // 100 per second for 3 s
    if (gate.admit(t)) {
      ++lines;
      ++told;
    }
    double window = 0.0;
    if (const std::uint64_t n = gate.summary(t, window); n > 0) {
      ++lines;
      told += n;
      EXPECT_NEAR(window, 1.0, 0.011);
    }
  }
  // The first in full, then one summary per second (at 1 s and 2 s; the last second is pending).
  EXPECT_EQ(lines, 3);
  double window = 0.0;
  told += gate.summary(3000 * kMs, window);
  EXPECT_EQ(told, 300U);  // every occurrence was reported, in full or counted
  EXPECT_EQ(gate.total(), 300U);
}

TEST(RosFloodGate, AfterAQuietPeriodTheNextOccurrenceIsLoggedInFull) {
  FloodGate gate(1.0);
  EXPECT_TRUE(gate.admit(0));
  EXPECT_FALSE(gate.admit(100 * kMs));  // within the period: counted
  double w = 0.0;
  EXPECT_EQ(gate.summary(500 * kMs, w), 0U);   // not due yet
  EXPECT_EQ(gate.summary(1000 * kMs, w), 1U);  // due: one suppressed
  EXPECT_EQ(gate.summary(2000 * kMs, w), 0U);  // nothing since: the window closes
  EXPECT_TRUE(gate.admit(2500 * kMs));         // a new event is news again
  // An isolated event long after the last, without a summary call in between, is also in full.
  EXPECT_TRUE(gate.admit(9000 * kMs));
}

TEST(RosFloodGate, ToggleBurstStaysBounded) {
  // 100 mode changes within one second, then quiet: two lines (the first, and "99 more").
  FloodGate gate(1.0);
  int lines = 0;
  for (int i = 0; i < 100; ++i) lines += gate.admit(i * 10 * kMs) ? 1 : 0;
  double w = 0.0;
  for (std::int64_t t = 1000 * kMs; t < 5000 * kMs; t += 250 * kMs) lines += gate.summary(t, w) > 0 ? 1 : 0;
  EXPECT_EQ(lines, 2);
}

}  // namespace
