// sharc_node's live parameters through dynamic_reconfigure (ros/src/live_reconfigure.*) and the loop's
// side of the target services (ros/src/target_requests.hpp), without a ROS master: the generated
// sharc::LiveConfig against SHARC_LIVE_PARAMETERS, the conversion both ways, a change accepted and a
// change refused, and teach / forget / save answered by the loop and shown in the snapshot.
#include "control_cycle.hpp"
#include "live_names.hpp"
#include "live_reconfigure.hpp"
#include "messages.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace {

using namespace sharc;
using namespace sharc::ros1;

constexpr std::int64_t kMs = 1'000'000;

ControllerConfig live_config(TargetSource source = TargetSource::Both) {
  ControllerConfig c;
  c.period = 0.01;  // 100 Hz: D tau / M < 1 allows D up to 1000 N s/m with M = 10 kg
  c.wrench.tare_samples = 0;
  c.safety.release_force = 100.0;
  c.safety.release_time = 0.0;
  c.targets.candidates = {Vec3(0.5, 0.3, 0.4), Vec3(0.5, -0.3, 0.4)};
  c.targets.source = source;
  c.validate();
  return c;
}

// One cycle of a robot standing at `position` with no hand on it.
const CycleSnapshot& stand(ControlCycle& cycle, std::int64_t& now_ns, const Vec3& position) {
  PoseSample& p = cycle.pose_in.back();
  p.pose_base = Pose{position, Quat::Identity()};
  p.info = SampleInfo{now_ns, 0, true, {}};
  cycle.pose_in.commit();
  WrenchSample& w = cycle.wrench_in.back();
  w.wrench_sensor = Wrench{};
  w.info = SampleInfo{now_ns, 0, true, {}};
  cycle.wrench_in.commit();
  const CycleSnapshot& s = cycle.step([&] { return CycleTime{now_ns, now_ns}; }, LoopStats{});
  now_ns += 10 * kMs;
  return s;
}

TEST(RosLive, TheGeneratedConfigHasExactlyTheTablesParameters) {
  std::vector<std::string> table;
  LiveParameters live;
  visit_reconfigure(live, [&](const std::string& name, const std::string&, const auto& value) {
    table.push_back(name + (std::is_same_v<std::remove_cvref_t<decltype(value)>, bool> ? ":bool" : ":double"));
  });
  std::vector<std::string> generated;
  for (const auto& p : LiveConfig::__getParamDescriptions__()) generated.push_back(p->name + ":" + p->type);
  EXPECT_EQ(generated, table);
  EXPECT_EQ(table.size(), 22U);  // 2 vectors of 3, 15 numbers, shared
}

TEST(RosLive, TheGeneratedDefaultsAreTheConfigurationsDefaults) {
  LiveParameters from_cfg;
  from_reconfigure(LiveConfig::__getDefault__(), from_cfg);
  const LiveParameters defaults = LiveParameters::of(ControllerConfig{});
  visit_reconfigure(defaults, [&](const std::string& name, const std::string&, const auto& want) {
    visit_reconfigure(from_cfg, [&](const std::string& other, const std::string&, const auto& got) {
      if constexpr (std::is_same_v<decltype(want), decltype(got)>) {
        if (other == name) {
          EXPECT_EQ(got, want) << name;
        }
      }
    });
  });
  EXPECT_EQ(LiveConfig::__getDefault__().damping_y, 255.0);  // spot check by the generated member
  EXPECT_TRUE(LiveConfig::__getDefault__().shared);
}

TEST(RosLive, ConversionBothWaysKeepsEveryValue) {
  LiveParameters live = LiveParameters::of(live_config());
  live.mass = Vec3(11.0, 12.0, 13.0);
  live.damping = Vec3(101.0, 102.0, 103.0);
  live.belief_switch = 0.93;
  live.max_velocity = 0.2;
  live.shared = false;
  const LiveConfig cfg = to_reconfigure(live);
  EXPECT_EQ(cfg.damping_z, 103.0);
  EXPECT_EQ(cfg.mass_x, 11.0);
  EXPECT_FALSE(cfg.shared);
  LiveParameters back = LiveParameters::of(ControllerConfig{});
  from_reconfigure(cfg, back);
  EXPECT_EQ(back.mass, live.mass);
  EXPECT_EQ(back.damping, live.damping);
  EXPECT_EQ(back.belief_switch, 0.93);
  EXPECT_EQ(back.max_velocity, 0.2);
  EXPECT_FALSE(back.shared);
}

