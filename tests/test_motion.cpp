#include <sharc/motion.hpp>

#include <gtest/gtest.h>

using namespace sharc;

TEST(MotionGenerator, FirstStepsMatchEq3To5ByHand) {
  MotionConfig c;  // omega 2, zeta 1
  MotionGenerator g(c);
  g.reset(Vec3::Zero());
  const Vec3 target(0.1, 0.0, 0.0);
  // Xd''_1 = w^2 e = 4 * 0.1 = 0.4; Xd'_1 = 0.4 * 0.001 = 4e-4; Xd_1 = 4e-7
  auto d = g.step(0.001, target, Vec3::Zero());
  EXPECT_NEAR(d.acceleration.x(), 0.4, 1e-12);
  EXPECT_NEAR(d.velocity.x(), 4e-4, 1e-15);
  EXPECT_NEAR(d.position.x(), 4e-7, 1e-15);
  // Xd''_2 = 0.4 - 2 * 1 * 2 * 4e-4 = 0.3984 (X_c unchanged)
  d = g.step(0.001, target, Vec3::Zero());
  EXPECT_NEAR(d.acceleration.x(), 0.3984, 1e-12);
}

TEST(MotionGenerator, ErrorIsTakenFromTheCompliantPosition) {
  MotionGenerator g(MotionConfig{});
  g.reset(Vec3::Zero());
  // The robot was pushed to x_c = 0.1 = X_t: nothing to do, whatever X_d says.
  const auto d = g.step(0.001, Vec3(0.1, 0.0, 0.0), Vec3(0.1, 0.0, 0.0));
  EXPECT_NEAR(d.acceleration.norm(), 0.0, 1e-15);
}

TEST(MotionGenerator, CriticallyDampedApproachWithoutOvershoot) {
  MotionConfig c;
  c.max_velocity = 10.0;
  c.max_acceleration = 100.0;
  MotionGenerator g(c);
  g.reset(Vec3::Zero());
  const Vec3 target(0.2, 0.0, 0.0);
  Vec3 x_c = Vec3::Zero();
  for (int i = 0; i < 10000; ++i) {  // 10 s = 20 / omega
    const auto d = g.step(0.001, target, x_c);
    x_c = d.position;  // robot follows X_d exactly
    EXPECT_LE(x_c.x(), 0.2 + 1e-9);
  }
  EXPECT_NEAR(x_c.x(), 0.2, 1e-4);
}

TEST(MotionGenerator, SaturatesVelocityAndAcceleration) {
  MotionConfig c;
  c.max_velocity = 0.1;
  c.max_acceleration = 0.5;
  MotionGenerator g(c);
  g.reset(Vec3::Zero());
  Vec3 x_c = Vec3::Zero();
  for (int i = 0; i < 5000; ++i) {
    const auto d = g.step(0.001, Vec3(1.0, 1.0, 0.0), x_c);
    x_c = d.position;
    EXPECT_LE(d.velocity.norm(), 0.1 + 1e-12);
    EXPECT_LE(d.acceleration.norm(), 0.5 + 1e-9);
  }
  EXPECT_NEAR(g.desired().velocity.norm(), 0.1, 1e-9);
}

TEST(MotionGenerator, PassiveZeroesTheDesiredMotion) {
  MotionGenerator g(MotionConfig{});
  g.reset(Vec3::Zero());
  for (int i = 0; i < 100; ++i) g.step(0.001, Vec3(1.0, 0.0, 0.0), Vec3::Zero());
  g.make_passive(Vec3(0.3, 0.0, 0.0));
  EXPECT_EQ(g.desired().velocity, Vec3::Zero());
  EXPECT_EQ(g.desired().acceleration, Vec3::Zero());
  EXPECT_EQ(g.desired().position, Vec3(0.3, 0.0, 0.0));
}
