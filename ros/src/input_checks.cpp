#include "input_checks.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace sharc::ros1 {

namespace {

constexpr double kNsToS = 1e-9;

[[gnu::format(printf, 2, 3)]] void say(FaultText& out, const char* format, ...) noexcept {
  va_list args;
  va_start(args, format);
  std::vsnprintf(out.data(), out.size(), format, args);  // truncates, always NUL-terminated
  va_end(args);
}

// Names the first non-finite component of `v` ("NaN in wrench.force.x = nan"); false if all finite.
bool name_nonfinite(const double* v, int n, const char* field, const char* const* axes, FaultText& out) noexcept {
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(v[i])) continue;
    say(out, "%s in %s.%s (= %g)", std::isnan(v[i]) ? "NaN" : "infinity", field, axes[i], v[i]);
    return true;
  }
  return false;
}

constexpr const char* kXyz[] = {"x", "y", "z"};
constexpr const char* kXyzw[] = {"x", "y", "z", "w"};

// Frame and stamp, common to both streams. Returns true when the sample is refused.
bool check_header(const char* stream, const char* frame_key, const std::string& expected_frame,
                  std::string_view frame_id, std::int64_t stamp_ns, std::int64_t arrival_wall_ns,
                  std::int64_t previous_stamp_ns, const InputChecks& c, Verdict& v) noexcept {
  if (!expected_frame.empty() && frame_id != expected_frame) {
    v.refused = FaultKind::Frame;
    say(v.text, "%s in frame '%.*s'%s, expected '%s' (ros.%s; the node does no tf)", stream,
        static_cast<int>(frame_id.size()), frame_id.data(), frame_id.empty() ? " (unset)" : "",
        expected_frame.c_str(), frame_key);
    return true;
  }
  v.stamp = check_stamp(stamp_ns, arrival_wall_ns, previous_stamp_ns, c);
  v.lag_ns = stamp_ns != 0 ? arrival_wall_ns - stamp_ns : 0;
  const double lag_s = static_cast<double>(v.lag_ns) * kNsToS;
  const bool sensor = c.stamps == StampPolicy::Sensor;
  switch (v.stamp) {
    case StampVerdict::Ok: break;
    case StampVerdict::Unset:
      say(v.text, "%s header.stamp unset (0): %s", stream,
          sensor ? "cannot be dated (ros.stamp_policy: sensor)" : "ages from arrival time");
      break;
    case StampVerdict::Future:
      say(v.text, "%s header.stamp %.3f s ahead of the node's clock (ros.stamp_tolerance %.3f s)%s", stream,
          -lag_s, c.stamp_tolerance_s, sensor ? "" : "; ages from arrival time");
      break;
    case StampVerdict::Backwards:
      say(v.text, "%s header.stamp %.3f s before the previous one (reordered or replayed)%s", stream,
          static_cast<double>(previous_stamp_ns - stamp_ns) * kNsToS, sensor ? "" : "; ages from arrival time");
      break;
    case StampVerdict::Late:
      say(v.text, "%s header.stamp %.3f s old at arrival (watchdog %.3f s)%s", stream, lag_s, c.stamp_late_s,
          sensor ? ": stale" : "; ages from arrival time (ros.stamp_policy: arrival)");
      break;
  }
  // With sensor stamps a sample that cannot be dated, or is dated after the clock or before its
  // predecessor, is not acted on; a late one is, and ages past the watchdog.
  if (sensor && (v.stamp == StampVerdict::Unset || v.stamp == StampVerdict::Future ||
                 v.stamp == StampVerdict::Backwards)) {
    v.refused = FaultKind::Stamp;
    return true;
  }
  return false;
}

}  // namespace

StampVerdict check_stamp(std::int64_t stamp_ns, std::int64_t arrival_wall_ns, std::int64_t previous_stamp_ns,
                         const InputChecks& c) noexcept {
  if (stamp_ns == 0) return StampVerdict::Unset;
  const double lag_s = static_cast<double>(arrival_wall_ns - stamp_ns) * kNsToS;
  if (-lag_s > c.stamp_tolerance_s) return StampVerdict::Future;
  if (previous_stamp_ns != 0 && stamp_ns < previous_stamp_ns) return StampVerdict::Backwards;
  if (lag_s > c.stamp_late_s) return StampVerdict::Late;
  return StampVerdict::Ok;
}

Verdict check_pose_message(std::string_view frame_id, std::int64_t stamp_ns, std::int64_t arrival_wall_ns,
                           std::int64_t previous_stamp_ns, const Pose& pose, const InputChecks& c) noexcept {
  Verdict v;
  if (check_header("pose", "state_pose_frame", c.pose_frame, frame_id, stamp_ns, arrival_wall_ns,
                   previous_stamp_ns, c, v))
    return v;
  const Vec3& p = pose.position;
  const Quat& q = pose.orientation;
  if (name_nonfinite(p.data(), 3, "pose.position", kXyz, v.text) ||
      name_nonfinite(q.coeffs().data(), 4, "pose.orientation", kXyzw, v.text)) {
    v.refused = FaultKind::Value;
    return v;
  }
  if (const double norm = q.norm(); std::abs(norm - 1.0) >= 0.1) {
    v.refused = FaultKind::Value;
    say(v.text, "pose.orientation (x %g, y %g, z %g, w %g) has norm %.3f: not a unit quaternion", q.x(), q.y(),
        q.z(), q.w(), norm);
    return v;
  }
  if (const double reach = p.norm(); reach > c.max_reach_m) {
    v.refused = FaultKind::Reach;
    say(v.text, "pose.position (%g, %g, %g) m is %.3f m from the base, beyond ros.max_reach %.3f m%s", p.x(), p.y(),
        p.z(), reach, c.max_reach_m, reach * 1e-3 <= c.max_reach_m ? " (millimetres?)" : "");
    return v;
  }
  const Vec3 outside = (c.workspace_min - p).cwiseMax(p - c.workspace_max).cwiseMax(0.0);
  if (const double d = outside.norm(); d > c.workspace_margin_m) {
    v.refused = FaultKind::Reach;
    say(v.text,
        "pose.position (%g, %g, %g) m is %.3f m outside the workspace box (safety.workspace_min/max), "
        "beyond safety.measured_position_margin %.3f m",
        p.x(), p.y(), p.z(), d, c.workspace_margin_m);
    return v;
  }
  return v;
}

Verdict check_wrench_message(std::string_view frame_id, std::int64_t stamp_ns, std::int64_t arrival_wall_ns,
                             std::int64_t previous_stamp_ns, const Wrench& wrench, const InputChecks& c) noexcept {
  Verdict v;
  if (check_header("wrench", "state_wrench_frame", c.wrench_frame, frame_id, stamp_ns, arrival_wall_ns,
                   previous_stamp_ns, c, v))
    return v;
  if (name_nonfinite(wrench.force.data(), 3, "wrench.force", kXyz, v.text) ||
      name_nonfinite(wrench.torque.data(), 3, "wrench.torque", kXyz, v.text))
    v.refused = FaultKind::Value;
  return v;
}

}  // namespace sharc::ros1