TEST(RosLive, AnAcceptedChangeIsStagedAndComesIntoForce) {
  ControlCycle cycle(live_config(), std::nullopt);
  std::int64_t now = 1000 * kMs;
  stand(cycle, now, Vec3(0.5, 0.0, 0.4));
  LiveConfig cfg = to_reconfigure(cycle.live_accepted());
  cfg.damping_x = cfg.damping_y = cfg.damping_z = 100.0;
  const LiveVerdict v = reconfigure(cycle, cfg);
  EXPECT_TRUE(v.accepted) << v.text;
  EXPECT_EQ(v.text, "admittance.damping[0] 255 -> 100, admittance.damping[1] 255 -> 100, admittance.damping[2] 255 -> 100");
  EXPECT_EQ(cycle.live_accepted().damping, Vec3::Constant(100.0));
  EXPECT_EQ(cfg.damping_x, 100.0);
  // At rest, the change fits at once: in force from the next cycle (the controller is not rebuilt: its
  // cycle counter goes on).
  const CycleSnapshot& s = stand(cycle, now, Vec3(0.5, 0.0, 0.4));
  EXPECT_EQ(s.live.damping, Vec3::Constant(100.0));
  EXPECT_EQ(s.damping, Vec3::Constant(100.0));
  EXPECT_EQ(s.counters.cycles, 2U);

  LiveConfig same = cfg;  // nothing changed: accepted, no text
  const LiveVerdict none = reconfigure(cycle, same);
  EXPECT_TRUE(none.accepted);
  EXPECT_EQ(none.text, "");
}

TEST(RosLive, ARefusedChangeChangesNothingAndAnswersWithTheValuesInForce) {
  ControlCycle cycle(live_config(), std::nullopt);
  std::int64_t now = 1000 * kMs;
  stand(cycle, now, Vec3(0.5, 0.0, 0.4));
  LiveConfig cfg = to_reconfigure(cycle.live_accepted());
  cfg.damping_x = 0.0;  // D must be > 0
  cfg.belief_select = 0.5;  // a valid change in the same request is not taken either (all or nothing)
  const LiveVerdict v = reconfigure(cycle, cfg);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.text.find("admittance.damping[0]"), std::string::npos) << v.text;
  EXPECT_NE(v.text.find("> 0"), std::string::npos) << v.text;
  EXPECT_NE(v.text.find("admittance.damping[0] 255 -> 0"), std::string::npos) << v.text;
  EXPECT_EQ(cfg.damping_x, 255.0) << "the reply carries the values in force";
  EXPECT_EQ(cfg.belief_select, live_config().targets.belief_select);
  EXPECT_EQ(cycle.live_accepted().damping, Vec3::Constant(255.0));
  EXPECT_EQ(stand(cycle, now, Vec3(0.5, 0.0, 0.4)).live.damping, Vec3::Constant(255.0));

  // D tau / M < 1 at the running rate: 1000 N s/m at 100 Hz with 10 kg is refused, naming the field.
  cfg.damping_y = 1000.0;
  const LiveVerdict unstable = reconfigure(cycle, cfg);
  EXPECT_FALSE(unstable.accepted);
  EXPECT_NE(unstable.text.find("admittance.damping[1]"), std::string::npos) << unstable.text;
  EXPECT_EQ(cfg.damping_y, 255.0);
}

TEST(RosLive, TheStatusShowsTheLiveParametersInForceAndTheLastRefusal) {
  ControlCycle cycle(live_config(), std::nullopt);
  std::int64_t now = 1000 * kMs;
  const CycleSnapshot& s = stand(cycle, now, Vec3(0.5, 0.0, 0.4));
  NodeStats node{};
  node.live.refused = 1;
  std::snprintf(node.live.last_refused.data(), node.live.last_refused.size(), "%s", "admittance.damping[0]: must be > 0");
  std::string text;
  write_status_json(s, StatusContext{}, node, text);
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["live"]["in_force"]["admittance.damping"], nlohmann::json({255.0, 255.0, 255.0}));
  EXPECT_EQ(j["live"]["in_force"]["shared.enabled"], true);
  EXPECT_EQ(j["live"]["changes_refused"], 1);
  EXPECT_EQ(j["live"]["last_refused"], "admittance.damping[0]: must be > 0");
  EXPECT_EQ(j["learned"]["places"].size(), 0U);
}

