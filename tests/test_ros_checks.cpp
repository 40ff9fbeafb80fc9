// What sharc_node checks on each state message (ros/src/input_checks.hpp): frames, header stamps under
// both policies, and values (non-finite, not a unit quaternion, out of reach such as millimetres).
// Each is refused, with a reason that names it.
#include "input_checks.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace {

using namespace sharc;
using namespace sharc::ros1;

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kNow = 1'700'000'000 * kS;  // the node's wall clock at arrival

InputChecks checks(StampPolicy policy = StampPolicy::Arrival) {
  InputChecks c;
  c.pose_frame = "iiwa_link_0";
  c.wrench_frame = "iiwa_link_ee";
  c.stamps = policy;
  c.stamp_tolerance_s = 0.05;
  c.stamp_late_s = 0.1;
  c.max_reach_m = 1.4;
  c.workspace_margin_m = 0.5;
  c.workspace_min = Vec3(0.2, -0.6, 0.15);
  c.workspace_max = Vec3(0.8, 0.6, 0.8);
  return c;
}

const Pose kPose{Vec3(0.5, 0.0, 0.45), Quat::Identity()};

std::string text(const Verdict& v) { return std::string(view(v.text)); }

TEST(RosChecks, AGoodPoseAndWrenchPass) {
  const Verdict p = check_pose_message("iiwa_link_0", kNow - kS / 100, kNow, kNow - kS / 50, kPose, checks());
  EXPECT_EQ(p.refused, FaultKind::None);
  EXPECT_EQ(p.stamp, StampVerdict::Ok);
  EXPECT_EQ(p.lag_ns, kS / 100);
  EXPECT_TRUE(empty(p.text));
  const Verdict w = check_wrench_message("iiwa_link_ee", kNow, kNow, 0, Wrench{}, checks());
  EXPECT_EQ(w.refused, FaultKind::None);
}

TEST(RosChecks, AStateMessageInAnotherFrameIsRefusedNamingTheFrame) {
  for (const char* frame : {"world", "some_other_frame", ""}) {
    const Verdict v = check_pose_message(frame, kNow, kNow, 0, kPose, checks());
    EXPECT_EQ(v.refused, FaultKind::Frame) << frame;
    EXPECT_NE(text(v).find(std::string("'") + frame + "'"), std::string::npos) << text(v);
    EXPECT_NE(text(v).find("expected 'iiwa_link_0'"), std::string::npos) << text(v);
  }
  EXPECT_NE(text(check_pose_message("", kNow, kNow, 0, kPose, checks())).find("(unset)"), std::string::npos);
  const Verdict w = check_wrench_message("iiwa_link_0", kNow, kNow, 0, Wrench{}, checks());
  EXPECT_EQ(w.refused, FaultKind::Frame);
  EXPECT_NE(text(w).find("ros.state_wrench_frame"), std::string::npos);
  // An empty expectation accepts any frame.
  InputChecks any = checks();
  any.pose_frame.clear();
  EXPECT_EQ(check_pose_message("world", kNow, kNow, 0, kPose, any).refused, FaultKind::None);
}

TEST(RosChecks, StampVerdicts) {
  const InputChecks c = checks();
  EXPECT_EQ(check_stamp(0, kNow, 0, c), StampVerdict::Unset);
  EXPECT_EQ(check_stamp(kNow - 10 * kS, kNow, 0, c), StampVerdict::Late);            // 10 s in the past
  EXPECT_EQ(check_stamp(kNow + 10 * kS, kNow, 0, c), StampVerdict::Future);          // 10 s in the future
  EXPECT_EQ(check_stamp(kNow + kS / 100, kNow, 0, c), StampVerdict::Ok);             // within the tolerance
  EXPECT_EQ(check_stamp(kNow - kS / 20, kNow, kNow - kS / 50, c), StampVerdict::Backwards);  // jumped back
  EXPECT_EQ(check_stamp(kNow - 3 * kS, kNow, kNow - kS / 100, c), StampVerdict::Backwards);  // -3 s
  EXPECT_EQ(check_stamp(kNow - kS / 20, kNow, 0, c), StampVerdict::Ok);
}

TEST(RosChecks, WithArrivalStampsAnomaliesAreWarningsNotRefusals) {
  const InputChecks c = checks(StampPolicy::Arrival);
  for (std::int64_t stamp : {std::int64_t{0}, kNow - 10 * kS, kNow + 10 * kS}) {
    const Verdict v = check_pose_message("iiwa_link_0", stamp, kNow, 0, kPose, c);
    EXPECT_EQ(v.refused, FaultKind::None);
    EXPECT_NE(v.stamp, StampVerdict::Ok);
    EXPECT_NE(text(v).find("ages from arrival time"), std::string::npos) << text(v);
  }
  const Verdict late = check_pose_message("iiwa_link_0", kNow - 10 * kS, kNow, 0, kPose, c);
  EXPECT_EQ(text(late), "pose header.stamp 10.000 s old at arrival (watchdog 0.100 s); ages from arrival time "
                        "(ros.stamp_policy: arrival)");
}

