#include "messages.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <type_traits>

namespace sharc::ros1 {

Pose pose_from_msg(const geometry_msgs::Pose& msg) noexcept {
  Pose p;
  p.position = Vec3(msg.position.x, msg.position.y, msg.position.z);
  p.orientation = Quat(msg.orientation.w, msg.orientation.x, msg.orientation.y, msg.orientation.z);
  const double norm = p.orientation.norm();
  if (std::isfinite(norm) && std::abs(norm - 1.0) < 0.1) p.orientation.normalize();
  return p;
}

void pose_to_msg(const Pose& pose, geometry_msgs::Pose& msg) noexcept {
  msg.position.x = pose.position.x();
  msg.position.y = pose.position.y();
  msg.position.z = pose.position.z();
  msg.orientation.x = pose.orientation.x();
  msg.orientation.y = pose.orientation.y();
  msg.orientation.z = pose.orientation.z();
  msg.orientation.w = pose.orientation.w();
}

Wrench wrench_from_msg(const geometry_msgs::Wrench& msg) noexcept {
  return Wrench{Vec3(msg.force.x, msg.force.y, msg.force.z), Vec3(msg.torque.x, msg.torque.y, msg.torque.z)};
}

void wrench_to_msg(const Wrench& wrench, geometry_msgs::Wrench& msg) noexcept {
  msg.force.x = wrench.force.x();
  msg.force.y = wrench.force.y();
  msg.force.z = wrench.force.z();
  msg.torque.x = wrench.torque.x();
  msg.torque.y = wrench.torque.y();
  msg.torque.z = wrench.torque.z();
}

bool candidates_from_msg(const geometry_msgs::PoseArray& msg, std::size_t capacity, CandidateList& out,
                         std::string& why) {
  const std::size_t limit = capacity < kMaxCandidates ? capacity : kMaxCandidates;
  if (msg.poses.size() > limit) {
    why = std::to_string(msg.poses.size()) + " candidates, at most " + std::to_string(limit) +
          " fit";
    return false;
  }
  for (std::size_t i = 0; i < msg.poses.size(); ++i) {
    const auto& p = msg.poses[i].position;
    const Vec3 v(p.x, p.y, p.z);
    if (!v.allFinite()) {
      why = "candidate " + std::to_string(i) + " has a non-finite position";
      return false;
    }
    if (v.cwiseAbs().maxCoeff() > kMaxCandidateCoordinate) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "candidate %zu at (%g, %g, %g) m is beyond the controller's %g m bound", i,
                    v.x(), v.y(), v.z(), kMaxCandidateCoordinate);
      why = buf;
      return false;
    }
    out.positions_base[i] = v;
  }
  out.count = msg.poses.size();
  return true;
}

std::string join_names(const std::vector<std::string>& names, char separator) {
  std::string s;
  for (const auto& n : names) {
    if (!s.empty()) s += separator;
    s += n;
  }
  return s;
}

namespace {

using nlohmann::json;

json vec3(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }  // NaN dumps as null

json features(const Features& f) {
  return {{"force_norm", f.force_norm}, {"distance", f.distance}, {"angle", f.angle}};
}

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[192];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

json stream_json(const StreamStats& s) {
  json stamps = json::object();
  for (std::size_t v = 1; v < kNumStampVerdicts; ++v)
    stamps[std::string(to_string(static_cast<StampVerdict>(v)))] = s.stamp_counts[v];
  return {{"received", s.received}, {"refused", s.refused}, {"stamp_lag", s.last_lag_s},
          {"stamp_anomalies", stamps}};
}

}  // namespace

std::string hold_cause(const CycleSnapshot& snap, const StatusContext& ctx) {
  switch (snap.status) {
    case Status::Ok: return "";
    case Status::Taring: return "taring the force sensor";
    case Status::AwaitingRelease: return "the release check (start-up, or after a tare)";
    case Status::InvalidInput:
      if (!empty(snap.pose_fault)) return "pose refused: " + std::string(view(snap.pose_fault));
      if (!empty(snap.wrench_fault)) return "wrench refused: " + std::string(view(snap.wrench_fault));
      return "a non-finite or out-of-range input (time step or sample age)";
    case Status::StaleSensor:
      if (snap.watchdog)
        return format("newest sample %.3f s old (watchdog %.3f s)", std::max(snap.pose_age_s, snap.wrench_age_s),
                      ctx.watchdog_timeout_s);
      return "a stale sensor (samples fresh again)";
    case Status::ProtectiveStop: return format("force above safety.force_limit %g N", ctx.force_limit_N);
    case Status::NonFiniteRecovered: return "an internal value became non-finite; the last good state was restored";
    case Status::TrackingError:
      return format("the robot is %.3f m from its command (safety.tracking_error_limit %g m); the command follows it",
                    snap.tracking_error, ctx.tracking_error_limit_m);
  }
  return "";
}

