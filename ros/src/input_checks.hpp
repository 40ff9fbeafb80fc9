#pragma once
//! What sharc_node checks on each state message before the control loop may act on it: the frame, the
//! header stamp, and the values (finite, a unit quaternion, a position the robot can be at). A refusal
//! is written as a short text into the sample (fixed size: it crosses to the loop in a triple buffer);
//! the loop then gives the core an invalid input, so the core holds (or does not start), and the text
//! goes to ~status and the log. Each text names the field, the value and the limit it broke.
//! No ROS types here: the callbacks pass what they read from the message.

#include "sharc/types.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace sharc::ros1 {

//! A NUL-terminated reason; empty (first char NUL) when there is none.
inline constexpr std::size_t kFaultChars = 192;
using FaultText = std::array<char, kFaultChars>;
[[nodiscard]] inline bool empty(const FaultText& t) noexcept { return t[0] == '\0'; }
[[nodiscard]] inline std::string_view view(const FaultText& t) noexcept {
  std::size_t n = 0;
  while (n < t.size() && t[n] != '\0') ++n;
  return {t.data(), n};
}

//! Where a sample's age comes from.
enum class StampPolicy : std::uint8_t {
  Arrival,  //!< the node's monotonic clock at arrival; header stamps are checked and warned about only
  Sensor,   //!< header.stamp (the robot's clock must be synchronised with the node's): unset, future
            //!< and backward stamps are refused, and a delayed stream ages (and trips the watchdog)
};
[[nodiscard]] constexpr std::string_view to_string(StampPolicy p) noexcept {
  return p == StampPolicy::Sensor ? "sensor" : "arrival";
}

//! What a header stamp says compared with the node's wall clock at arrival and the stream's previous
//! stamp.
enum class StampVerdict : std::uint8_t {
  Ok = 0,
  Unset,      //!< stamp zero: the sender did not set it
  Late,       //!< older than stamp_late_s (the watchdog timeout) when it arrived
  Future,     //!< more than stamp_tolerance_s ahead of the node's clock
  Backwards,  //!< earlier than the stream's previous stamp (reordered or replayed)
};
inline constexpr std::size_t kNumStampVerdicts = 5;
[[nodiscard]] constexpr std::string_view to_string(StampVerdict v) noexcept {
  switch (v) {
    case StampVerdict::Ok: return "ok";
    case StampVerdict::Unset: return "unset";
    case StampVerdict::Late: return "late";
    case StampVerdict::Future: return "future";
    case StampVerdict::Backwards: return "backwards";
  }
  return "unknown";
}

//! Why a sample was refused (one log gate each).
enum class FaultKind : std::uint8_t { None = 0, Frame, Stamp, Value, Reach };
inline constexpr std::size_t kNumFaultKinds = 5;

struct InputChecks {
  std::string pose_frame = "iiwa_link_0";     //!< "" accepts any
  std::string wrench_frame = "iiwa_link_ee";  //!< "" accepts any
  StampPolicy stamps = StampPolicy::Arrival;
  double stamp_tolerance_s = 0.05;
  double stamp_late_s = 0.1;
  double max_reach_m = 1.4;         //!< |position| from the base origin
  double workspace_margin_m = 0.10;  //!< distance outside the workspace box (safety.measured_position_margin)
  Vec3 workspace_min{-0.85, -0.85, 0.10};
  Vec3 workspace_max{0.85, 0.85, 1.20};
};

//! The outcome of checking one message.
struct Verdict {
  FaultKind refused = FaultKind::None;  //!< None: the loop may use the sample
  StampVerdict stamp = StampVerdict::Ok;
  std::int64_t lag_ns = 0;              //!< arrival wall time - stamp (0 when unset)
  FaultText text{};                     //!< the refusal; else, with a stamp anomaly, the warning; else empty
};

[[nodiscard]] StampVerdict check_stamp(std::int64_t stamp_ns, std::int64_t arrival_wall_ns,
                                       std::int64_t previous_stamp_ns, const InputChecks& c) noexcept;

//! A measured pose (`frame_id`, header stamp [ns since the epoch, 0 unset]) arriving at
//! `arrival_wall_ns`; `previous_stamp_ns` is the stream's last stamp (0: none).
[[nodiscard]] Verdict check_pose_message(std::string_view frame_id, std::int64_t stamp_ns,
                                         std::int64_t arrival_wall_ns, std::int64_t previous_stamp_ns,
                                         const Pose& pose, const InputChecks& c) noexcept;
//! The same for a sensor wrench (its values must be finite).
[[nodiscard]] Verdict check_wrench_message(std::string_view frame_id, std::int64_t stamp_ns,
                                           std::int64_t arrival_wall_ns, std::int64_t previous_stamp_ns,
                                           const Wrench& wrench, const InputChecks& c) noexcept;

}  // namespace sharc::ros1