TEST(RosChecks, WithSensorStampsUndatableFutureAndBackwardSamplesAreRefused) {
  const InputChecks c = checks(StampPolicy::Sensor);
  EXPECT_EQ(check_wrench_message("iiwa_link_ee", 0, kNow, 0, Wrench{}, c).refused, FaultKind::Stamp);
  const Verdict future = check_wrench_message("iiwa_link_ee", kNow + 10 * kS, kNow, 0, Wrench{}, c);
  EXPECT_EQ(future.refused, FaultKind::Stamp);
  EXPECT_EQ(text(future), "wrench header.stamp 10.000 s ahead of the node's clock (ros.stamp_tolerance 0.050 s)");
  const Verdict back = check_wrench_message("iiwa_link_ee", kNow - 3 * kS, kNow, kNow - kS / 100, Wrench{}, c);
  EXPECT_EQ(back.refused, FaultKind::Stamp);
  EXPECT_NE(text(back).find("2.990 s before the previous one"), std::string::npos) << text(back);
  // A late sample is used: its lag makes it old, and the watchdog holds.
  const Verdict late = check_wrench_message("iiwa_link_ee", kNow - 10 * kS, kNow, 0, Wrench{}, c);
  EXPECT_EQ(late.refused, FaultKind::None);
  EXPECT_EQ(late.stamp, StampVerdict::Late);
  EXPECT_EQ(late.lag_ns, 10 * kS);
}

TEST(RosChecks, NonFiniteValuesAreNamedByField) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Wrench w{};
  w.force.x() = kNaN;
  Verdict v = check_wrench_message("iiwa_link_ee", kNow, kNow, 0, w, checks());
  EXPECT_EQ(v.refused, FaultKind::Value);
  EXPECT_EQ(text(v), "NaN in wrench.force.x (= nan)");
  w.force.x() = 0.0;
  w.torque.z() = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(text(check_wrench_message("iiwa_link_ee", kNow, kNow, 0, w, checks())),
            "infinity in wrench.torque.z (= -inf)");
  Pose p = kPose;
  p.position.y() = kNaN;
  EXPECT_EQ(text(check_pose_message("iiwa_link_0", kNow, kNow, 0, p, checks())), "NaN in pose.position.y (= nan)");
}

TEST(RosChecks, AnAllZeroOrientationIsRefused) {
  Pose p = kPose;
  p.orientation.coeffs().setZero();  // what `rostopic pub` sends with the position alone
  const Verdict v = check_pose_message("iiwa_link_0", kNow, kNow, 0, p, checks());
  EXPECT_EQ(v.refused, FaultKind::Value);
  EXPECT_EQ(text(v), "pose.orientation (x 0, y 0, z 0, w 0) has norm 0.000: not a unit quaternion");
}

TEST(RosChecks, APoseInMillimetresOrFarOutsideTheWorkspaceIsRefused) {
  Pose mm = kPose;
  mm.position = Vec3(500.0, 0.0, 450.0);
  const Verdict v = check_pose_message("iiwa_link_0", kNow, kNow, 0, mm, checks());
  EXPECT_EQ(v.refused, FaultKind::Reach);
  EXPECT_EQ(text(v), "pose.position (500, 0, 450) m is 672.681 m from the base, beyond ros.max_reach 1.400 m "
                     "(millimetres?)");
  Pose behind = kPose;
  behind.position = Vec3(-0.5, 0.0, 0.45);  // within reach, 0.7 m behind the workspace box
  const Verdict b = check_pose_message("iiwa_link_0", kNow, kNow, 0, behind, checks());
  EXPECT_EQ(b.refused, FaultKind::Reach);
  EXPECT_NE(text(b).find("0.700 m outside the workspace box"), std::string::npos) << text(b);
  Pose near = kPose;
  near.position = Vec3(0.9, 0.0, 0.45);  // 0.1 m outside: a robot handed over there is still served
  EXPECT_EQ(check_pose_message("iiwa_link_0", kNow, kNow, 0, near, checks()).refused, FaultKind::None);
}

TEST(RosChecks, ALongTextIsTruncatedNotOverrun) {
  const std::string frame(500, 'f');
  const Verdict v = check_pose_message(frame, kNow, kNow, 0, kPose, checks());
  EXPECT_EQ(v.refused, FaultKind::Frame);
  EXPECT_EQ(view(v.text).size(), kFaultChars - 1);
}

}  // namespace