std::string releases_when(const CycleSnapshot& snap, const StatusContext& ctx) {
  const std::string check = format("|force_measured| <= %g N for %g s", ctx.release_force_N, ctx.release_time_s);
  const std::string progress = format(" (now %.2f N, %.3f s of %g s)", snap.force_measured_base.norm(),
                                      snap.release_elapsed, ctx.release_time_s);
  switch (snap.status) {
    case Status::Ok: return "";
    case Status::Taring:
      return "after wrench.tare_samples = " + std::to_string(ctx.tare_samples) + " samples, then " + check;
    case Status::InvalidInput:
      return snap.latch == Latch::None ? "the next valid input" : "the next valid input, then " + check + progress;
    case Status::StaleSensor:
      if (snap.watchdog) return "fresh samples, then " + check;
      return check + progress;
    case Status::AwaitingRelease:
    case Status::ProtectiveStop:
    case Status::TrackingError: return check + progress;
    case Status::NonFiniteRecovered: return "the next cycle";
  }
  return "";
}

std::string waiting_for(const CycleSnapshot& snap) {
  if (snap.commanding) return "";
  std::string w(to_string(snap.waiting_for));
  if (!empty(snap.pose_fault)) w += "; pose refused: " + std::string(view(snap.pose_fault));
  if (!empty(snap.wrench_fault)) w += "; wrench refused: " + std::string(view(snap.wrench_fault));
  return w;
}

std::string describe(const RefusedRequest& r) {
  switch (r.reason) {
    case Refusal::None: return "";
    case Refusal::NoSuchCandidate:
      return "~select_target " + std::to_string(r.value) + " refused: " +
             (r.candidates == 0 ? std::string("there are no candidates")
                                : "no such candidate (" + std::to_string(r.candidates) + " candidates, 0.." +
                                      std::to_string(r.candidates - 1) + ")");
    case Refusal::ControllerRefused:
      return "~candidates (" + std::to_string(r.value) + " targets) refused by the controller";
    case Refusal::ForceAboveRelease:
      return format("~tare refused: the measured force %.2f N is above safety.release_force", r.force_N) +
             " (a tare under a push makes the push the new zero): let go first";
    case Refusal::NotCommanding: return "~tare refused: the controller has not started (no valid state yet)";
  }
  return "";
}

namespace {

// The status keys of the Output fields whose C++ names the status has always spelt otherwise.
struct StatusKey {
  std::string_view field, key;
};
constexpr StatusKey kStatusKeys[] = {{"force_base", "force"}, {"force_measured_base", "force_measured"}};

// Writes each Output field of the snapshot that kStatusExclusions does not exclude.
struct StatusFields {
  json& j;
  const StatusContext& ctx;
  std::size_t num_classes;
  std::string key{};

  void operator()(const Pose& p) {  // the command: "x_command" and "orientation_command" [x, y, z, w]
    j["x_command"] = vec3(p.position);
    j["orientation_command"] = json::array({p.orientation.x(), p.orientation.y(), p.orientation.z(), p.orientation.w()});
  }
  void operator()(const Twist& t) {  // the command: "velocity_command" and "angular_velocity_command"
    j["velocity_command"] = vec3(t.linear);
    j["angular_velocity_command"] = vec3(t.angular);
  }
  void operator()(const Vec3& v) { j[key] = vec3(v); }
  void operator()(const Features& f) { j[key] = features(f); }
  void operator()(const Posteriors& p) {
    json posteriors = json::object();
    for (std::size_t c = 0; c < num_classes && c < ctx.class_names.size(); ++c) posteriors[ctx.class_names[c]] = p[c];
    j[key] = posteriors;
  }
  void operator()(const Counters& c) {
    json counters = json::object();
    Counters::visit_fields(c, [&](const FieldInfo& f, std::uint64_t n) { counters[std::string(f.name)] = n; });
    j[key] = counters;
  }
  void operator()(Behaviour b) { j[key] = std::string(to_string(b)); }
  void operator()(Mode m) { j[key] = std::string(to_string(m)); }
  void operator()(Status s) { j[key] = std::string(to_string(s)); }
  void operator()(Latch l) { j[key] = std::string(to_string(l)); }
  void operator()(std::span<const CandidateState>) {}  // excluded: see kStatusExclusions
  template <class Number>
    requires std::is_arithmetic_v<Number>
  void operator()(Number x) {
    j[key] = x;
  }
};

void write_output_fields(const CycleSnapshot& snap, const StatusContext& ctx, json& j) {
  StatusFields writer{j, ctx, snap.num_classes};
  Output::visit_fields(static_cast<const Output&>(snap), [&](const FieldInfo& info, const auto& value) {
    if (excluded(kStatusExclusions, info.name)) return;
    writer.key = std::string(info.name);
    for (const StatusKey& k : kStatusKeys)
      if (k.field == info.name) writer.key = std::string(k.key);
    writer(value);
  });
}

}  // namespace

