#include <sharc/admittance.hpp>

#include <gtest/gtest.h>

#include <numbers>

using namespace sharc;

TEST(Admittance, Eq6MatchesHandComputedValue) {
  // Xc'' = Xd'' + (F - D (Xc' - Xd')) / M = 0.5 + (5 - 255 (0.1 - 0.2)) / 10 = 3.55
  AdmittanceConfig c;
  CompliantState s;
  s.velocity = Vec3(0.1, 0.0, 0.0);
  DesiredMotion d;
  d.velocity = Vec3(0.2, 0.0, 0.0);
  d.acceleration = Vec3(0.5, 0.0, 0.0);
  const Vec3 a = admittance_acceleration(c, s, d, Vec3(5.0, 0.0, 0.0));
  EXPECT_NEAR(a.x(), 3.55, 1e-12);
  EXPECT_NEAR(a.y(), 0.0, 1e-12);
}

TEST(Admittance, StiffnessPullsTowardTheDesiredPosition) {
  // Eq. 2 with K: extra -K (Xc - Xd) / M = -500 * 0.01 / 10 = -0.5
  AdmittanceConfig c;
  c.stiffness = Vec3(500.0, 500.0, 500.0);
  CompliantState s;
  s.position = Vec3(0.01, 0.0, 0.0);
  const Vec3 a = admittance_acceleration(c, s, DesiredMotion{}, Vec3::Zero());
  EXPECT_NEAR(a.x(), -0.5, 1e-12);
}

namespace {
// Integrates the free-motion admittance under a constant force (semi-implicit Euler, as the controller).
CompliantState push(const AdmittanceConfig& c, const Vec3& force, double seconds, double dt = 0.001) {
  CompliantState s;
  for (int i = 0; i < static_cast<int>(seconds / dt); ++i) {
    s.acceleration = admittance_acceleration(c, s, DesiredMotion{}, force);
    s.velocity += s.acceleration * dt;
    s.position += s.velocity * dt;
  }
  return s;
}
}  // namespace

TEST(Admittance, ConstantForceGivesSpeedForceOverDamping) {
  // M x'' + D x' = F settles at x' = F / D = 10 / 255 with time constant M / D = 39 ms.
  const CompliantState s = push(AdmittanceConfig{}, Vec3(10.0, 0.0, 0.0), 1.0);
  EXPECT_NEAR(s.velocity.x(), 10.0 / 255.0, 1e-6);
}

TEST(Admittance, HigherMassMeansLessMotionEarlyOn) {
  AdmittanceConfig light, heavy;
  heavy.mass = Vec3(40.0, 40.0, 40.0);
  const double x_light = push(light, Vec3(10.0, 0.0, 0.0), 0.05).position.x();
  const double x_heavy = push(heavy, Vec3(10.0, 0.0, 0.0), 0.05).position.x();
  EXPECT_GT(x_light, x_heavy);
  EXPECT_GT(x_heavy, 0.0);
}

TEST(Admittance, AxesAreIndependent) {
  AdmittanceConfig c;
  c.damping = Vec3(100.0, 255.0, 400.0);
  const CompliantState s = push(c, Vec3(10.0, 10.0, 10.0), 2.0);
  EXPECT_NEAR(s.velocity.x(), 0.1, 1e-6);
  EXPECT_NEAR(s.velocity.y(), 10.0 / 255.0, 1e-6);
  EXPECT_NEAR(s.velocity.z(), 0.025, 1e-6);
}

TEST(Admittance, RotationOnlyAboutEnabledToolAxes) {
  AdmittanceConfig c;
  c.rotation_enabled = {false, false, true};
  CompliantState s;
  // Tool rotated 90 deg about base x: tool z is base -y.
  s.orientation = Quat(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()));
  const Vec3 torque_base(1.0, -2.0, 0.0);  // 1 N m about base x (tool x), 2 N m about tool z
  const Vec3 alpha = rotational_acceleration(c, s, torque_base, 0.001);
  // J w' = tau on tool z only: 2 / 1 about tool z = base -y.
  EXPECT_NEAR(alpha.x(), 0.0, 1e-12);
  EXPECT_NEAR(alpha.y(), -2.0, 1e-12);
  EXPECT_NEAR(alpha.z(), 0.0, 1e-12);
}

TEST(Admittance, DisabledAxesStopRotating) {
  AdmittanceConfig c;  // all disabled
  CompliantState s;
  s.angular_velocity = Vec3(0.2, 0.0, 0.0);
  const Vec3 alpha = rotational_acceleration(c, s, Vec3(5.0, 5.0, 5.0), 0.001);
  EXPECT_NEAR((s.angular_velocity + alpha * 0.001).norm(), 0.0, 1e-12);
}

TEST(Admittance, OrientationIntegrationIsTheExponentialMap) {
  const Quat q = integrate_orientation(Quat::Identity(), Vec3(0.0, 0.0, 1.0), 0.5);
  EXPECT_NEAR(Eigen::AngleAxisd(q).angle(), 0.5, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(q).axis().z(), 1.0, 1e-12);
}

TEST(Admittance, ValidationNamesTheField) {
  AdmittanceConfig c;
  c.mass = Vec3(10.0, -1.0, 10.0);
  try {
    c.validate(0.001);
    FAIL() << "expected ConfigError";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("admittance.mass[1]"), std::string::npos) << e.what();
  }
  AdmittanceConfig unstable;
  unstable.damping = Vec3(2000.0, 255.0, 255.0);  // D tau / M = 2 at 1 kHz
  EXPECT_THROW(unstable.validate(0.01), std::invalid_argument);
}
