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
#include "io/step_columns.hpp"
#include "web/session.hpp"

#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <fstream>
#include <string_view>
#include <type_traits>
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
  Counters::visit_fields(c, [&](const FieldInfo& f, std::uint64_t n) { o.set(std::string(f.name), static_cast<double>(n)); });
  return o;
}

// The replay table's columns by name (io/step_columns.hpp), as `sharc replay` writes them.
struct ColumnsObject {
  val& o;
  template <class Number>
  void operator()(const io::ColumnName& name, Number x) {
    o.set(name.text(), static_cast<double>(x));
  }
  void operator()(const io::ColumnName& name, std::string_view text) { o.set(name.text(), std::string(text)); }
};

// The state's keys of the Output fields the page has always called otherwise; a Pose is two keys
// (position, orientation), a Twist too (velocity, angular_velocity).
struct StateKey {
  std::string_view field, key;
};
constexpr StateKey kStateKeys[] = {{"selected_target", "selected"}};

// Output fields the state does not show as they are, and why.
constexpr FieldExclusion kStateExclusions[] = {
    {"candidates", "\"candidates\" are the session's, each with its path's start"},
    {"num_classes", "the length of \"posteriors\""},
};

std::string state_key(std::string_view field) {
  for (const StateKey& k : kStateKeys)
    if (k.field == field) return std::string(k.key);
  return std::string(field);
}

// Sets each Output field that kStateExclusions does not exclude on the page's state object.
struct StateFields {
  val& o;
  std::size_t num_classes;
  std::string key{};

  void operator()(const Pose& p) {
    o.set("position", vec3(p.position));
    val q = val::array();
    for (const double c : {p.orientation.x(), p.orientation.y(), p.orientation.z(), p.orientation.w()})
      q.call<void>("push", c);
    o.set("orientation", q);
  }
  void operator()(const Twist& t) {
    o.set("velocity", vec3(t.linear));
    o.set("angular_velocity", vec3(t.angular));
  }
  void operator()(const Vec3& v) { o.set(key, vec3(v)); }
  void operator()(const Features& f) { o.set(key, features(f)); }
  void operator()(const Posteriors& p) { o.set(key, posteriors(p, num_classes)); }
  void operator()(const Counters& c) { o.set(key, counters(c)); }
  void operator()(Behaviour b) { o.set(key, name(b)); }
  void operator()(Mode m) { o.set(key, name(m)); }
  void operator()(Status s) { o.set(key, name(s)); }
  void operator()(Latch l) { o.set(key, std::string(to_string(l))); }
  void operator()(std::span<const CandidateState>) {}  // excluded: see kStateExclusions
  void operator()(bool b) { o.set(key, b); }
  template <class Number>
    requires std::is_arithmetic_v<Number>
  void operator()(Number x) {
    o.set(key, static_cast<double>(x));
  }
};

void set_output_fields(const Output& out, val& o) {
  StateFields writer{o, out.num_classes};
  Output::visit_fields(out, [&](const FieldInfo& info, const auto& value) {
    if (excluded(kStateExclusions, info.name)) return;
    writer.key = state_key(info.name);
    writer(value);
  });
}

// Every field of the Output table: its name, unit, description and the state's keys that show it, or
// why none does.
val output_fields() {
  val fields = val::array();
  const Output reference{};
  Output::visit_fields(reference, [&](const FieldInfo& info, const auto& value) {
    val f = val::object();
    f.set("name", std::string(info.name));
    f.set("unit", std::string(info.unit));
    f.set("description", std::string(info.description));
    val keys = val::array();
    f.set("excluded", val::null());
    for (const FieldExclusion& e : kStateExclusions)
      if (e.name == info.name) f.set("excluded", std::string(e.reason));
    if (!excluded(kStateExclusions, info.name)) {
      val one = val::object();  // the keys this field alone sets
      StateFields writer{one, reference.num_classes};
      writer.key = state_key(info.name);
      writer(value);
      keys = val::global("Object").call<val>("keys", one);
    }
    f.set("keys", keys);
    fields.call<void>("push", f);
  });
  return fields;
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
  std::string set_target_source(const std::string& source) {
    if (!session_) return error_;
    try {
      return session_->set_target_source(source);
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
    o.set("mouse", vec3(s.mouse()));
    o.set("grabbing", s.grabbing());
    o.set("watching", s.watching());
    o.set("watch_goal", s.watch_goal());
    o.set("shared", s.shared());
    o.set("hand_force", vec3(s.hand_force()));
    set_output_fields(out, o);
    val classes = val::array();
    for (const auto& n : classes_) classes.call<void>("push", n);
    o.set("classes", classes);
    val cands = val::array();
    std::size_t index = 0;
    for (const CandidateState& cs : s.controller_candidates()) {
      val k = val::object();
      k.set("learned", s.candidate_learned(index++));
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
    val learned = val::array();
    for (const PlaceState& p : s.learned_places()) {
      val k = val::object();
      k.set("position", vec3(p.position));
      k.set("visits", p.visits);
      k.set("confidence", p.confidence);
      k.set("promoted", p.promoted);
      learned.call<void>("push", k);
    }
    o.set("learned", learned);
    val cfg = val::object();
    cfg.set("period", c.period);
    cfg.set("mass", c.admittance.mass.x());
    cfg.set("damping", c.admittance.damping.x());
    cfg.set("prediction", std::string(to_string(c.targets.prediction)));
    cfg.set("target_source", std::string(to_string(c.targets.source)));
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
    io::visit_step_columns(output_, classes_, ColumnsObject{o});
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
      .function("setTargetSource", &WebSession::set_target_source)
      .function("setCandidates", &WebSession::set_candidates)
      .function("reset", &WebSession::reset)
      .function("advance", &WebSession::advance)
      .function("state", &WebSession::state);
  function("outputFields", &sharc::web::output_fields);
  class_<CoreController>("CoreController")
      .constructor<>()
      .function("error", &CoreController::error)
      .function("period", &CoreController::period)
      .function("classNames", &CoreController::class_names)
      .function("setPoseFromCommand", &CoreController::set_pose_from_command)
      .function("update", &CoreController::update);
}