void write_status_json(const CycleSnapshot& snap, const StatusContext& ctx, const NodeStats& node, std::string& out) {
  json j;
  j["stamp"] = static_cast<double>(snap.stamp_wall_ns) * 1e-9;
  j["cycle"] = snap.cycle;
  j["status"] = snap.controller_ran ? std::string(to_string(snap.status)) : std::string("waiting");
  j["commanding"] = snap.commanding;
  j["waiting_for"] = snap.commanding ? json(nullptr) : json(waiting_for(snap));
  if (snap.commanding && snap.status != Status::Ok) {
    j["hold"] = {{"cause", hold_cause(snap, ctx)},
                 {"latch", std::string(to_string(snap.latch))},
                 {"releases_when", releases_when(snap, ctx)},
                 {"release_elapsed", snap.release_elapsed},
                 {"force_measured_norm", snap.force_measured_base.norm()}};
  } else {
    j["hold"] = nullptr;
  }
  j["watchdog"] = snap.watchdog;
  j["watchdog_timeout"] = ctx.watchdog_timeout_s;
  j["wrench_age"] = snap.wrench_age_s;
  j["pose_age"] = snap.pose_age_s;
  j["negative_ages"] = snap.negative_ages;
  j["stamp_policy"] = std::string(to_string(ctx.stamps));
  j["shared"] = snap.shared_enabled;
  write_output_fields(snap, ctx, j);
  j["reached_target"] = snap.last_reached_target;
  json candidates = json::array();
  for (std::size_t i = 0; i < snap.num_candidates; ++i) {
    const CandidateSnapshot& c = snap.candidate_copies[i];
    candidates.push_back({{"position", vec3(c.position_base)},
                          {"path_start", vec3(c.path_start_base)},
                          {"behaviour", std::string(to_string(c.behaviour))},
                          {"features", features(c.features)},
                          {"belief", c.belief},
                          {"selectable", c.selectable},
                          {"selected", c.selected},
                          {"learned", c.learned}});
  }
  j["candidates"] = candidates;
  json places = json::array();
  std::size_t promoted = 0;
  for (std::size_t i = 0; i < snap.num_learned; ++i) {
    const PlaceState& p = snap.learned_places[i];
    promoted += p.promoted ? 1 : 0;
    places.push_back({{"position", vec3(p.position)},
                      {"visits", p.visits},
                      {"idle", p.idle},
                      {"confidence", p.confidence},
                      {"promoted", p.promoted}});
  }
  j["learned"] = {{"places", places}, {"promoted", promoted}};
  json in_force = json::object();
  LiveParameters::visit(snap.live, [&](std::string_view key, const auto& value) {
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(value)>, Vec3>)
      in_force[std::string(key)] = vec3(value);
    else
      in_force[std::string(key)] = value;
  });
  j["live"] = {{"in_force", in_force},
               {"changes_accepted", node.live.accepted},
               {"changes_refused", node.live.refused},
               {"last_refused", empty(node.live.last_refused) ? json(nullptr)
                                                              : json(std::string(view(node.live.last_refused)))}};
  j["rejected_requests"] = snap.rejected_requests + node.requests_refused;
  j["requests"] = {{"refused_by_controller", snap.rejected_requests},
                   {"refused_by_node", node.requests_refused},
                   {"candidate_sets_accepted", snap.candidate_sets_accepted},
                   {"last_refused", snap.last_refused.reason != Refusal::None ? json(describe(snap.last_refused))
                                                                             : json(nullptr)},
                   {"last_refused_by_node", empty(node.last_refused) ? json(nullptr)
                                                                     : json(std::string(view(node.last_refused)))}};
  j["input"] = {{"pose", stream_json(node.pose)},
                {"wrench", stream_json(node.wrench)},
                {"pose_refused", empty(snap.pose_fault) ? json(nullptr) : json(std::string(view(snap.pose_fault)))},
                {"wrench_refused",
                 empty(snap.wrench_fault) ? json(nullptr) : json(std::string(view(snap.wrench_fault)))}};
  j["loop"] = {{"missed_deadlines", snap.loop.missed_deadlines},
               {"lateness_us", static_cast<double>(snap.loop.lateness_ns) * 1e-3},
               {"max_lateness_us", static_cast<double>(snap.loop.max_lateness_ns) * 1e-3},
               {"dt_us", static_cast<double>(snap.loop.dt_ns) * 1e-3}};
  // Strings from the model file (class names) are not trusted to be UTF-8: replace what is not.
  out = j.dump(-1, ' ', false, json::error_handler_t::replace);
}

