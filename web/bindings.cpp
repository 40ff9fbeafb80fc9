// The JavaScript face of the WebAssembly build (embind). Two classes:
//   Session        the page: src/web/session.hpp (controller + ideal plant + mouse spring / simulated
//                  operator), with its state as one plain object per frame;
//   CoreController the bare sharc::Controller, one update() per input row, for the test that compares
//                  this build with `sharc replay` (web/test/replay_equivalence.mjs).
// Both start from the bundle embedded at link time: config/default.yaml as JSON (written by
// `sharc config --json`, the CLI's YAML reader) and models/default.json, read with the CLI's model reader.
// No exception crosses into JavaScript: errors come back as text.

#include "io/config_json.hpp"
#include "io/model_json.hpp"
#include "web/session.hpp"

#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <fstream>
#include <memory>
#include <sstream>

using emscripten::val;

namespace sharc::web {

namespace {

struct Bundle {
  ControllerConfig config;
  std::optional<MlpModel> model;
  std::string error;  //!< "" when both loaded
};

Bundle load_bundle() {
  Bundle b;
  try {
    const char* path = "/bundle/config.json";
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    b.config = io::config_from_json_text(text.str(), path);
    b.model = io::load_model("/bundle/default.json").model;
  } catch (const std::exception& e) {
    b.error = e.what();
  }
  return b;
}

val vec3(const Vec3& v) {
  val a = val::array();
  for (int i = 0; i < 3; ++i) a.call<void>("push", v[i]);
  return a;
}

val posteriors(const Posteriors& p, std::size_t n) {
  val a = val::array();
  for (std::size_t k = 0; k < n; ++k) a.call<void>("push", p[k]);
  return a;
}

std::string name(Mode m) { return std::string(to_string(m)); }
std::string name(Status s) { return std::string(to_string(s)); }
std::string name(Behaviour b) { return std::string(to_string(b)); }

val features(const Features& f) {
  val o = val::object();
  o.set("force_norm", f.force_norm);
  o.set("distance", f.distance);
  o.set("angle", f.angle);
  return o;
}

val counters(const Counters& c) {
  val o = val::object();
  o.set("cycles", static_cast<double>(c.cycles));
  o.set("invalid_inputs", static_cast<double>(c.invalid_inputs));
  o.set("protective_stops", static_cast<double>(c.protective_stops));
  o.set("nonfinite_recoveries", static_cast<double>(c.nonfinite_recoveries));
  o.set("targets_selected", static_cast<double>(c.targets_selected));
  o.set("targets_reached", static_cast<double>(c.targets_reached));
  o.set("decision_restarts", static_cast<double>(c.decision_restarts));
  o.set("target_switches", static_cast<double>(c.target_switches));
  o.set("targets_released", static_cast<double>(c.targets_released));
  o.set("overrides", static_cast<double>(c.overrides));
  return o;
}

}  // namespace

class WebSession {
 public:
  WebSession() {
    Bundle b = load_bundle();
    error_ = b.error;
    if (!error_.empty()) return;
    try {
      classes_ = b.model ? b.model->class_names : std::vector<std::string>{};
      session_ = std::make_unique<Session>(b.config, std::move(b.model));
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }

  std::string error() const { return error_; }
  bool ok() const { return session_ != nullptr; }

  void grab(double x, double y) { if (session_) session_->grab(x, y); }
  void release() { if (session_) session_->release(); }
  void set_watch(bool on) { if (session_) session_->set_watch(on); }
  void set_shared(bool on) { if (session_) session_->set_shared(on); }
  std::string set_admittance(double mass, double damping) {
    if (!session_) return error_;
    try {
      return session_->set_admittance(mass, damping);
    } catch (const std::exception& e) {
      return e.what();
    }
  }
  std::string set_prediction(const std::string& rule) {
    if (!session_) return error_;
    try {
      return session_->set_prediction(rule);
    } catch (const std::exception& e) {
      return e.what();
    }
  }
  std::string set_interface(const std::string& profile) {
    if (!session_) return error_;
    try {
      return session_->set_interface(profile);
    } catch (const std::exception& e) {
      return e.what();
    }
  }
  //! `xyz`: a flat array [x0, y0, z0, x1, ...] of numbers.
  std::string set_candidates(const val& xyz) {
    if (!session_) return error_;
    const auto flat = emscripten::vecFromJSArray<double>(xyz);
    if (flat.size() % 3 != 0) return "targets.candidates: expected [x, y, z] triples";
    std::vector<Vec3> positions;
    for (std::size_t i = 0; i + 2 < flat.size(); i += 3) positions.emplace_back(flat[i], flat[i + 1], flat[i + 2]);
    try {
      return session_->set_candidates(positions);
    } catch (const std::exception& e) {
      return e.what();
    }
  }
  void reset() { if (session_) session_->reset(); }

  val advance(int steps) {
    val o = val::object();
    StepSummary s;
    if (session_) s = session_->advance(steps);
    o.set("steps", s.steps);
    o.set("hand_force_peak", s.hand_force_peak);
    o.set("hand_force_last", s.hand_force_last);
    o.set("steps_not_ok", s.steps_not_ok);
    return o;
  }

  val state() const {
    val o = val::object();
    if (!session_) return o;
    const Session& s = *session_;
    const Output& out = s.output();
    const ControllerConfig& c = s.config();
    o.set("t", s.time());
    o.set("handle", vec3(s.handle()));
    o.set("velocity", vec3(out.twist_command.linear));
    o.set("mouse", vec3(s.mouse()));
    o.set("grabbing", s.grabbing());
    o.set("watching", s.watching());
    o.set("watch_goal", s.watch_goal());
    o.set("shared", s.shared());
    o.set("hand_force", vec3(s.hand_force()));
    o.set("force_base", vec3(out.force_base));
    o.set("x_target", vec3(out.x_target));
    o.set("mode", name(out.mode));
    o.set("status", name(out.status));
    o.set("behaviour", name(out.behaviour));
    o.set("selected", out.selected_target);
    o.set("features_target", out.features_target);
    o.set("guidance", out.guidance);
    o.set("features", features(out.features));
    o.set("posteriors", posteriors(out.posteriors, out.num_classes));
    val classes = val::array();
    for (const auto& n : classes_) classes.call<void>("push", n);
    o.set("classes", classes);
    val cands = val::array();
    for (const CandidateState& cs : s.controller_candidates()) {
      val k = val::object();
      k.set("position", vec3(cs.position));
      k.set("start", vec3(cs.virtual_path.start));
      k.set("behaviour", name(cs.classification.behaviour));
      k.set("posteriors", posteriors(cs.classification.posteriors, out.num_classes));
      k.set("selectable", cs.selectable);
      k.set("selected", cs.selected);
      k.set("belief", cs.belief);
      cands.call<void>("push", k);
    }
    o.set("candidates", cands);
    o.set("counters", counters(out.counters));
    val cfg = val::object();
    cfg.set("period", c.period);
    cfg.set("mass", c.admittance.mass.x());
    cfg.set("damping", c.admittance.damping.x());
    cfg.set("prediction", std::string(to_string(c.targets.prediction)));
    cfg.set("interface", s.options().interface);
    cfg.set("belief_select", c.targets.belief_select);
    cfg.set("belief_release", c.targets.belief_release);
    cfg.set("yield_onset", c.shared.yield_onset);
    cfg.set("yield_full", c.shared.yield_full);
    cfg.set("workspace_min", vec3(c.safety.workspace_min));
    cfg.set("workspace_max", vec3(c.safety.workspace_max));
    cfg.set("force_limit", c.safety.force_limit);
    cfg.set("max_velocity", c.safety.max_velocity);
    cfg.set("max_candidates", static_cast<double>(kMaxCandidates));
    cfg.set("spring_stiffness", s.options().spring_stiffness);
    cfg.set("start", vec3(s.options().start));
    o.set("config", cfg);
    return o;
  }

 private:
  std::string error_;
  std::vector<std::string> classes_;
  std::unique_ptr<Session> session_;
};

class CoreController {
 public:
  CoreController() {
    Bundle b = load_bundle();
    error_ = b.error;
    if (!error_.empty()) return;
    try {
      classes_ = b.model ? b.model->class_names : std::vector<std::string>{};
      controller_ = std::make_unique<Controller>(b.config, std::move(b.model));
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  std::string error() const { return error_; }
  double period() const { return controller_ ? controller_->config().period : 0.0; }
  val class_names() const {
    val a = val::array();
    for (const auto& n : classes_) a.call<void>("push", n);
    return a;
  }

  //! As `sharc replay --pose command`: from the second cycle on, the measured pose is the previous
  //! command (an ideal robot), whatever pose update() is given.
  void set_pose_from_command(bool on) { pose_from_command_ = on; }

  //! One cycle, as io::replay() feeds it; returns the columns `sharc replay` writes, by name.
  val update(double dt, double x, double y, double z, double qx, double qy, double qz, double qw, double fx,
             double fy, double fz, double tx, double ty, double tz, double age) {
    val o = val::object();
    if (!controller_) return o;
    Input in;
    in.dt = dt;
    in.pose_measured.position = Vec3(x, y, z);
    in.pose_measured.orientation = Quat(qw, qx, qy, qz).normalized();
    if (pose_from_command_ && cycles_ > 0) in.pose_measured = output_.pose_command;
    ++cycles_;
    in.wrench_sensor.force = Vec3(fx, fy, fz);
    in.wrench_sensor.torque = Vec3(tx, ty, tz);
    in.sample_age = age;
    controller_->update(in, output_);
    const Output& r = output_;
    const char* names[] = {"x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz",
                           "fx", "fy", "fz", "force_norm", "distance", "angle"};
    const double values[] = {r.pose_command.position.x(), r.pose_command.position.y(), r.pose_command.position.z(),
                             r.pose_command.orientation.x(), r.pose_command.orientation.y(),
                             r.pose_command.orientation.z(), r.pose_command.orientation.w(),
                             r.twist_command.linear.x(), r.twist_command.linear.y(), r.twist_command.linear.z(),
                             r.twist_command.angular.x(), r.twist_command.angular.y(), r.twist_command.angular.z(),
                             r.force_base.x(), r.force_base.y(), r.force_base.z(),
                             r.features.force_norm, r.features.distance, r.features.angle};
    for (std::size_t i = 0; i < std::size(names); ++i) o.set(names[i], values[i]);
    for (std::size_t k = 0; k < r.num_classes && k < classes_.size(); ++k) o.set("p_" + classes_[k], r.posteriors[k]);
    o.set("behaviour", name(r.behaviour));
    o.set("mode", name(r.mode));
    o.set("selected_target", r.selected_target);
    o.set("features_target", r.features_target);
    o.set("guidance", r.guidance);
    o.set("tracking_error", r.tracking_error);
    for (std::size_t i = 0; i < r.candidates.size(); ++i) o.set("belief_" + std::to_string(i), r.candidates[i].belief);
    o.set("status", name(r.status));
    return o;
  }

 private:
  std::string error_;
  std::vector<std::string> classes_;
  std::unique_ptr<Controller> controller_;
  Output output_{};
  bool pose_from_command_ = false;
  std::uint64_t cycles_ = 0;
};

}  // namespace sharc::web

EMSCRIPTEN_BINDINGS(sharc_web) {
  using namespace emscripten;
  using sharc::web::CoreController;
  using sharc::web::WebSession;
  class_<WebSession>("Session")
      .constructor<>()
      .function("error", &WebSession::error)
      .function("ok", &WebSession::ok)
      .function("grab", &WebSession::grab)
      .function("release", &WebSession::release)
      .function("setWatch", &WebSession::set_watch)
      .function("setShared", &WebSession::set_shared)
      .function("setAdmittance", &WebSession::set_admittance)
      .function("setPrediction", &WebSession::set_prediction)
      .function("setInterface", &WebSession::set_interface)
      .function("setCandidates", &WebSession::set_candidates)
      .function("reset", &WebSession::reset)
      .function("advance", &WebSession::advance)
      .function("state", &WebSession::state);
  class_<CoreController>("CoreController")
      .constructor<>()
      .function("error", &CoreController::error)
      .function("period", &CoreController::period)
      .function("classNames", &CoreController::class_names)
      .function("setPoseFromCommand", &CoreController::set_pose_from_command)
      .function("update", &CoreController::update);
}