TEST(RosTargets, TeachingMakesTheMeasuredPositionALearnedCandidate) {
  ControlCycle cycle(live_config(), std::nullopt);
  std::int64_t now = 1000 * kMs;
  TargetRequests& t = cycle.targets;
  t.teach.request.store(1);  // before any pose: nothing to teach
  stand(cycle, now, Vec3(0.5, 0.0, 0.4));
  EXPECT_EQ(t.teach.reply_seq.load(), 1U);
  EXPECT_EQ(static_cast<TargetReply>(t.teach.reply.load()), TargetReply::NoPose);

  const Vec3 place(0.6, 0.1, 0.35);
  stand(cycle, now, place);
  t.teach.request.store(2);
  const CycleSnapshot& s = stand(cycle, now, place);
  EXPECT_EQ(t.teach.reply_seq.load(), 2U);
  ASSERT_EQ(static_cast<TargetReply>(t.teach.reply.load()), TargetReply::Done);
  EXPECT_EQ(t.taught, place);
  EXPECT_EQ(t.learned_candidates, 1U);
  ASSERT_EQ(s.num_candidates, 3U);  // the two given ones, then the learned one
  EXPECT_FALSE(s.candidate_copies[0].learned);
  EXPECT_FALSE(s.candidate_copies[1].learned);
  EXPECT_TRUE(s.candidate_copies[2].learned);
  EXPECT_EQ(s.candidate_copies[2].position_base, place);
  ASSERT_EQ(s.num_learned, 1U);
  EXPECT_TRUE(s.learned_places[0].promoted);

  std::string text;
  write_status_json(s, StatusContext{}, NodeStats{}, text);
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["candidates"][2]["learned"], true);
  EXPECT_EQ(j["candidates"][0]["learned"], false);
  EXPECT_EQ(j["learned"]["promoted"], 1);
  EXPECT_EQ(j["learned"]["places"][0]["position"], nlohmann::json({0.6, 0.1, 0.35}));

  // Selectable by the explicit path like any candidate.
  EXPECT_TRUE(cycle.controller().candidates()[2].position == place);

  t.save.request.store(1);
  stand(cycle, now, place);
  EXPECT_EQ(t.save.reply_seq.load(), 1U);
  ASSERT_EQ(t.saved.count, 1U);
  EXPECT_EQ(t.saved.places[0].position, place);

  t.forget.request.store(1);
  const CycleSnapshot& after = stand(cycle, now, place);
  EXPECT_EQ(t.forget.reply.load(), 1);
  EXPECT_EQ(after.num_learned, 0U);
  EXPECT_EQ(after.num_candidates, 2U);
}

TEST(RosTargets, WithGivenTargetsOnlyTeachingIsRefused) {
  ControlCycle cycle(live_config(TargetSource::Given), std::nullopt);
  std::int64_t now = 1000 * kMs;
  stand(cycle, now, Vec3(0.5, 0.0, 0.4));
  cycle.targets.teach.request.store(1);
  const CycleSnapshot& s = stand(cycle, now, Vec3(0.5, 0.0, 0.4));
  EXPECT_EQ(static_cast<TargetReply>(cycle.targets.teach.reply.load()), TargetReply::GivenOnly);
  EXPECT_EQ(s.num_learned, 0U);
  EXPECT_EQ(s.num_candidates, 2U);
}

TEST(RosTargets, LearnedPlacesAreMarkedDistinctlyFromGivenOnes) {
  ControlCycle cycle(live_config(), std::nullopt);
  std::int64_t now = 1000 * kMs;
  const Vec3 place(0.6, 0.1, 0.35);
  stand(cycle, now, place);
  cycle.targets.teach.request.store(1);
  const CycleSnapshot& s = stand(cycle, now, place);
  MarkerBuilder markers("iiwa_link_0", 0.3);
  const auto& array = markers.build(s, ros::Time(1.0));
  int cubes = 0, learned_labels = 0, given_labels = 0;
  for (const auto& m : array.markers) {
    if (m.ns == "learned_places" && m.type == visualization_msgs::Marker::CUBE) ++cubes;
    if (m.ns == "learned_labels" && m.text.find("visit") != std::string::npos) ++learned_labels;
    if (m.ns == "labels" && m.text.rfind("T", 0) == 0) ++given_labels;
    if (m.ns == "labels" && m.text.rfind("L2", 0) == 0) ++learned_labels;
  }
  EXPECT_EQ(cubes, 1);
  EXPECT_EQ(learned_labels, 2);  // the place's own label and the candidate's "L2"
  EXPECT_EQ(given_labels, 2);
}

}  // namespace
