#pragma once
//! The `ros:` section of the sharc YAML document, and the overlay merge that lets a ROS-specific file
//! (ros/config/*.yaml) change a few keys of the document the CLI uses without copying it.
//!
//! Each key is declared once, in SHARC_ROS_PARAMETERS below: the struct's field and default, the
//! reader's check and docs/ROS.md's table (ros_parameters_markdown(); a test compares the two) all come
//! from its row, like the core's tables (sharc/parameters.hpp).

#include "input_checks.hpp"
#include "io/config_yaml.hpp"
#include "sharc/parameters.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace sharc::ros1 {

//! What a string key of the `ros:` section must look like.
enum class RosName : std::uint8_t {
  None,       //!< anything
  Topic,      //!< a ROS name: letters, digits, _ and /, not empty
  Namespace,  //!< a ROS name, or empty (the node's own namespace)
  Frame,      //!< a tf frame: letters, digits, _ and /, or empty where that means "any"
};

// (key, field, type, default, unit, bounds of a number, rule of a string, description). `namespace` is
// a C++ keyword, hence the separate field name.
#define SHARC_ROS_PARAMETERS(P)                                                                                    \
  P(rate, rate, double, 100.0, "Hz", above_to(0.0, 10000.0), None,                                                \
    "control loop and command rate (the authors' ROS loop); **the core's `period` becomes 1 / rate**")             \
  P(namespace, robot_namespace, std::string, "/iiwa", "", finite(), Namespace,                                     \
    "robot namespace; relative topic names below resolve in it")                                                   \
  P(state_pose_topic, state_pose_topic, std::string, "state/CartesianPose", "", finite(), Topic,                   \
    "measured tool pose (geometry_msgs/PoseStamped, base frame)")                                                  \
  P(state_wrench_topic, state_wrench_topic, std::string, "state/CartesianWrench", "", finite(), Topic,             \
    "wrist wrench (geometry_msgs/WrenchStamped, sensor frame)")                                                    \
  P(command_pose_topic, command_pose_topic, std::string, "command/CartesianPose", "", finite(), Topic,             \
    "commanded pose (geometry_msgs/PoseStamped)")                                                                  \
  P(watchdog_timeout, watchdog_timeout, std::optional<double>, std::nullopt, "s", above(0.0), None,                \
    "no wrench (or pose) for longer -> hold; unset: `safety.stale_timeout`. When given it **replaces** "           \
    "`safety.stale_timeout`, so there is one timeout, not two")                                                    \
  P(frame_id, frame_id, std::string, "iiwa_link_0", "", finite(), Frame,                                           \
    "frame of the command, the force and the markers; `~candidates` in another frame are refused (the node "       \
    "does no tf)")                                                                                                 \
  P(status_rate, status_rate, double, 10.0, "Hz", above(0.0), None,                                                \
    "`~status`, `~posteriors`, `~force` at least this often (and at once on every change of status, mode, "        \
    "behaviour, selection, watchdog, shared, latch, commanding, what it waits for)")                               \
  P(marker_rate, marker_rate, double, 10.0, "Hz", above(0.0), None, "`~markers`")                                  \
  P(rt_priority, rt_priority, int, 0, "", in(0.0, 99.0), None,                                                     \
    "SCHED_FIFO priority of the control thread (and priority - 10 for the publisher); 0 = normal scheduling. "     \
    "A refusal is a warning unless `require_rt`")                                                                  \
  P(require_rt, require_rt, bool, false, "", finite(), None, "exit when the priority cannot be had")               \
  P(state_pose_frame, state_pose_frame, std::optional<std::string>, std::nullopt, "", finite(), Frame,             \
    "`header.frame_id` a measured pose must carry; unset: `frame_id`. A pose in any other frame (or with "         \
    "none) is refused; `''` accepts any")                                                                          \
  P(state_wrench_frame, state_wrench_frame, std::string, "iiwa_link_ee", "", finite(), Frame,                      \
    "`header.frame_id` a wrench must carry (the sensor frame: set it to your driver's, e.g. `rostopic echo -n1 "   \
    "/iiwa/state/CartesianWrench/header/frame_id`); `''` accepts any")                                             \
  P(stamp_policy, stamp_policy, StampPolicy, StampPolicy::Arrival, "", finite(), None,                             \
    "where sample ages come from: `arrival` (the node's monotonic clock at arrival; header stamps are only "       \
    "checked and warned about) or `sensor` (`header.stamp`: needs the robot's clock synchronised with the "        \
    "node's; see below)")                                                                                          \
  P(stamp_tolerance, stamp_tolerance, double, 0.05, "s", above(0.0), None,                                         \
    "a stamp up to this far ahead of the node's wall clock is accepted (clock offset, jitter)")                    \
  P(max_reach, max_reach, double, 1.4, "m", above(0.0), None,                                                      \
    "a measured position farther from the base origin is refused (e.g. millimetres sent as metres); the iiwa 14 "  \
    "reaches about 1.3 m from `iiwa_link_0` straight up; so is one farther than `safety.measured_position_margin` " \
    "outside the workspace box")                                                                                   \
  P(log_period, log_period, double, 1.0, "s", above(0.0), None,                                                    \
    "each kind of log line at most once per period; the rest is counted and summarised")