Rgba behaviour_colour(Behaviour b) noexcept {
  switch (b) {
    case Behaviour::Accompany: return {0.2F, 0.4F, 1.0F, 1.0F};
    case Behaviour::Opposite: return {0.9F, 0.1F, 0.1F, 1.0F};
    case Behaviour::Coinciding: return {0.1F, 0.8F, 0.2F, 1.0F};
    case Behaviour::CoincidingDeviation: return {1.0F, 0.6F, 0.0F, 1.0F};
    case Behaviour::None: break;
  }
  return {0.6F, 0.6F, 0.6F, 1.0F};
}

MarkerBuilder::MarkerBuilder(std::string frame_id, double lifetime_s)
    : frame_id_(std::move(frame_id)), lifetime_(lifetime_s) {
  // 3 markers per candidate and 2 per learned place, X_t, the force, and deletions of up to all of them.
  array_.markers.reserve(10 * kMaxCandidates + 2);
}

visualization_msgs::Marker& MarkerBuilder::next(const char* ns, int id, int type, const ros::Time& stamp) {
  if (used_ == array_.markers.size()) array_.markers.emplace_back();
  visualization_msgs::Marker& m = array_.markers[used_++];
  m.header.frame_id = frame_id_;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.lifetime = lifetime_;
  m.frame_locked = false;
  m.points.clear();
  m.colors.clear();
  m.text.clear();
  m.pose = geometry_msgs::Pose{};
  m.pose.orientation.w = 1.0;
  return m;
}

geometry_msgs::Point point_to_msg(const Vec3& v) noexcept {
  geometry_msgs::Point p;
  p.x = v.x();
  p.y = v.y();
  p.z = v.z();
  return p;
}

namespace {
void colour(visualization_msgs::Marker& m, const Rgba& c, float alpha) {
  m.color.r = c.r;
  m.color.g = c.g;
  m.color.b = c.b;
  m.color.a = alpha;
}
}  // namespace

