// Message conversions of the ROS adapter: poses and wrenches both ways, candidates from a PoseArray,
// the status JSON and the rviz markers.
#include "messages.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

namespace {

using namespace sharc;
using namespace sharc::ros1;

TEST(RosMessages, PoseRoundTrip) {
  Pose p;
  p.position = Vec3(0.5, -0.2, 0.3);
  p.orientation = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  geometry_msgs::Pose m;
  pose_to_msg(p, m);
  EXPECT_DOUBLE_EQ(m.position.y, -0.2);
  EXPECT_DOUBLE_EQ(m.orientation.w, p.orientation.w());  // geometry_msgs keeps x, y, z, w by name
  const Pose back = pose_from_msg(m);
  EXPECT_TRUE(back.position.isApprox(p.position));
  EXPECT_TRUE(back.orientation.isApprox(p.orientation));
}

TEST(RosMessages, NearlyUnitQuaternionIsNormalisedOthersPassToTheCore) {
  geometry_msgs::Pose m;
  m.orientation.w = 1.02;  // float rounding in a message: normalised
  EXPECT_NEAR(pose_from_msg(m).orientation.norm(), 1.0, 1e-12);
  m.orientation.w = 0.0;  // all zero: not a rotation; left for the core to reject
  EXPECT_EQ(pose_from_msg(m).orientation.norm(), 0.0);
  m.orientation.w = 1.0;
  m.position.x = std::numeric_limits<double>::quiet_NaN();  // never zeroed silently
  EXPECT_TRUE(std::isnan(pose_from_msg(m).position.x()));
}

TEST(RosMessages, WrenchRoundTripKeepsNaN) {
  Wrench w{Vec3(1, -2, 3), Vec3(0.1, 0.2, -0.3)};
  geometry_msgs::Wrench m;
  wrench_to_msg(w, m);
  EXPECT_DOUBLE_EQ(m.force.y, -2.0);
  EXPECT_DOUBLE_EQ(m.torque.z, -0.3);
  const Wrench back = wrench_from_msg(m);
  EXPECT_EQ(back.force, w.force);
  EXPECT_EQ(back.torque, w.torque);
  m.force.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(all_finite(wrench_from_msg(m)));
}

TEST(RosMessages, CandidatesFromPoseArray) {
  geometry_msgs::PoseArray msg;
  msg.poses.resize(3);
  for (std::size_t i = 0; i < 3; ++i) msg.poses[i].position.x = 0.1 * static_cast<double>(i + 1);
  CandidateList out;
  std::string why;
  ASSERT_TRUE(candidates_from_msg(msg, 16, out, why)) << why;
  EXPECT_EQ(out.count, 3U);
  EXPECT_DOUBLE_EQ(out.positions_base[2].x(), 0.3);

  EXPECT_FALSE(candidates_from_msg(msg, 2, out, why));  // over targets.max_candidates
  EXPECT_NE(why.find("at most 2"), std::string::npos);
  EXPECT_EQ(out.count, 3U);  // a refused message leaves the count alone

  msg.poses[1].position.z = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(candidates_from_msg(msg, 16, out, why));
  EXPECT_NE(why.find("candidate 1"), std::string::npos);

  msg.poses.resize(kMaxCandidates + 1);
  EXPECT_FALSE(candidates_from_msg(msg, 1000, out, why));  // the node's own capacity bounds it too

  msg.poses.clear();
  ASSERT_TRUE(candidates_from_msg(msg, 16, out, why));  // an empty set is allowed: no targets
  EXPECT_EQ(out.count, 0U);
}

CycleSnapshot example_snapshot() {
  CycleSnapshot s;
  s.cycle = 42;
  s.stamp_wall_ns = 1'700'000'000'500'000'000;
  s.have_state = true;
  s.watchdog = true;
  s.wrench_age_s = 0.25;
  s.status = Status::StaleSensor;
  s.mode = Mode::Hold;
  s.behaviour = Behaviour::Coinciding;
  s.selected_target = 1;
  s.last_reached_target = 0;
  s.num_classes = 4;
  s.posteriors = {0.1, 0.2, 0.6, 0.1};
  s.force_base = Vec3(1.0, 2.0, std::numeric_limits<double>::quiet_NaN());
  s.num_candidates = 2;
  s.candidates[0].position_base = Vec3(0.5, 0.2, 0.3);
  s.candidates[0].behaviour = Behaviour::Opposite;
  s.candidates[1].position_base = Vec3(0.5, -0.2, 0.3);
  s.candidates[1].behaviour = Behaviour::Coinciding;
  s.candidates[1].selected = true;
  s.candidates[1].selectable = true;
  s.counters.stale_events = 3;
  return s;
}

TEST(RosMessages, StatusJsonParsesAndSaysWhatHappened) {
  const std::vector<std::string> names{"accompany", "opposite", "coinciding", "coinciding_\"deviation\""};
  std::string out;
  out.reserve(16384);
  write_status_json(example_snapshot(), names, 0.1, out);
  const auto j = nlohmann::json::parse(out);  // throws on malformed JSON
  EXPECT_EQ(j["status"], "stale_sensor");
  EXPECT_EQ(j["watchdog"], true);
  EXPECT_DOUBLE_EQ(j["watchdog_timeout"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["wrench_age"].get<double>(), 0.25);
  EXPECT_EQ(j["mode"], "hold");
  EXPECT_EQ(j["behaviour"], "coinciding");
  EXPECT_EQ(j["selected_target"], 1);
  EXPECT_EQ(j["reached_target"], 0);
  EXPECT_DOUBLE_EQ(j["posteriors"]["coinciding"].get<double>(), 0.6);
  EXPECT_TRUE(j["posteriors"].contains("coinciding_\"deviation\""));  // escaped, not broken
  EXPECT_TRUE(j["force"][2].is_null());                              // NaN is not JSON: null
  ASSERT_EQ(j["candidates"].size(), 2U);
  EXPECT_EQ(j["candidates"][1]["selected"], true);
  EXPECT_EQ(j["candidates"][0]["behaviour"], "opposite");
  EXPECT_EQ(j["counters"]["stale_events"], 3);
  EXPECT_NEAR(j["stamp"].get<double>(), 1'700'000'000.5, 1e-3);
}

TEST(RosMessages, MarkersPerCandidateColouredByClassAndDeletedWhenGone) {
  MarkerBuilder builder("iiwa_link_0", 0.3);
  CycleSnapshot s = example_snapshot();
  const auto& a = builder.build(s, ros::Time(10.0));
  ASSERT_EQ(a.markers.size(), 2U * 3U + 2U);  // sphere, path, label per candidate; X_t; force
  const auto& path0 = a.markers[1];
  EXPECT_EQ(path0.ns, "virtual_paths");
  EXPECT_EQ(path0.type, visualization_msgs::Marker::ARROW);
  ASSERT_EQ(path0.points.size(), 2U);
  EXPECT_DOUBLE_EQ(path0.points[1].y, 0.2);
  const Rgba red = behaviour_colour(Behaviour::Opposite);
  EXPECT_FLOAT_EQ(path0.color.r, red.r);
  EXPECT_FLOAT_EQ(path0.color.g, red.g);
  EXPECT_LT(path0.color.a, 1.0F);  // not selectable: faint
  const auto& sphere1 = a.markers[3];
  EXPECT_EQ(sphere1.ns, "candidates");
  EXPECT_EQ(sphere1.id, 1);
  EXPECT_GT(sphere1.scale.x, a.markers[0].scale.x);  // the selected target is drawn larger
  EXPECT_FLOAT_EQ(sphere1.color.g, behaviour_colour(Behaviour::Coinciding).g);
  EXPECT_EQ(a.markers[0].header.frame_id, "iiwa_link_0");

  s.num_candidates = 1;
  const auto& b = builder.build(s, ros::Time(10.1));
  int deletions = 0;
  for (const auto& m : b.markers)
    if (m.action == visualization_msgs::Marker::DELETE) {
      ++deletions;
      EXPECT_EQ(m.id, 1);
    }
  EXPECT_EQ(deletions, 3);
}

TEST(RosMessages, ColoursDistinguishEveryBehaviour) {
  const Behaviour all[] = {Behaviour::None, Behaviour::Accompany, Behaviour::Opposite, Behaviour::Coinciding,
                           Behaviour::CoincidingDeviation};
  for (auto x : all)
    for (auto y : all) {
      if (x == y) continue;
      const Rgba a = behaviour_colour(x);
      const Rgba b = behaviour_colour(y);
      EXPECT_GT(std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b), 0.2F);
    }
}

TEST(RosMessages, PosteriorsCarryTheClassNames) {
  CycleSnapshot s = example_snapshot();
  std_msgs::Float64MultiArray m;
  posteriors_to_msg(s, join_names({"a", "b", "c", "d"}), m);
  ASSERT_EQ(m.data.size(), 4U);
  EXPECT_DOUBLE_EQ(m.data[2], 0.6);
  ASSERT_EQ(m.layout.dim.size(), 1U);
  EXPECT_EQ(m.layout.dim[0].label, "a|b|c|d");
  EXPECT_EQ(m.layout.dim[0].size, 4U);
}

}  // namespace
