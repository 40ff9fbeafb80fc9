// Message conversions of the ROS adapter: poses and wrenches both ways, candidates from a PoseArray,
// the status JSON and the rviz markers.
#include "messages.hpp"
#include "output_variants.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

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
  s.controller_ran = true;
  s.commanding = true;
  s.waiting_for = WaitingFor::Nothing;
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
  s.candidate_copies[0].position_base = Vec3(0.5, 0.2, 0.3);
  s.candidate_copies[0].behaviour = Behaviour::Opposite;
  s.candidate_copies[1].position_base = Vec3(0.5, -0.2, 0.3);
  s.candidate_copies[1].behaviour = Behaviour::Coinciding;
  s.candidate_copies[1].selected = true;
  s.candidate_copies[1].selectable = true;
  s.candidate_copies[0].belief = 0.2;
  s.candidate_copies[1].belief = 0.8;
  s.counters.stale_events = 3;
  s.force_measured_base = Vec3(0.0, 10.0, 0.0);
  s.latch = Latch::StaleSensor;
  return s;
}

StatusContext example_context() {
  StatusContext ctx;
  ctx.class_names = {"accompany", "opposite", "coinciding", "coinciding_\"deviation\""};
  ctx.watchdog_timeout_s = 0.1;
  return ctx;
}

TEST(RosMessages, StatusJsonShowsEveryOutputFieldItDoesNotExclude) {
  const StatusContext ctx = example_context();
  const std::vector<CandidateState> candidates(2);
  const auto status_of = [&](const Output& o) {
    CycleSnapshot s = example_snapshot();
    static_cast<Output&>(s) = o;
    s.candidates = {};
    std::string out;
    write_status_json(s, ctx, NodeStats{}, out);
    return out;
  };
  const Output reference = test::reference_output(candidates);
  const std::string reference_status = status_of(reference);
  std::size_t checked = 0;
  test::for_each_output_variant(reference, [&](const test::OutputVariant& v) {
    if (excluded(kStatusExclusions, v.field)) return;
    EXPECT_NE(status_of(v.output), reference_status) << v.field << ", " << v.what << ": not in ~status";
    ++checked;
  });
  EXPECT_GT(checked, 60u);
  std::set<std::string> names;
  Output::visit_members([&](const FieldInfo& f, auto) { names.insert(std::string(f.name)); });
  for (const FieldExclusion& e : kStatusExclusions) EXPECT_TRUE(names.count(std::string(e.name))) << e.name;
  const auto j = nlohmann::json::parse(reference_status);
  EXPECT_TRUE(j["counters"].contains("tank_depletions"));
  EXPECT_TRUE(j.contains("tank_level"));
}

TEST(RosMessages, StatusJsonParsesAndSaysWhatHappened) {
  std::string out;
  write_status_json(example_snapshot(), example_context(), NodeStats{}, out);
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
  EXPECT_TRUE(j["waiting_for"].is_null());
}

// A hold reports the force still applied and what would end it.
TEST(RosMessages, AHoldSaysWhyWhatReleasesItAndTheForceStillApplied) {
  CycleSnapshot s = example_snapshot();
  s.status = Status::ProtectiveStop;
  s.latch = Latch::ProtectiveStop;
  s.watchdog = false;
  s.force_base = Vec3::Zero();
  s.release_elapsed = 0.0;
  std::string out;
  write_status_json(s, example_context(), NodeStats{}, out);
  const auto j = nlohmann::json::parse(out);
  EXPECT_DOUBLE_EQ(j["force_measured"][1].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j["force"][1].get<double>(), 0.0);
  ASSERT_TRUE(j["hold"].is_object()) << out;
  EXPECT_EQ(j["hold"]["latch"], "protective_stop");
  EXPECT_EQ(j["hold"]["cause"], "force above safety.force_limit 140 N");
  EXPECT_EQ(j["hold"]["releases_when"], "|force_measured| <= 2 N for 0.2 s (now 10.00 N, 0.000 s of 0.2 s)");
  EXPECT_DOUBLE_EQ(j["hold"]["force_measured_norm"].get<double>(), 10.0);

  s.status = Status::StaleSensor;
  s.watchdog = true;
  s.wrench_age_s = 0.35;
  s.latch = Latch::StaleSensor;
  EXPECT_EQ(hold_cause(s, example_context()), "newest sample 0.350 s old (watchdog 0.100 s)");
  EXPECT_EQ(releases_when(s, example_context()), "fresh samples, then |force_measured| <= 2 N for 0.2 s");
  s.status = Status::InvalidInput;
  std::snprintf(s.wrench_fault.data(), s.wrench_fault.size(), "NaN in wrench.force.x (= nan)");
  EXPECT_EQ(hold_cause(s, example_context()), "wrench refused: NaN in wrench.force.x (= nan)");
  s.status = Status::Ok;
  write_status_json(s, example_context(), NodeStats{}, out);
  EXPECT_TRUE(nlohmann::json::parse(out)["hold"].is_null());
}

