// The fixed-rate clock of the control thread, and the simulated operator's hand of sharc_sim_node.
#include "hand_model.hpp"
#include "rt_loop.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace {

using namespace sharc;
using namespace sharc::ros1;

TEST(RosLoop, AbsoluteDeadlinesDoNotDriftWithTheWork) {
  // 100 cycles at 200 Hz, each doing 2 ms of "work": a relative sleep would take 100 * 7 ms.
  PeriodicClock clock(0.005);
  const std::int64_t t0 = monotonic_ns();
  clock.start();
  std::uint64_t missed = 0;
  for (int i = 0; i < 100; ++i) {
    missed += clock.wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const double elapsed = ns_to_s(monotonic_ns() - t0);
  EXPECT_NEAR(elapsed, 0.5 + 0.002, 0.05);
  EXPECT_LE(missed, 3U);  // a shared CI machine may preempt the test now and then
}

TEST(RosLoop, OverrunsAreCountedAndSkippedNotCaughtUp) {
  PeriodicClock clock(0.002);
  clock.start();
  EXPECT_EQ(clock.wait(), 0U);
  std::this_thread::sleep_for(std::chrono::milliseconds(9));  // misses the next ~4 deadlines
  const std::uint64_t missed = clock.wait();
  EXPECT_GE(missed, 3U);
  EXPECT_LE(missed, 6U);
  // The next wait is a full period away again, not a burst of immediate returns.
  const std::int64_t t = monotonic_ns();
  EXPECT_EQ(clock.wait(), 0U);
  EXPECT_GT(monotonic_ns() - t, 200'000);
}

TEST(RosHand, PushesTowardTheGoalWithinItsForceLimit) {
  HandConfig c;
  const Vec3 goal(0.5, 0.3, 0.3);
  const Vec3 x(0.5, 0.0, 0.3);
  const Vec3 f = hand_force(c, goal, x, Vec3::Zero());
  EXPECT_NEAR(f.normalized().dot(Vec3::UnitY()), 1.0, 1e-12);
  EXPECT_NEAR(f.norm(), std::min(c.max_force, c.gain * c.speed), 1e-12);
}

TEST(RosHand, SettlesAgainstAFreeAdmittanceAsDerived) {
  // The hand on a free admittance M v' + D v = F settles where F = D v: v = gain v_des / (gain + D).
  HandConfig c;
  c.max_force = 1000.0;
  const double m = 10.0, d = 255.0, dt = 0.001;
  const Vec3 goal(1.0, 0.0, 0.0);
  Vec3 v = Vec3::Zero();
  for (int i = 0; i < 5000; ++i) v += dt * (hand_force(c, goal, Vec3::Zero(), v) - d * v) / m;
  EXPECT_NEAR(v.x(), c.gain * c.speed / (c.gain + d), 1e-9);
}

TEST(RosHand, LetsGoWhenTheRobotRunsAheadAndRestsAtTheGoal) {
  HandConfig c;
  const Vec3 goal(0.5, 0.3, 0.3);
  const Vec3 x(0.5, 0.0, 0.3);
  // Robot moving toward the goal faster than the hand wants: no force holds it back.
  const Vec3 f = hand_force(c, goal, x, Vec3(0.0, 0.25, 0.0));
  EXPECT_NEAR(f.norm(), 0.0, 1e-12);
  // Sideways drift is still corrected.
  const Vec3 g = hand_force(c, goal, x, Vec3(0.05, 0.25, 0.0));
  EXPECT_LT(g.x(), 0.0);
  EXPECT_NEAR(g.y(), 0.0, 1e-12);
  // At the goal, nothing.
  EXPECT_EQ(hand_force(c, goal, goal, Vec3::Zero()), Vec3::Zero());
  // Near the goal the preferred speed ramps down, so the push does too.
  const Vec3 near = hand_force(c, goal, goal - Vec3(0.0, 0.01, 0.0), Vec3::Zero());
  EXPECT_NEAR(near.norm(), c.gain * c.speed * 0.01 / c.slow_radius, 1e-9);
}

}  // namespace
