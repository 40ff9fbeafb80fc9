// The tracking check's reference, the command's trail (safety.tracking_lag): a robot that lags its
// command by up to the lag is on it; one that stopped following falls off it.
#include "closed_loop.hpp"

#include <sharc/latch.hpp>

#include <gtest/gtest.h>

#include <vector>

using namespace sharc;

namespace {
constexpr double kDt = 0.001;

// A command moving along x at `speed` [m/s] from the origin; the trail's distance of the position
// the command had `behind` seconds ago plus `offset`, after `duration` seconds.
double distance_behind(double lag, double speed, double behind, const Vec3& offset, double duration = 2.0) {
  CommandTrail trail(lag);
  trail.reset(Vec3::Zero());
  double d = 0.0;
  const int n = static_cast<int>(duration / kDt);
  for (int i = 1; i <= n; ++i) {
    const double t = i * kDt;
    const Vec3 x_c(speed * t, 0.0, 0.0);
    const Vec3 x_m = Vec3(speed * std::max(0.0, t - behind), 0.0, 0.0) + offset;
    d = trail.update(kDt, x_m, x_c);
  }
  return d;
}
}  // namespace

TEST(CommandTrail, WithoutALagItIsTheDistanceFromTheCommand) {
  CommandTrail trail(0.0);
  trail.reset(Vec3::Zero());
  EXPECT_DOUBLE_EQ(trail.update(kDt, Vec3(0.03, 0.04, 0.0), Vec3::Zero()), 0.05);
  EXPECT_DOUBLE_EQ(distance_behind(0.0, 0.25, 0.28, Vec3::Zero()), 0.25 * 0.28);
}

TEST(CommandTrail, ARobotThatLagsWithinTheLagIsOnTheTrail) {
  // 0.28 s behind at 0.25 m/s is 70 mm from the command, and on the trail of the last 0.35 s.
  EXPECT_LT(distance_behind(0.35, 0.25, 0.28, Vec3::Zero()), 1e-9);
  EXPECT_LT(distance_behind(0.35, 0.25, 0.0, Vec3::Zero()), 1e-9);
  // A ripple across the path is its own size.
  EXPECT_NEAR(distance_behind(0.35, 0.25, 0.28, Vec3(0.0, 0.002, 0.0)), 0.002, 1e-9);
}

TEST(CommandTrail, ARobotFartherBehindIsTheRestOfItsLagTimesTheSpeedOff) {
  // 0.5 s behind with a 0.35 s trail: 0.15 s x 0.25 m/s = 37.5 mm, within one point spacing
  // (0.35 s / 62 x 0.25 m/s = 1.4 mm) of it.
  EXPECT_NEAR(distance_behind(0.35, 0.25, 0.5, Vec3::Zero()), 0.0375, 0.0015);
  // Knocked 60 mm sideways: 60 mm off, whatever the lag.
  EXPECT_NEAR(distance_behind(0.35, 0.25, 0.28, Vec3(0.0, 0.06, 0.0)), 0.06, 1e-9);
}

TEST(CommandTrail, IrregularStepsKeepTheWholeLagCovered) {
  CommandTrail trail(0.35);
  trail.reset(Vec3::Zero());
  double t = 0.0;
  std::vector<std::pair<double, Vec3>> history{{0.0, Vec3::Zero()}};
  for (int i = 0; i < 4000; ++i) {
    const double dt = i % 3 == 0 ? 0.0005 : (i % 7 == 0 ? 0.02 : 0.0015);
    t += dt;
    const Vec3 x_c(0.2 * t, 0.05 * std::sin(3.0 * t), 0.0);
    // The command of 0.3 s ago (the newest at or before), within the trail.
    Vec3 x_m = history.front().second;
    for (const auto& [s, x] : history)
      if (s <= t - 0.3) x_m = x;
    history.emplace_back(t, x_c);
    EXPECT_LT(trail.update(dt, x_m, x_c), 1e-3) << "t = " << t;
  }
}

