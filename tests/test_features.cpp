#include <sharc/features.hpp>

#include <gtest/gtest.h>

#include <numbers>

using namespace sharc;

TEST(Path, ClosestPointHandValues) {
  const Segment s{Vec3(0, 0, 0), Vec3(1, 0, 0)};
  auto c = closest_point(s, Vec3(0.3, 0.4, 0.0));
  EXPECT_NEAR(c.progress, 0.3, 1e-12);
  EXPECT_NEAR(c.distance, 0.4, 1e-12);
  c = closest_point(s, Vec3(-0.3, 0.4, 0.0));  // before the start: clamped
  EXPECT_NEAR(c.progress, 0.0, 1e-12);
  EXPECT_NEAR(c.distance, 0.5, 1e-12);
  c = closest_point(s, Vec3(1.3, 0.0, 0.4));  // beyond the end
  EXPECT_NEAR(c.progress, 1.0, 1e-12);
  EXPECT_NEAR(c.distance, 0.5, 1e-12);
  c = closest_point(Segment{Vec3(1, 1, 1), Vec3(1, 1, 1)}, Vec3(1, 1, 2));  // degenerate
  EXPECT_NEAR(c.distance, 1.0, 1e-12);
}

TEST(Features, AngleBetweenForceAndPlannedDirection) {
  const Segment s{Vec3(0, 0, 0), Vec3(0, 0.5, 0)};
  EXPECT_NEAR(compute_features(Vec3(0, 10, 0), Vec3::Zero(), s).angle, 0.0, 1e-12);
  EXPECT_NEAR(compute_features(Vec3(0, -10, 0), Vec3::Zero(), s).angle, std::numbers::pi, 1e-12);
  EXPECT_NEAR(compute_features(Vec3(10, 0, 0), Vec3::Zero(), s).angle, std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(compute_features(Vec3(1, 1, 0), Vec3::Zero(), s).angle, std::numbers::pi / 4, 1e-12);
}

TEST(Features, ForceNormAndDistance) {
  const Segment s{Vec3(0, 0, 0), Vec3(1, 0, 0)};
  const Features f = compute_features(Vec3(3, 0, 4), Vec3(0.5, 0.0, 0.05), s);
  EXPECT_NEAR(f.force_norm, 5.0, 1e-12);
  EXPECT_NEAR(f.distance, 0.05, 1e-12);
}

TEST(Features, UndefinedDirectionsGiveTheDocumentedAngle) {
  const Segment s{Vec3(0, 0, 0), Vec3(1, 0, 0)};
  EXPECT_EQ(compute_features(Vec3::Zero(), Vec3::Zero(), s).angle, kUndefinedAngle);  // no force
  const Segment degenerate{Vec3(1, 0, 0), Vec3(1, 0, 0)};
  EXPECT_EQ(compute_features(Vec3(1, 0, 0), Vec3::Zero(), degenerate).angle, kUndefinedAngle);
  EXPECT_NEAR(kUndefinedAngle, std::numbers::pi / 2, 1e-15);
}
