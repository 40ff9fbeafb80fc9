#pragma once
//! Translation between ROS messages and sharc's types, and the node's output messages (status JSON,
//! rviz markers). No control law here: the adapter only converts and formats.

#include "rt_loop.hpp"
#include "snapshot.hpp"

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/Wrench.h>
#include <ros/time.h>
#include <std_msgs/Float64MultiArray.h>
#include <visualization_msgs/MarkerArray.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sharc::ros1 {

//! A geometry_msgs pose as a sharc Pose. A quaternion within 10 % of unit length is normalised
//! (message quaternions are rounded floats); anything else, and non-finite values, is passed on
//! unchanged so the core rejects it visibly (Status::InvalidInput) instead of the adapter hiding it.
[[nodiscard]] Pose pose_from_msg(const geometry_msgs::Pose& msg) noexcept;
void pose_to_msg(const Pose& pose, geometry_msgs::Pose& msg) noexcept;
//! A position as a geometry_msgs point (markers' vertices and positions).
[[nodiscard]] geometry_msgs::Point point_to_msg(const Vec3& v) noexcept;
//! Non-finite values pass through (the core holds on them); a NaN is never zeroed silently.
[[nodiscard]] Wrench wrench_from_msg(const geometry_msgs::Wrench& msg) noexcept;
void wrench_to_msg(const Wrench& wrench, geometry_msgs::Wrench& msg) noexcept;

//! Candidate targets from a PoseArray (positions only; orientations are ignored: targets are points).
//! Returns false, with the reason in `why`, for more than `capacity` poses, or a position that is
//! non-finite or has a coordinate beyond kMaxCandidateCoordinate (what the controller would refuse).
[[nodiscard]] bool candidates_from_msg(const geometry_msgs::PoseArray& msg, std::size_t capacity,
                                       CandidateList& out, std::string& why);

//! Class names of a model as one label ("accompany|opposite|..."), for Float64MultiArray layouts.
[[nodiscard]] std::string join_names(const std::vector<std::string>& names, char separator = '|');

//! What the status needs besides the snapshot: names and limits from the configuration.
struct StatusContext {
  std::vector<std::string> class_names;
  double watchdog_timeout_s = 0.1;
  double release_force_N = 2.0;
  double release_time_s = 0.2;
  double force_limit_N = 140.0;
  double tracking_error_limit_m = 0.05;
  int tare_samples = 0;
  StampPolicy stamps = StampPolicy::Arrival;
};

//! What the callbacks saw of one state stream (the spinner thread counts; the publisher reads a copy).
struct StreamStats {
  std::uint64_t received = 0;
  std::uint64_t refused = 0;
  std::array<std::uint64_t, kNumStampVerdicts> stamp_counts{};  //!< by StampVerdict (index 0: ok)
  double last_lag_s = 0.0;  //!< node wall clock at arrival - header.stamp of the newest message [s]
};
//! Live parameter changes asked for (dynamic_reconfigure), as the spinner thread saw them.
struct LiveStats {
  std::uint64_t accepted = 0;  //!< changes the core accepted (in force from the next cycle)
  std::uint64_t refused = 0;   //!< changes the core refused: nothing changed
  FaultText last_refused{};    //!< the newest refusal, naming the field
};
//! The callbacks' own counts (fixed size: handed to the publisher through a triple buffer).
struct NodeStats {
  StreamStats pose, wrench;
  std::uint64_t requests_refused = 0;  //!< refused in the callbacks (frame, size, values)
  FaultText last_refused{};            //!< the newest of them, as logged
  LiveStats live{};
};

