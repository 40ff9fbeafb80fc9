// The `ros:` section, the overlay merge, and how the node's rate and watchdog reach the core.
#include "ros_config.hpp"

#include "io/error.hpp"
#include "sharc/config_error.hpp"

#include <gtest/gtest.h>

namespace {

using namespace sharc;
using namespace sharc::ros1;

TEST(RosConfig, DefaultsWithoutSection) {
  const auto doc = io::parse_yaml("period: 0.001\n", "t.yaml");
  const RosConfig c = ros_config(doc);
  EXPECT_DOUBLE_EQ(c.rate, 100.0);
  EXPECT_EQ(c.robot_namespace, "/iiwa");
  EXPECT_EQ(resolve_topic(c.robot_namespace, c.state_pose_topic), "/iiwa/state/CartesianPose");
  EXPECT_EQ(resolve_topic(c.robot_namespace, c.state_wrench_topic), "/iiwa/state/CartesianWrench");
  EXPECT_EQ(resolve_topic(c.robot_namespace, c.command_pose_topic), "/iiwa/command/CartesianPose");
  EXPECT_FALSE(c.watchdog_timeout.has_value());
}

TEST(RosConfig, ReadsEveryKey) {
  const auto doc = io::parse_yaml(
      "ros:\n  rate: 250\n  namespace: /lbr\n  state_pose_topic: /elsewhere/pose\n  watchdog_timeout: 0.05\n"
      "  frame_id: world\n  status_rate: 5\n  marker_rate: 2\n  rt_priority: 80\n  require_rt: true\n",
      "t.yaml");
  const RosConfig c = ros_config(doc);
  EXPECT_DOUBLE_EQ(c.rate, 250.0);
  EXPECT_EQ(resolve_topic(c.robot_namespace, c.state_pose_topic), "/elsewhere/pose");  // absolute stays
  EXPECT_EQ(resolve_topic(c.robot_namespace, c.command_pose_topic), "/lbr/command/CartesianPose");
  EXPECT_DOUBLE_EQ(*c.watchdog_timeout, 0.05);
  EXPECT_EQ(c.frame_id, "world");
  EXPECT_EQ(c.rt_priority, 80);
  EXPECT_TRUE(c.require_rt);
}

TEST(RosConfig, InputChecksAndLoggingKeys) {
  const RosConfig d = ros_config(io::parse_yaml("period: 0.001\n", "t.yaml"));
  EXPECT_EQ(d.pose_frame(), "iiwa_link_0");  // follows frame_id
  EXPECT_EQ(d.state_wrench_frame, "iiwa_link_ee");
  EXPECT_EQ(d.stamp_policy, StampPolicy::Arrival);
  EXPECT_DOUBLE_EQ(d.log_period, 1.0);
  const RosConfig c = ros_config(io::parse_yaml(
      "ros:\n  frame_id: base\n  state_pose_frame: ''\n  state_wrench_frame: ft_sensor\n  stamp_policy: sensor\n"
      "  stamp_tolerance: 0.02\n  max_reach: 1.2\n  log_period: 2\n",
      "t.yaml"));
  EXPECT_EQ(c.pose_frame(), "");  // any frame
  EXPECT_EQ(c.state_wrench_frame, "ft_sensor");
  EXPECT_EQ(c.stamp_policy, StampPolicy::Sensor);
  ControllerConfig core;
  core.safety.measured_position_margin = 0.3;
  apply_ros_config(c, core);
  const InputChecks k = input_checks(c, core);
  EXPECT_DOUBLE_EQ(k.stamp_tolerance_s, 0.02);
  EXPECT_DOUBLE_EQ(k.max_reach_m, 1.2);
  EXPECT_DOUBLE_EQ(k.workspace_margin_m, 0.3);  // the core's bound: declared once
  EXPECT_DOUBLE_EQ(k.stamp_late_s, core.safety.stale_timeout);
  EXPECT_TRUE(k.workspace_max.isApprox(core.safety.workspace_max));
  EXPECT_DOUBLE_EQ(c.log_period, 2.0);
  for (const char* bad : {"ros:\n  stamp_policy: header\n", "ros:\n  max_reach: 0\n", "ros:\n  log_period: -1\n",
                          "ros:\n  workspace_margin: 0.5\n", "ros:\n  state_wrench_frame: 'a b'\n"})
    EXPECT_THROW((void)ros_config(io::parse_yaml(bad, "t.yaml")), io::InputError) << bad;
}

TEST(RosConfig, ErrorsNameTheKeyAndLine) {
  try {
    (void)ros_config(io::parse_yaml("ros:\n  rate: 100\n  rat: 5\n", "t.yaml"));
    FAIL() << "unknown key accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("ros.rat"), std::string::npos);
  }
  EXPECT_THROW((void)ros_config(io::parse_yaml("ros:\n  rate: -1\n", "t.yaml")), io::InputError);
  EXPECT_THROW((void)ros_config(io::parse_yaml("ros:\n  rt_priority: 120\n", "t.yaml")), io::InputError);
  EXPECT_THROW((void)ros_config(io::parse_yaml("ros:\n  namespace: 'has space'\n", "t.yaml")), io::InputError);
}

TEST(RosConfig, RateBecomesThePeriodAndTheWatchdogTheStaleTimeout) {
  ControllerConfig core;
  RosConfig r;
  r.rate = 200.0;
  apply_ros_config(r, core);
  EXPECT_DOUBLE_EQ(core.period, 0.005);
  EXPECT_DOUBLE_EQ(watchdog_timeout(core), core.safety.stale_timeout);  // default: the core's timeout
  r.watchdog_timeout = 0.3;
  apply_ros_config(r, core);
  EXPECT_DOUBLE_EQ(core.safety.stale_timeout, 0.3);
}

TEST(RosConfig, RefusesARateAtWhichTheAdmittanceIsUnstable) {
  // Eq. 6 discretised: D tau / M must stay below 1; M = 10 kg, D = 255 N s/m needs tau < 39 ms.
  ControllerConfig core;
  RosConfig r;
  r.rate = 20.0;
  r.watchdog_timeout = 0.2;
  EXPECT_THROW(apply_ros_config(r, core), ConfigError);
  r.rate = 100.0;
  r.watchdog_timeout = 0.005;  // shorter than one period: would trip between samples
  EXPECT_THROW(apply_ros_config(r, core), ConfigError);
}

TEST(RosConfig, OverlayMergesSectionsKeyByKey) {
  const auto base = io::parse_yaml("motion:\n  omega: 2.0\n  zeta: 1.0\ntargets:\n  candidates: [[1, 0, 0], [0, 1, 0]]\n",
                                   "base.yaml");
  const auto overlay =
      io::parse_yaml("motion:\n  omega: 3.0\ntargets:\n  candidates: [[0, 0, 1]]\nros:\n  rate: 50\n", "over.yaml");
  const auto merged = merge_overlay(base, overlay);
  EXPECT_EQ(merged.file, "base.yaml + over.yaml");
  EXPECT_DOUBLE_EQ(merged.root["motion"]["omega"].as<double>(), 3.0);
  EXPECT_DOUBLE_EQ(merged.root["motion"]["zeta"].as<double>(), 1.0);  // untouched keys stay
  EXPECT_EQ(merged.root["targets"]["candidates"].size(), 1U);           // lists are replaced, not merged
  EXPECT_DOUBLE_EQ(ros_config(merged).rate, 50.0);
  EXPECT_DOUBLE_EQ(base.root["motion"]["omega"].as<double>(), 2.0);  // the base document is not modified
  const ControllerConfig c = io::controller_config(merged);
  ASSERT_EQ(c.targets.candidates.size(), 1U);
  EXPECT_DOUBLE_EQ(c.motion.omega, 3.0);
}

TEST(RosConfig, ShippedFilesLoad) {
  const std::string src = SHARC_SOURCE_DIR;
  for (const char* overlay : {"/ros/config/ros.yaml", "/ros/config/sim.yaml"}) {
    SCOPED_TRACE(overlay);
    const auto doc = merge_overlay(io::load_yaml(src + "/config/default.yaml"), io::load_yaml(src + overlay));
    const RosConfig r = ros_config(doc);
    ControllerConfig c = io::controller_config(doc);
    EXPECT_NO_THROW(apply_ros_config(r, c));
  }
}

// One declaration per key: docs/ROS.md's table is what SHARC_ROS_PARAMETERS says, and an unknown key
// lists every key of the table.
TEST(RosConfig, DocsTableIsTheParameterTable) {
  const std::string doc = io::read_text_file(std::string(SHARC_SOURCE_DIR) + "/docs/ROS.md");
  const std::string table = ros_parameters_markdown();
  EXPECT_NE(doc.find(table), std::string::npos) << "docs/ROS.md's ros: table should read:\n" << table;
  EXPECT_NE(table.find("| `namespace` | `/iiwa` |  | robot namespace"), std::string::npos);
  EXPECT_NE(table.find("| `watchdog_timeout` | unset | s | no wrench"), std::string::npos);
  EXPECT_NE(table.find("| `rate` | 100 | Hz | control loop and command rate"), std::string::npos);
  try {
    (void)ros_config(io::parse_yaml("ros:\n  rat: 5\n", "t.yaml"));
    FAIL() << "unknown key accepted";
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    for (const char* key : {"rate", "namespace", "watchdog_timeout", "state_pose_frame", "log_period"})
      EXPECT_NE(what.find(key), std::string::npos) << key << " missing from: " << what;
  }
}

TEST(RosConfig, EveryKeyIsReadAndCheckedByItsRow) {
  const RosConfig c = ros_config(io::parse_yaml(
      "ros:\n  namespace: ''\n  state_wrench_topic: /ft/wrench\n  command_pose_topic: cmd\n  status_rate: 4\n"
      "  marker_rate: 3\n  state_pose_frame: world\n",
      "t.yaml"));
  EXPECT_EQ(c.robot_namespace, "");  // the node's own namespace
  EXPECT_EQ(resolve_topic(c.robot_namespace, c.command_pose_topic), "cmd");
  EXPECT_EQ(c.state_wrench_topic, "/ft/wrench");
  EXPECT_DOUBLE_EQ(c.status_rate, 4.0);
  EXPECT_DOUBLE_EQ(c.marker_rate, 3.0);
  EXPECT_EQ(c.pose_frame(), "world");
  // Each row's check, at the key: bounds of numbers (with the unit), names of strings.
  const std::pair<const char*, const char*> bad[] = {
      {"ros:\n  rate: 20000\n", "ros.rate: must be in (0, 10000] [Hz]"},
      {"ros:\n  watchdog_timeout: 0\n", "ros.watchdog_timeout: must be > 0 [s]"},
      {"ros:\n  rt_priority: -1\n", "ros.rt_priority: must be in [0, 99]"},
      {"ros:\n  state_pose_topic: ''\n", "ros.state_pose_topic: must not be empty"},
      {"ros:\n  frame_id: 'a b'\n", "ros.frame_id: 'a b' is not a valid frame name"},
      {"ros:\n  require_rt: maybe\n", "ros.require_rt"},
  };
  for (const auto& [yaml, message] : bad) {
    try {
      (void)ros_config(io::parse_yaml(yaml, "t.yaml"));
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_EQ(e.line(), 2) << yaml;
    }
  }
}

}  // namespace
