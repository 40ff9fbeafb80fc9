#include <sharc/filters.hpp>

#include <gtest/gtest.h>

using namespace sharc;

TEST(Filters, LowpassGainMatchesHandComputedValue) {
  // k = dt / (dt + 1 / (2 pi fc)) = 0.001 / (0.001 + 0.0015915) = 0.3859
  EXPECT_NEAR(lowpass_gain(0.001, 100.0), 0.3859, 1e-4);
  EXPECT_NEAR(lowpass(0.001, 1.0, 0.0, 100.0), 0.3859, 1e-4);
  EXPECT_DOUBLE_EQ(lowpass_gain(0.001, 0.0), 1.0);  // disabled
}

TEST(Filters, LowpassStepResponseReachesTheInputWithoutOvershoot) {
  double y = 0.0;
  double previous = 0.0;
  for (int i = 0; i < 2000; ++i) {
    y = lowpass(0.001, 1.0, y, 10.0);
    EXPECT_GE(y, previous);
    EXPECT_LE(y, 1.0);
    previous = y;
  }
  EXPECT_NEAR(y, 1.0, 1e-6);
}

TEST(Filters, DeadbandIsZeroInsideAndContinuousAtTheEdge) {
  EXPECT_EQ(deadband(Vec3(0.5, 0.0, 0.0), 1.0), Vec3::Zero());
  EXPECT_NEAR(deadband(Vec3(1.0 + 1e-9, 0.0, 0.0), 1.0).norm(), 0.0, 1e-8);
  const Vec3 f = deadband(Vec3(3.0, 4.0, 0.0), 1.0);  // |f| = 5 -> 4, same direction
  EXPECT_NEAR(f.norm(), 4.0, 1e-12);
  EXPECT_NEAR(f.x() / f.y(), 0.75, 1e-12);
}

TEST(Filters, ClampNormKeepsDirection) {
  const Vec3 v = clamp_norm(Vec3(3.0, 4.0, 0.0), 1.0);
  EXPECT_NEAR(v.norm(), 1.0, 1e-12);
  EXPECT_NEAR(v.x(), 0.6, 1e-12);
  EXPECT_EQ(clamp_norm(Vec3(0.1, 0.0, 0.0), 1.0), Vec3(0.1, 0.0, 0.0));
}

TEST(Filters, BrakingSpeedStopsExactlyAtTheWallInDiscreteSteps) {
  // From the braking speed, decelerating at a per step, the distance covered never exceeds d.
  const double a = 2.0, dt = 0.001;
  for (double d : {0.0005, 0.01, 0.1, 0.5}) {
    double v = braking_speed(d, a, dt);
    double x = 0.0;
    while (v > 0.0) {
      v = std::max(0.0, v - a * dt);
      x += v * dt;
    }
    EXPECT_LE(x, d + 1e-12) << "d = " << d;
    // and it is not needlessly slow: close to the continuous sqrt(2 a d)
    if (d > 0.01) {
      EXPECT_NEAR(braking_speed(d, a, dt), std::sqrt(2 * a * d), 0.01 * std::sqrt(2 * a * d));
    }
  }
  EXPECT_EQ(braking_speed(-1.0, a, dt), 0.0);
}