const visualization_msgs::MarkerArray& MarkerBuilder::build(const CycleSnapshot& snap, const ros::Time& stamp) {
  using visualization_msgs::Marker;
  used_ = 0;
  for (std::size_t i = 0; i < snap.num_candidates; ++i) {
    const CandidateSnapshot& c = snap.candidate_copies[i];
    const int id = static_cast<int>(i);
    const Rgba rgba = behaviour_colour(c.behaviour);
    // Opacity says how selectable, size how believed: a candidate the operator is believed to head for
    // grows from 4 cm toward 8 cm.
    const float alpha = c.selectable ? 1.0F : 0.35F;

    Marker& sphere = next("candidates", id, Marker::SPHERE, stamp);
    pose_to_msg(Pose{c.position_base, Quat::Identity()}, sphere.pose);
    const double d = 0.04 + 0.04 * std::clamp(c.belief, 0.0, 1.0);
    sphere.scale.x = sphere.scale.y = sphere.scale.z = d;
    colour(sphere, rgba, alpha);

    Marker& path = next("virtual_paths", id, Marker::ARROW, stamp);
    path.points.push_back(point_to_msg(c.path_start_base));
    path.points.push_back(point_to_msg(c.position_base));
    path.scale.x = c.selected ? 0.012 : 0.006;  // shaft diameter [m]
    path.scale.y = 0.02;                        // head diameter
    path.scale.z = 0.03;                        // head length
    colour(path, rgba, alpha);

    Marker& label = next("labels", id, Marker::TEXT_VIEW_FACING, stamp);
    pose_to_msg(Pose{c.position_base + Vec3(0.0, 0.0, 0.06), Quat::Identity()}, label.pose);
    label.scale.z = 0.03;  // text height [m]
    label.text = (c.learned ? "L" : "T") + std::to_string(i) + " " + std::string(to_string(c.behaviour)) +
                 format(" %.0f%%", 100.0 * c.belief) + (c.selected ? " *" : "");
    colour(label, Rgba{1.0F, 1.0F, 1.0F, 1.0F}, alpha);
  }
  // Candidates that went away since the last picture.
  for (std::size_t i = snap.num_candidates; i < previous_candidates_; ++i) {
    for (const char* ns : {"candidates", "virtual_paths", "labels"}) {
      Marker& m = next(ns, static_cast<int>(i), Marker::SPHERE, stamp);
      m.action = Marker::DELETE;
    }
  }
  previous_candidates_ = snap.num_candidates;

  // Learned places: a teal cube (a given candidate is a sphere), opaque once promoted to a candidate,
  // its label the visit count.
  for (std::size_t i = 0; i < snap.num_learned; ++i) {
    const PlaceState& p = snap.learned_places[i];
    const int id = static_cast<int>(i);
    const float alpha = p.promoted ? 0.9F : 0.35F;
    Marker& cube = next("learned_places", id, Marker::CUBE, stamp);
    pose_to_msg(Pose{p.position, Quat::Identity()}, cube.pose);
    cube.scale.x = cube.scale.y = cube.scale.z = 0.03;
    colour(cube, Rgba{0.0F, 0.75F, 0.7F, 1.0F}, alpha);
    Marker& text = next("learned_labels", id, Marker::TEXT_VIEW_FACING, stamp);
    pose_to_msg(Pose{p.position - Vec3(0.0, 0.0, 0.04), Quat::Identity()}, text.pose);
    text.scale.z = 0.025;
    text.text = "learned, " + std::to_string(p.visits) + (p.visits == 1 ? " visit" : " visits") + (p.promoted ? "" : " (not yet a candidate)");
    colour(text, Rgba{0.0F, 0.9F, 0.85F, 1.0F}, alpha);
  }
  for (std::size_t i = snap.num_learned; i < previous_learned_; ++i) {
    for (const char* ns : {"learned_places", "learned_labels"}) {
      Marker& m = next(ns, static_cast<int>(i), Marker::CUBE, stamp);
      m.action = Marker::DELETE;
    }
  }
  previous_learned_ = snap.num_learned;

  Marker& target = next("x_target", 0, Marker::SPHERE, stamp);
  pose_to_msg(Pose{snap.x_target, Quat::Identity()}, target.pose);
  target.scale.x = target.scale.y = target.scale.z = 0.025;
  colour(target, Rgba{1.0F, 1.0F, 1.0F, 1.0F}, snap.commanding ? 0.9F : 0.0F);

  Marker& force = next("force", 0, Marker::ARROW, stamp);
  force.points.push_back(point_to_msg(snap.pose_command.position));
  force.points.push_back(point_to_msg(snap.pose_command.position + kForceScale * snap.force_measured_base));
  force.scale.x = 0.01;
  force.scale.y = 0.02;
  force.scale.z = 0.02;
  colour(force, Rgba{1.0F, 0.0F, 1.0F, 1.0F}, snap.commanding ? 1.0F : 0.0F);

  array_.markers.resize(used_);
  return array_;
}

void posteriors_to_msg(const CycleSnapshot& snap, const std::string& label, std_msgs::Float64MultiArray& msg) {
  if (msg.layout.dim.size() != 1) msg.layout.dim.resize(1);
  msg.layout.dim[0].label = label;
  msg.layout.dim[0].size = static_cast<std::uint32_t>(snap.num_classes);
  msg.layout.dim[0].stride = static_cast<std::uint32_t>(snap.num_classes);
  msg.layout.data_offset = 0;
  msg.data.resize(snap.num_classes);
  for (std::size_t c = 0; c < snap.num_classes; ++c) msg.data[c] = snap.posteriors[c];
}

}  // namespace sharc::ros1