//! What a table row says of a key besides its type and default.
struct RosParameterInfo {
  std::string_view key;  //!< within `ros:`
  std::string_view unit;
  Bounds bounds;  //!< numbers
  RosName names;  //!< strings
  std::string_view description;
};

struct RosConfig {
#define SHARC_ROS_FIELD(key, field, type, init, unit, bounds_, names, doc) type field = init;
  SHARC_ROS_PARAMETERS(SHARC_ROS_FIELD)
#undef SHARC_ROS_FIELD

  //! Hands every key's info and field to `visitor` (self: const or not), in the table's order.
  template <class Self, class Visitor>
  static void visit_parameters(Self& self, Visitor&& visitor) {
    using namespace ::sharc::bounds;
#define SHARC_ROS_VISIT(key, field, type, init, unit, bounds_, names, doc) \
  visitor(RosParameterInfo{#key, unit, bounds_, RosName::names, doc}, self.field);
    SHARC_ROS_PARAMETERS(SHARC_ROS_VISIT)
#undef SHARC_ROS_VISIT
  }

  //! The frame a measured pose must carry ("" = any).
  [[nodiscard]] const std::string& pose_frame() const noexcept { return state_pose_frame ? *state_pose_frame : frame_id; }
};

//! Reads and validates the `ros:` section (absent: defaults). Errors are io::InputError at the key.
//! Keys not given keep the table's defaults.
[[nodiscard]] RosConfig ros_config(const io::ConfigDocument& doc);

//! Makes the core's configuration agree with the node's: period = 1 / rate, and the core's stale
//! check is the node's watchdog (one timeout, not two that could disagree). Validates the result
//! (throws ConfigError, e.g. when the admittance is unstable at this rate).
void apply_ros_config(const RosConfig& ros, ControllerConfig& config);

//! The node's checks of incoming state messages, from its configuration and the core's (workspace box,
//! watchdog) once apply_ros_config() has run.
[[nodiscard]] InputChecks input_checks(const RosConfig& ros, const ControllerConfig& config);

//! The effective watchdog timeout [s] once apply_ros_config() has run.
[[nodiscard]] inline double watchdog_timeout(const ControllerConfig& config) noexcept {
  return config.safety.stale_timeout;
}

//! `overlay` merged over `base`: mappings are merged key by key (recursively), anything else in the
//! overlay replaces the base's value. The result names both files for error messages.
[[nodiscard]] io::ConfigDocument merge_overlay(const io::ConfigDocument& base, const io::ConfigDocument& overlay);

//! docs/ROS.md's table of the `ros:` section (key, default, unit, meaning), from SHARC_ROS_PARAMETERS.
[[nodiscard]] std::string ros_parameters_markdown();

//! Resolves `topic` in `ns`: absolute names ("/x") stay, relative ones become ns + "/" + topic.
[[nodiscard]] std::string resolve_topic(const std::string& ns, const std::string& topic);

}  // namespace sharc::ros1