//! Why the node holds, from the snapshot's status ("" when not holding), and what releases the hold
//! ("|force_measured| <= 2 N for 0.2 s (now 10.00 N, 0.000 s of 0.2 s)", ...).
[[nodiscard]] std::string hold_cause(const CycleSnapshot& snap, const StatusContext& ctx);
[[nodiscard]] std::string releases_when(const CycleSnapshot& snap, const StatusContext& ctx);
//! What the node waits for before commanding ("" once it commands), with the refusals that keep it.
[[nodiscard]] std::string waiting_for(const CycleSnapshot& snap);
//! A refused request in words, naming the request, the value and the reason.
[[nodiscard]] std::string describe(const RefusedRequest& r);

//! Output fields that ~status writes otherwise than as they are in the snapshot's Output, and why.
inline constexpr FieldExclusion kStatusExclusions[] = {
    {"status", "\"status\" is \"waiting\" until the controller has run"},
    {"reached_target", "\"reached_target\" is the last candidate reached: a cycle's own is gone by the next publication"},
    {"candidates", "\"candidates\" are the snapshot's copies: the Output's span points into the controller"},
    {"num_classes", "\"posteriors\" has one key per class"},
};

//! Writes the node's status as one JSON object into `out` (nlohmann-json; non-finite numbers are null):
//! {"stamp": s, "cycle": n, "status": "ok" | the core's Status | "waiting" (the controller has not run),
//!  "commanding": bool, "waiting_for": "..." | null, "hold": {"cause", "latch", "releases_when",
//!  "release_elapsed", "force_measured_norm"} | null, "watchdog": bool, "watchdog_timeout": s,
//!  "wrench_age": s, "pose_age": s, "negative_ages": n, "stamp_policy": "arrival", "shared": bool,
//!  every field of the Output table by its name (sharc/controller.hpp: "mode", "behaviour",
//!  "selected_target", "features_target", "guidance", "tank_level", "counters": {...}, ...; except those
//!  of kStatusExclusions), the pose command as "x_command" and "orientation_command" [x, y, z, w], the
//!  twist as "velocity_command" and "angular_velocity_command", "force" (force_base, acted on) and
//!  "force_measured", "posteriors": {class: p}, "reached_target" (the last reached), "candidates": [...],
//!  "rejected_requests": n, "requests": {...}, "input": {"pose": {...}, "wrench": {...}, "pose_refused",
//!  "wrench_refused"}, "loop": {...}}
void write_status_json(const CycleSnapshot& snap, const StatusContext& ctx, const NodeStats& node, std::string& out);

//! RGBA colour of a behaviour in the markers (Fig. 4): none grey, accompany blue, opposite red,
//! coinciding green, coinciding_deviation orange.
struct Rgba {
  float r, g, b, a;
};
[[nodiscard]] Rgba behaviour_colour(Behaviour b) noexcept;

//! Builds the rviz picture of one cycle: per candidate a sphere (larger when selected, faint when not
//! selectable), the virtual path as an arrow from the decision start, a text label ("T0" given, "L2"
//! learned), all coloured by the class of that candidate's path; per learned place a teal cube with
//! its visit count (faint until promoted); plus X_t and the operator force at the commanded position.
//! Markers of candidates that disappeared are deleted. The array's capacity is reserved up front.
class MarkerBuilder {
 public:
  MarkerBuilder(std::string frame_id, double lifetime_s);
  const visualization_msgs::MarkerArray& build(const CycleSnapshot& snap, const ros::Time& stamp);

  static constexpr double kForceScale = 0.01;  //!< force arrow length per newton [m/N]

 private:
  visualization_msgs::Marker& next(const char* ns, int id, int type, const ros::Time& stamp);

  std::string frame_id_;
  ros::Duration lifetime_;
  visualization_msgs::MarkerArray array_;
  std::size_t used_ = 0;
  std::size_t previous_candidates_ = 0;
  std::size_t previous_learned_ = 0;
};

//! Fills a posteriors message (layout label: the class names) without reallocating once sized.
void posteriors_to_msg(const CycleSnapshot& snap, const std::string& label, std_msgs::Float64MultiArray& msg);

}  // namespace sharc::ros1