namespace {
// The closed loop of the lab's measurement: no candidates, a steady push, the measured pose the
// command of `lag` seconds ago; after `block_at` [s] of the push the arm stops (blocked, or its
// driver dead: the measured pose freezes). Returns when the tracking hold came [s after the push
// starts], -1 if never.
double tracking_hold_time(double tracking_lag, double lag, double force, double push_time, double block_at = 1e9) {
  ControllerConfig cfg = test::test_config();
  cfg.shared.enabled = false;
  cfg.safety.tracking_error_limit = 0.05;
  cfg.safety.tracking_lag = tracking_lag;
  cfg.safety.release_force = 2.0;  // a push is a hand on the handle: a hold is not released under it
  cfg.safety.workspace_min = Vec3(-5.0, -5.0, -5.0);
  cfg.safety.workspace_max = Vec3(5.0, 5.0, 5.0);
  Controller controller(cfg);
  const int delay = static_cast<int>(std::lround(lag / cfg.period));
  std::vector<Pose> sent(static_cast<std::size_t>(delay) + 1, Pose{});
  Input in;
  Output out;
  in.dt = cfg.period;
  Pose measured{};
  controller.update(in, out);  // the start-up check: hands off
  const int n = static_cast<int>(push_time / cfg.period);
  for (int i = 0; i < n; ++i) {
    const double t = i * cfg.period;
    in.wrench_sensor.force = Vec3(force, 0.0, 0.0);
    if (t < block_at) measured = sent[static_cast<std::size_t>(i % (delay + 1))];  // sent `delay` cycles ago
    in.pose_measured = measured;
    if (controller.update(in, out) == Status::TrackingError) return t;
    sent[static_cast<std::size_t>(i % (delay + 1))] = out.pose_command;
  }
  return -1.0;
}
}  // namespace

TEST(TrackingCheck, TheCommandOfTheLastCycleHoldsAnArmThatLags) {
  // The measured pose 0.28 s behind (the real iiwa_stack arm): a 60 N push (0.235 m/s at D = 255)
  // carries the command 66 mm ahead of it, past the 50 mm limit within 0.3 s.
  const double held = tracking_hold_time(0.0, 0.28, 60.0, 3.0);
  EXPECT_GT(held, 0.2);
  EXPECT_LT(held, 0.35);
}

TEST(TrackingCheck, TheTrailDoesNotHoldAnArmThatLagsWithinIt) {
  for (double force : {20.0, 40.0, 60.0, 120.0})
    EXPECT_LT(tracking_hold_time(ControllerConfig{}.safety.tracking_lag, 0.28, force, 3.0), 0.0) << force << " N";
}

TEST(TrackingCheck, ABlockedArmIsHeldWithinTheLagLeftPlusTheLimitOverTheSpeed) {
  // Blocked after 1.5 s of a 60 N push (v = 60 / 255 = 0.235 m/s, steady): the measured pose is where
  // the command was 0.28 s before; the trail's oldest point passes it 0.35 - 0.28 = 0.07 s later, and
  // the limit 0.05 m / v = 0.213 s after that. The stated bound: tracking_lag + limit / v after the
  // arm stops, for any lag of the arm up to tracking_lag.
  const double tracking_lag = 0.35, lag = 0.28, v = 60.0 / 255.0, block = 1.5;
  const double expected = (tracking_lag - lag) + 0.05 / v;
  const double held = tracking_hold_time(tracking_lag, lag, 60.0, 3.0, block) - block;
  EXPECT_NEAR(held, expected, 0.01);
  EXPECT_LT(held, tracking_lag + 0.05 / v);
  // An arm without a lag (the ideal robot) is held at the latest tracking_lag + limit / v.
  const double held_direct = tracking_hold_time(tracking_lag, 0.0, 60.0, 3.0, block) - block;
  EXPECT_NEAR(held_direct, tracking_lag + 0.05 / v, 0.01);
  // Slower, 20 N (0.078 m/s): 0.07 + 0.64 s.
  const double held_slow = tracking_hold_time(tracking_lag, lag, 20.0, 3.0, block) - block;
  EXPECT_NEAR(held_slow, (tracking_lag - lag) + 0.05 / (20.0 / 255.0), 0.02);
}