// Before any data the status says what the node waits for, never "ok" or "commanding".
TEST(RosMessages, BeforeTheStartTheStatusSaysWhatTheNodeWaitsFor) {
  CycleSnapshot s;  // nothing has arrived, the controller has not run
  std::string out;
  write_status_json(s, example_context(), NodeStats{}, out);
  auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["status"], "waiting");
  EXPECT_EQ(j["commanding"], false);
  EXPECT_EQ(j["waiting_for"], "a pose and a wrench");
  EXPECT_TRUE(j["hold"].is_null());

  s.controller_ran = true;
  s.status = Status::InvalidInput;
  s.waiting_for = WaitingFor::ValidInput;
  std::snprintf(s.pose_fault.data(), s.pose_fault.size(), "pose.orientation (x 0, y 0, z 0, w 0) has norm 0.000");
  write_status_json(s, example_context(), NodeStats{}, out);
  j = nlohmann::json::parse(out);
  EXPECT_EQ(j["status"], "invalid_input");
  EXPECT_EQ(j["commanding"], false);
  EXPECT_EQ(j["waiting_for"],
            "a valid pose and wrench; pose refused: pose.orientation (x 0, y 0, z 0, w 0) has norm 0.000");
  EXPECT_EQ(j["input"]["pose_refused"], "pose.orientation (x 0, y 0, z 0, w 0) has norm 0.000");
}

TEST(RosMessages, RefusedRequestsAreDescribedWithTheirReason) {
  EXPECT_EQ(describe(RefusedRequest{RequestKind::SelectTarget, Refusal::NoSuchCandidate, 7, 2, 0.0}),
            "~select_target 7 refused: no such candidate (2 candidates, 0..1)");
  EXPECT_EQ(describe(RefusedRequest{RequestKind::SelectTarget, Refusal::NoSuchCandidate, 0, 0, 0.0}),
            "~select_target 0 refused: there are no candidates");
  EXPECT_NE(describe(RefusedRequest{RequestKind::Tare, Refusal::ForceAboveRelease, 0, 2, 10.0}).find("10.00 N"),
            std::string::npos);
  CycleSnapshot s = example_snapshot();
  s.rejected_requests = 2;
  s.last_refused = RefusedRequest{RequestKind::SelectTarget, Refusal::NoSuchCandidate, 7, 2, 0.0};
  NodeStats node;
  node.requests_refused = 1;
  std::snprintf(node.last_refused.data(), node.last_refused.size(), "~candidates refused: frame 'world'");
  node.wrench.received = 100;
  node.wrench.stamp_counts[static_cast<std::size_t>(StampVerdict::Future)] = 4;
  std::string out;
  write_status_json(s, example_context(), node, out);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["rejected_requests"], 3);
  EXPECT_EQ(j["requests"]["last_refused"], "~select_target 7 refused: no such candidate (2 candidates, 0..1)");
  EXPECT_EQ(j["requests"]["last_refused_by_node"], "~candidates refused: frame 'world'");
  EXPECT_EQ(j["input"]["wrench"]["received"], 100);
  EXPECT_EQ(j["input"]["wrench"]["stamp_anomalies"]["future"], 4);
}

TEST(RosMessages, CandidatesBeyondTheControllersBoundAreRefusedByName) {
  geometry_msgs::PoseArray msg;
  msg.poses.resize(2);
  msg.poses[1].position.x = 1e6;
  CandidateList out;
  std::string why;
  EXPECT_FALSE(candidates_from_msg(msg, 16, out, why));
  EXPECT_EQ(why, "candidate 1 at (1e+06, 0, 0) m is beyond the controller's 1000 m bound");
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
  EXPECT_DOUBLE_EQ(sphere1.scale.x, 0.04 + 0.04 * 0.8);  // the size shows the belief
  EXPECT_DOUBLE_EQ(a.markers[0].scale.x, 0.04 + 0.04 * 0.2);
  EXPECT_NE(a.markers[5].text.find("80%"), std::string::npos);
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
