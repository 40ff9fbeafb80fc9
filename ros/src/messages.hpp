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

#include <string>
#include <vector>

namespace sharc::ros1 {

//! A geometry_msgs pose as a sharc Pose. A quaternion within 10 % of unit length is normalised
//! (message quaternions are rounded floats); anything else, and non-finite values, is passed on
//! unchanged so the core rejects it visibly (Status::InvalidInput) instead of the adapter hiding it.
[[nodiscard]] Pose pose_from_msg(const geometry_msgs::Pose& msg) noexcept;
void pose_to_msg(const Pose& pose, geometry_msgs::Pose& msg) noexcept;
//! Non-finite values pass through (the core holds on them); a NaN is never zeroed silently.
[[nodiscard]] Wrench wrench_from_msg(const geometry_msgs::Wrench& msg) noexcept;
void wrench_to_msg(const Wrench& wrench, geometry_msgs::Wrench& msg) noexcept;

//! Candidate targets from a PoseArray (positions only; orientations are ignored: targets are points).
//! Returns false, with the reason in `why`, for more than `capacity` poses or a non-finite position.
[[nodiscard]] bool candidates_from_msg(const geometry_msgs::PoseArray& msg, std::size_t capacity,
                                       CandidateList& out, std::string& why);

//! Class names of a model as one label ("accompany|opposite|..."), for Float64MultiArray layouts.
[[nodiscard]] std::string join_names(const std::vector<std::string>& names, char separator = '|');

//! Writes the node's status as one JSON object into `out` (cleared first; reuses its capacity):
//! {"stamp": s, "cycle": n, "status": "ok", "watchdog": false, "watchdog_timeout": s,
//!  "wrench_age": s, "pose_age": s, "commanding": true, "shared": true, "mode": "active",
//!  "behaviour": "coinciding", "selected_target": i, "reached_target": i, "features_target": i,
//!  "posteriors": {"accompany": p, ...}, "features": {"force_norm": N, "distance": m, "angle": rad},
//!  "force": [x, y, z], "x_target": [x, y, z], "x_command": [x, y, z], "saturated": false,
//!  "candidates": [{"position": [...], "behaviour": "...", "selectable": true, "selected": false}, ...],
//!  "counters": {...}, "loop": {"missed_deadlines": n, "max_lateness_us": us, "dt_us": us}}
void write_status_json(const CycleSnapshot& snap, const std::vector<std::string>& class_names,
                       double watchdog_timeout_s, std::string& out);

//! RGBA colour of a behaviour in the markers (Fig. 4): none grey, accompany blue, opposite red,
//! coinciding green, coinciding_deviation orange.
struct Rgba {
  float r, g, b, a;
};
[[nodiscard]] Rgba behaviour_colour(Behaviour b) noexcept;

//! Builds the rviz picture of one cycle: per candidate a sphere (larger when selected, faint when not
//! selectable), the virtual path as an arrow from the decision start, a text label, all coloured by
//! the class of that candidate's path; plus X_t and the operator force at the commanded position.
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
};

//! Fills a posteriors message (layout label: the class names) without reallocating once sized.
void posteriors_to_msg(const CycleSnapshot& snap, const std::string& label, std_msgs::Float64MultiArray& msg);

}  // namespace sharc::ros1
