// sharc.Controller: one cycle at a time (update) or a whole stream (replay, the loop of `sharc replay`
// in C++ with the GIL released).
#include "bindings.hpp"
#include "config.hpp"
#include "model.hpp"

#include "io/csv.hpp"
#include "io/replay.hpp"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace sharc::python {

namespace {

py::dict counters_dict(const Counters& c) {
  py::dict d;
  Counters::visit_fields(c, [&](const FieldInfo& f, std::uint64_t n) { d[py::str(f.name.data(), f.name.size())] = n; });
  return d;
}

// Whether each candidate is a learned place (targets.source learned or both).
std::vector<char> learned_flags(const Controller& controller, std::span<const CandidateState> states) {
  std::vector<char> flags(states.size(), 0);
  for (std::size_t i = 0; i < states.size(); ++i) flags[i] = controller.candidate_learned(i) ? 1 : 0;
  return flags;
}

py::list candidates_list(std::span<const CandidateState> states, std::size_t num_classes,
                         const std::vector<char>& learned) {
  py::list l;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const CandidateState& c = states[i];
    py::dict d;
    d["position"] = to_numpy(c.position);
    d["learned"] = i < learned.size() && learned[i] != 0;
    d["belief"] = c.belief;
    d["selectable"] = c.selectable;
    d["selected"] = c.selected;
    d["behaviour"] = to_python(c.classification.behaviour);
    d["force_norm"] = c.classification.features.force_norm;
    d["angle"] = c.classification.features.angle;
    d["distance"] = c.classification.features.distance;
    py::array_t<double> p(static_cast<py::ssize_t>(num_classes));
    for (std::size_t k = 0; k < num_classes; ++k) p.mutable_at(k) = c.classification.posteriors[k];
    d["posteriors"] = p;
    l.append(d);
  }
  return l;
}

// What update() returns: a copy of the cycle's Output, its candidates copied out of the controller.
struct StepOutput {
  Output output;
  std::vector<CandidateState> candidates;
  std::vector<char> learned;  //!< per candidate: a learned place
};

// Marks a controller in use, so that a second thread (a replay runs without the GIL) is refused
// instead of racing on its state.
class InUse {
 public:
  explicit InUse(std::atomic<bool>& flag) : flag_(flag) {
    if (flag_.exchange(true))
      throw std::runtime_error("this Controller is running a replay in another thread; use one Controller per thread");
  }
  ~InUse() { flag_.store(false); }
  InUse(const InUse&) = delete;
  InUse& operator=(const InUse&) = delete;

 private:
  std::atomic<bool>& flag_;
};

// The stream's columns: the names of `sharc replay`'s CSV, or the groups position (n, 3),
// orientation (n, 4) [x, y, z, w], force (n, 3), torque (n, 3).
struct StreamArrays {
  std::vector<Array> keep;  // the arrays the view points into
  io::StreamView view;
};

const char* const kColumns[] = {"t", "x", "y", "z", "fx", "fy", "fz", "qx", "qy", "qz", "qw", "tx", "ty", "tz", "age"};
struct Group {
  const char* name;
  int first;  // index into kColumns
  int size;
};
const Group kGroups[] = {{"position", 1, 3}, {"force", 4, 3}, {"orientation", 7, 4}, {"torque", 11, 3}};

std::vector<std::string> keys_of(const py::handle& stream) {
  std::vector<std::string> keys;
  if (py::hasattr(stream, "dtype") && !stream.attr("dtype").attr("names").is_none()) {
    for (const auto& k : stream.attr("dtype").attr("names")) keys.push_back(k.cast<std::string>());
  } else if (py::hasattr(stream, "keys")) {
    for (const auto& k : stream.attr("keys")()) {
      if (!py::isinstance<py::str>(k)) throw py::type_error("stream: keys must be strings, got " + std::string(py::repr(k)));
      keys.push_back(k.cast<std::string>());
    }
  } else {
    throw py::type_error("stream: expected a mapping of column name -> array (a dict, an npz file, a pandas DataFrame, "
                         "a structured array)");
  }
  return keys;
}

// The loop reads each column as doubles at data + k * stride: the start and every stride must be
// multiples of 8 bytes. Numpy's own float64 arrays and their views are; a packed structured field may
// not be.
void require_aligned(const Array& a, const std::string& what) {
  bool aligned = reinterpret_cast<std::uintptr_t>(a.data()) % alignof(double) == 0;
  for (py::ssize_t k = 0; k < a.ndim(); ++k)
    aligned = aligned && a.strides(k) % static_cast<py::ssize_t>(sizeof(double)) == 0;
  if (!aligned)
    value_error(what + ": misaligned float64 data (a packed structured array?); pass a copy, np.ascontiguousarray(...)");
}

StreamArrays stream_arrays(const py::handle& stream, bool allow_invalid) {
  const std::vector<std::string> keys = keys_of(stream);
  auto has = [&](const std::string& k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
  std::string known;
  for (const char* c : kColumns) known += std::string(known.empty() ? "" : ", ") + c;
  for (const Group& g : kGroups) known += std::string(", ") + g.name;
  for (const auto& k : keys) {
    const bool column = std::find_if(std::begin(kColumns), std::end(kColumns), [&](const char* c) { return k == c; }) !=
                        std::end(kColumns);
    const bool group = std::find_if(std::begin(kGroups), std::end(kGroups), [&](const Group& g) { return k == g.name; }) !=
                       std::end(kGroups);
    if (!column && !group) value_error("stream: unknown column '" + k + "' (expected: " + known + ")");
  }
  StreamArrays s;
  s.keep.reserve(std::size(kColumns) + std::size(kGroups));
  io::StreamColumn columns[std::size(kColumns)];
  py::ssize_t n = -1;
  auto set_rows = [&](py::ssize_t rows, const std::string& what) {
    if (n < 0) n = rows;
    if (rows != n)
      value_error("stream: " + what + " has " + std::to_string(rows) + " rows, the columns before it " + std::to_string(n));
  };
  const auto item = [&](const std::string& k) { return stream[py::str(k)]; };
  for (const Group& g : kGroups) {
    bool any_column = false;
    for (int c = g.first; c < g.first + g.size; ++c) any_column = any_column || has(kColumns[c]);
    if (has(g.name) && any_column)
      value_error(std::string("stream: give either '") + g.name + "' or its columns, not both");
    if (!has(g.name)) continue;
    Array a = matrix(item(g.name), std::string("stream['") + g.name + "']", g.size);
    require_aligned(a, std::string("stream['") + g.name + "']");
    set_rows(a.shape(0), std::string("'") + g.name + "'");
    for (int j = 0; j < g.size; ++j)
      columns[g.first + j] = io::StreamColumn{a.data() + j * (a.strides(1) / static_cast<py::ssize_t>(sizeof(double))),
                                              a.strides(0) / static_cast<py::ssize_t>(sizeof(double))};
    s.keep.push_back(std::move(a));
  }
  for (std::size_t c = 0; c < std::size(kColumns); ++c) {
    if (!has(kColumns[c])) continue;
    Array a = vector(item(kColumns[c]), std::string("stream['") + kColumns[c] + "']");
    require_aligned(a, std::string("stream['") + kColumns[c] + "']");
    set_rows(a.shape(0), std::string("'") + kColumns[c] + "'");
    columns[c] = io::StreamColumn{a.data(), a.strides(0) / static_cast<py::ssize_t>(sizeof(double))};
    s.keep.push_back(std::move(a));
  }
  io::StreamView& v = s.view;
  io::StreamColumn* fields[] = {&v.t, &v.x, &v.y, &v.z, &v.fx, &v.fy, &v.fz, &v.qx,
                                &v.qy, &v.qz, &v.qw, &v.tx, &v.ty, &v.tz, &v.age};
  for (std::size_t c = 0; c < std::size(kColumns); ++c) *fields[c] = columns[c];
  if (!v.t.present() || !v.x.present() || !v.fx.present())
    value_error("stream: t, the position (x, y, z or 'position') and the force (fx, fy, fz or 'force') are required");
  const auto group_complete = [&](const Group& g) {
    int present = 0;
    for (int c = g.first; c < g.first + g.size; ++c) present += columns[c].present() ? 1 : 0;
    if (present != 0 && present != g.size) {
      std::string names;
      for (int c = g.first; c < g.first + g.size; ++c) names += std::string(names.empty() ? "" : ",") + kColumns[c];
      value_error(std::string("stream: the columns ") + names + " come together or not at all");
    }
  };
  for (const Group& g : kGroups) group_complete(g);
  if (n == 0) value_error("stream: no rows");
  v.rows = static_cast<std::size_t>(n);
  if (const auto problem = io::check_stream(v, !allow_invalid))
    value_error("stream: row " + std::to_string(problem->row) + ": " + problem->message);
  return s;
}

io::PoseSource pose_source(const std::string& pose) {
  if (pose == "recorded") return io::PoseSource::Recorded;
  if (pose == "command") return io::PoseSource::Command;
  value_error("pose: '" + pose + "' is not one of recorded, command");
}

class PyController {
 public:
  PyController(const py::handle& config, const py::handle& model) : config_(PyConfig::from(config)) {
    std::optional<MlpModel> m = optional_model(model);
    controller_ = std::make_unique<Controller>(config_.config, std::move(m));
  }

  StepOutput update(const py::handle& position, const py::handle& force, const py::handle& orientation,
                    const py::handle& torque, const py::handle& dt, double sample_age, bool allow_invalid) {
    InUse guard(busy_);
    Input in;
    const auto read3 = [&](const py::handle& obj, const char* what) {
      const Array a = vector(obj, what, 3);
      if (!allow_invalid) require_finite(a, what);
      return Vec3(a.at(0), a.at(1), a.at(2));
    };
    in.pose_measured.position = read3(position, "position");
    in.wrench_sensor.force = read3(force, "force");
    if (!torque.is_none()) in.wrench_sensor.torque = read3(torque, "torque");
    if (!orientation.is_none()) {
      if (allow_invalid) {
        const Array a = vector(orientation, "orientation", 4);
        in.pose_measured.orientation = Quat(a.at(3), a.at(0), a.at(1), a.at(2));
      } else {
        in.pose_measured.orientation = quaternion(orientation, "orientation");
      }
    }
    in.dt = dt.is_none() ? config_.config.period : dt.cast<double>();
    in.sample_age = sample_age;
    if (!allow_invalid && !std::isfinite(in.dt)) value_error("dt is not finite");
    if (!allow_invalid && !(in.dt > 0.0)) value_error("dt: must be > 0 [s]");
    if (!allow_invalid && !std::isfinite(in.sample_age)) value_error("sample_age is not finite");
    if (!allow_invalid && in.sample_age < 0.0) value_error("sample_age: must be >= 0 [s]");
    StepOutput out;
    controller_->update(in, out.output);
    out.candidates.assign(out.output.candidates.begin(), out.output.candidates.end());
    out.learned = learned_flags(*controller_, out.output.candidates);
    out.output.candidates = {};
    return out;
  }

  py::dict replay(const py::handle& stream, const std::string& pose, bool allow_invalid, const py::object& reuse) {
    InUse guard(busy_);
    const io::PoseSource source = pose_source(pose);
    const StreamArrays s = stream_arrays(stream, allow_invalid);
    const auto n = static_cast<py::ssize_t>(s.view.rows);
    const std::size_t classes = num_classes(), candidates = controller_->candidates().size();
    // The outputs: new arrays, or those of `out` (a previous result of the same shape) written over,
    // which spares the kernel mapping and zeroing fresh pages for every replay of a sweep.
    if (!reuse.is_none() && !py::isinstance<py::dict>(reuse))
      throw py::type_error("out: expected the dict a previous replay returned");
    py::dict d = reuse.is_none() ? py::dict() : reuse.cast<py::dict>();
    // Every output array stays referenced here while the loop runs without the GIL: another thread may
    // drop or resize them in `out` meanwhile.
    std::vector<py::array> keep;
    const auto column = [&](const char* name, auto tag, py::ssize_t cols) {
      using T = decltype(tag);
      std::vector<py::ssize_t> shape{n};
      if (cols >= 0) shape.push_back(cols);
      if (reuse.is_none()) {
        py::array_t<T> a(shape);
        d[name] = a;
        keep.push_back(a);
        return a.mutable_data();
      }
      const std::string what = std::string("out['") + name + "']";
      if (!d.contains(name)) value_error(what + ": missing (out= takes a previous result of replay)");
      py::object item = d[name];
      if (!py::isinstance<py::array_t<T>>(item)) value_error(what + ": not an array of the replay's dtype");
      auto a = item.cast<py::array>();
      const bool same_shape = a.ndim() == static_cast<py::ssize_t>(shape.size()) &&
                              std::equal(shape.begin(), shape.end(), a.shape());
      if (!same_shape || !a.dtype().equal(py::dtype::of<T>()) || !(a.flags() & py::array::c_style) || !a.writeable())
        value_error(what + ": expected a writeable C-contiguous array of the replay's shape and dtype (" +
                    std::to_string(n) + " rows); out= takes a previous result of a replay of as many rows");
      keep.push_back(a);
      return static_cast<T*>(a.mutable_data());
    };
    io::ReplayColumns o;
    o.t = column("t", double{}, -1);
    o.position = column("position", double{}, 3);
    o.orientation = column("orientation", double{}, 4);
    o.velocity = column("velocity", double{}, 3);
    o.angular_velocity = column("angular_velocity", double{}, 3);
    o.acceleration = column("acceleration", double{}, 3);
    o.force = column("force", double{}, 3);
    o.force_measured = column("force_measured", double{}, 3);
    o.x_target = column("x_target", double{}, 3);
    o.force_norm = column("force_norm", double{}, -1);
    o.angle = column("angle", double{}, -1);
    o.distance = column("distance", double{}, -1);
    o.posteriors = column("posteriors", double{}, static_cast<py::ssize_t>(classes));
    o.num_classes = classes;
    o.belief = column("belief", double{}, static_cast<py::ssize_t>(candidates));
    o.num_candidates = candidates;
    o.guidance = column("guidance", double{}, -1);
    o.tracking_error = column("tracking_error", double{}, -1);
    o.release_elapsed = column("release_elapsed", double{}, -1);
    o.status = column("status", std::uint8_t{}, -1);
    o.mode = column("mode", std::uint8_t{}, -1);
    o.behaviour = column("behaviour", std::uint8_t{}, -1);
    o.latch = column("latch", std::uint8_t{}, -1);
    o.selected_target = column("selected_target", std::int32_t{}, -1);
    o.reached_target = column("reached_target", std::int32_t{}, -1);
    o.features_target = column("features_target", std::int32_t{}, -1);
    o.saturated = column("saturated", bool{}, -1);
    o.desired_velocity = column("desired_velocity", double{}, 3);
    o.damping = column("damping", double{}, 3);
    o.mass = column("mass", double{}, 3);
    o.tank_level = column("tank_level", double{}, -1);
    o.port_energy = column("port_energy", double{}, -1);
    o.tank_depleted = column("tank_depleted", bool{}, -1);
    io::ReplaySummary summary;
    {
      py::gil_scoped_release release;
      summary = io::replay_into(*controller_, s.view, source, o);
    }
    d["class_names"] = class_names();
    py::dict sum;
    sum["rows"] = summary.rows;
    sum["rows_not_ok"] = summary.rows_not_ok;
    sum["mode_switches"] = summary.mode_switches;
    sum["seconds"] = summary.seconds;
    sum["mode_switches_per_minute"] =
        summary.seconds > 0.0 ? 60.0 * static_cast<double>(summary.mode_switches) / summary.seconds : 0.0;
    sum["counters"] = counters_dict(summary.counters);
    d["summary"] = sum;
    return d;
  }

  void set_candidates(const py::handle& positions) {
    InUse guard(busy_);
    const Array a = matrix(positions, "positions", 3, true);
    require_finite(a, "positions");
    if (static_cast<std::size_t>(a.shape(0)) > kMaxCandidates)
      value_error("positions: at most " + std::to_string(kMaxCandidates) + " candidates, got " + std::to_string(a.shape(0)));
    const auto v = a.unchecked<2>();
    std::vector<Vec3> points;
    for (py::ssize_t i = 0; i < v.shape(0); ++i) {
      points.emplace_back(v(i, 0), v(i, 1), v(i, 2));
      if (points.back().cwiseAbs().maxCoeff() > kMaxCandidateCoordinate)
        value_error("positions[" + std::to_string(i) + "]: a coordinate beyond " +
                    std::to_string(static_cast<int>(kMaxCandidateCoordinate)) + " m is not a target");
    }
    if (!controller_->set_candidates(points)) value_error("positions: refused by the controller");
  }

  void select_target(int index) {
    InUse guard(busy_);
    const auto n = static_cast<int>(controller_->candidates().size());
    if (index < 0 || index >= n)
      throw py::index_error("select_target: index " + std::to_string(index) + " is not a candidate (there are " +
                            std::to_string(n) + ")");
    if (!controller_->select_target(index)) value_error("select_target: refused by the controller");
  }

  void clear_target() {
    InUse guard(busy_);
    controller_->clear_target();
  }

  void reset(const py::handle& position, const py::handle& orientation) {
    InUse guard(busy_);
    Pose p;
    p.position = vec3(position, "position");
    if (!orientation.is_none()) p.orientation = quaternion(orientation, "orientation");
    controller_->reset(p);
  }

  bool request_tare() {
    InUse guard(busy_);
    return controller_->request_tare();
  }

  void set_shared_enabled(bool enabled) {
    InUse guard(busy_);
    controller_->set_shared_enabled(enabled);
  }
  [[nodiscard]] bool shared_enabled() const { return controller_->shared_enabled(); }

  [[nodiscard]] std::size_t num_classes() const {
    const auto* c = controller_->intention().classifier();
    return c ? c->num_classes() : 0;
  }
  [[nodiscard]] std::vector<std::string> class_names() const {
    const auto* c = controller_->intention().classifier();
    return c ? c->model().class_names : std::vector<std::string>{};
  }
  [[nodiscard]] py::list candidates() {
    InUse guard(busy_);  // not while a replay in another thread updates them
    return candidates_list(controller_->candidates(), num_classes(),
                           learned_flags(*controller_, controller_->candidates()));
  }
  //! The learned places (targets from demonstration), in store order.
  [[nodiscard]] py::list learned_places() {
    InUse guard(busy_);
    py::list l;
    for (const PlaceState& p : controller_->learned_targets().places()) {
      py::dict d;
      d["position"] = to_numpy(p.position);
      d["visits"] = p.visits;
      d["idle"] = p.idle;
      d["confidence"] = p.confidence;
      d["promoted"] = p.promoted;
      l.append(d);
    }
    return l;
  }
  bool teach_target() {
    InUse guard(busy_);
    return controller_->teach_target();
  }
  void forget_targets() {
    InUse guard(busy_);
    controller_->forget_learned_targets();
  }
  [[nodiscard]] const PyConfig& config() const { return config_; }

  //! Live changes, all or none: dotted YAML keys in `changes`, the table's member names as keywords.
  //! Safe while another thread runs replay(): the core stages them for the next cycle.
  void set(const py::handle& changes, const py::kwargs& keywords) {
    using Value = std::variant<double, Vec3, bool>;
    std::vector<std::pair<std::string, Value>> values;
    const auto add = [&](const std::string& key, const py::handle& v) {
      if (py::isinstance<py::bool_>(v)) {
        values.emplace_back(key, v.cast<bool>());
      } else if (py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)) {
        values.emplace_back(key, v.cast<double>());
      } else {
        values.emplace_back(key, vec3(v, key));
      }
    };
    if (!changes.is_none()) {
      if (!py::isinstance<py::dict>(changes))
        throw py::type_error("set: expected a dict of 'section.field' -> value, got " + std::string(py::repr(changes)));
      for (const auto& [k, v] : changes.cast<py::dict>()) add(py::str(k), v);
    }
    for (const auto& [k, v] : keywords) {
      const std::string member = py::str(k);
      const std::string_view key = LiveParameters::key_of(member);
      if (key.empty()) throw ConfigError(member, "not a live parameter");
      add(std::string(key), v);
    }
    const std::string error = controller_->stage_live([&](LiveParameters& p) {
      for (const auto& [key, value] : values) {
        std::string e = std::visit([&](const auto& x) { return set_live_value(p, key, x); }, value);
        if (!e.empty()) return e;
      }
      return std::string();
    });
    if (!error.empty()) {
      const auto colon = error.find(": ");
      throw ConfigError(error.substr(0, colon), colon == std::string::npos ? error : error.substr(colon + 2));
    }
  }
  //! The live parameters the last cycle used, by YAML key.
  [[nodiscard]] py::dict live() const {
    py::dict out;
    const LiveParameters in_force = controller_->live();
    LiveParameters::visit(in_force, [&](std::string_view key, const auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, Vec3>) {
        out[py::str(std::string(key))] = to_numpy(v);
      } else {
        out[py::str(std::string(key))] = v;
      }
    });
    return out;
  }

 private:
  PyConfig config_;
  std::unique_ptr<Controller> controller_;
  std::atomic<bool> busy_{false};
};

py::array_t<double> posteriors_of(const Output& o) {
  py::array_t<double> p(static_cast<py::ssize_t>(o.num_classes));
  for (std::size_t k = 0; k < o.num_classes; ++k) p.mutable_at(k) = o.posteriors[k];
  return p;
}


// One Output field as Python sees it (the candidates: the copies `s` keeps).
py::object to_python_value(const StepOutput&, const Vec3& v) { return to_numpy(v); }
py::object to_python_value(const StepOutput&, const Features& f) {
  py::dict d;
  d["force_norm"] = f.force_norm;
  d["angle"] = f.angle;
  d["distance"] = f.distance;
  return d;
}
py::object to_python_value(const StepOutput& s, const Posteriors&) { return posteriors_of(s.output); }
py::object to_python_value(const StepOutput& s, std::span<const CandidateState>) {
  return candidates_list(s.candidates, s.output.num_classes, s.learned);
}
py::object to_python_value(const StepOutput&, const Counters& c) { return counters_dict(c); }
template <class Enum>
  requires std::is_enum_v<Enum>
py::object to_python_value(const StepOutput&, Enum e) {
  return to_python(e);
}
template <class Number>
  requires std::is_arithmetic_v<Number>
py::object to_python_value(const StepOutput&, Number x) {
  return py::cast(x);
}

// The Python names of the Output fields whose C++ names would not read well in Python; a Pose is two
// properties (position, orientation), a Twist too (velocity, angular_velocity).
struct PythonName {
  std::string_view field, attribute;
};
constexpr PythonName kPythonNames[] = {
    {"acceleration_command", "acceleration"}, {"force_base", "force"}, {"force_measured_base", "force_measured"}};

// Output fields that are not properties of sharc.Output.
constexpr FieldExclusion kPythonExclusions[] = {{"num_classes", "the length of `posteriors`"}};

std::string python_name(std::string_view field) {
  for (const PythonName& n : kPythonNames)
    if (n.field == field) return std::string(n.attribute);
  return std::string(field);
}

std::string doc_of(const FieldInfo& f, std::string_view part = {}) {
  std::string doc(f.description);
  if (!part.empty()) doc += " (" + std::string(part) + ")";
  if (!f.unit.empty()) doc += " [" + std::string(f.unit) + "]";
  return doc + ".";
}

// Binds every field of the Output table (SHARC_OUTPUT_FIELDS) as a read-only property of `cls`, and
// Output.FIELDS (name -> unit, description, the properties that show it) and Output.EXCLUDED (name ->
// why it is not a property).
void bind_output_fields(py::class_<StepOutput>& cls) {
  py::dict fields, excluded_fields;
  Output::visit_members([&](const FieldInfo& info, auto member) {
    const std::string name(info.name);
    for (const FieldExclusion& e : kPythonExclusions)
      if (e.name == info.name) excluded_fields[py::str(name)] = std::string(e.reason);
    if (excluded(kPythonExclusions, info.name)) return;
    using T = std::remove_cvref_t<decltype(std::declval<const Output&>().*member)>;
    py::list attributes;
    auto property = [&](const std::string& attribute, auto get, const std::string& doc) {
      cls.def_property_readonly(attribute.c_str(), get, doc.c_str());
      attributes.append(attribute);
    };
    if constexpr (std::is_same_v<T, Pose>) {
      property("position", [member](const StepOutput& s) { return to_numpy((s.output.*member).position); },
               doc_of(info, "position"));
      property("orientation", [member](const StepOutput& s) { return to_numpy((s.output.*member).orientation); },
               doc_of(info, "orientation, quaternion [x, y, z, w]"));
    } else if constexpr (std::is_same_v<T, Twist>) {
      property("velocity", [member](const StepOutput& s) { return to_numpy((s.output.*member).linear); },
               doc_of(info, "linear"));
      property("angular_velocity", [member](const StepOutput& s) { return to_numpy((s.output.*member).angular); },
               doc_of(info, "angular"));
    } else {
      property(python_name(info.name), [member](const StepOutput& s) { return to_python_value(s, s.output.*member); },
               doc_of(info));
    }
    py::dict f;
    f["unit"] = std::string(info.unit);
    f["description"] = std::string(info.description);
    f["attributes"] = attributes;
    fields[py::str(name)] = f;
  });
  cls.attr("FIELDS") = fields;
  cls.attr("EXCLUDED") = excluded_fields;
}

}  // namespace

void bind_controller(py::module_& m) {
  py::class_<StepOutput> output(m, "Output", "What one Controller.update() returns (sharc::Output): copies, safe to keep.");
  bind_output_fields(output);
  output
      .def("__repr__", [](const StepOutput& s) {
        const Vec3& p = s.output.pose_command.position;
        return "sharc.Output(status=" + std::string(to_string(s.output.status)) + ", mode=" +
               std::string(to_string(s.output.mode)) + ", position=[" + std::to_string(p.x()) + ", " +
               std::to_string(p.y()) + ", " + std::to_string(p.z()) + "])";
      });

  py::class_<PyController>(m, "Controller", R"doc(
The shared admittance controller (sharc::Controller), the same object that drives the robot.

Controller(config=None, model=None): config is a sharc.Config, a dict, a path, or None for the bundled
config/default.yaml; model a sharc.Model, a path, or None to run without intention estimation (targets
only by select_target()). Raises sharc.ConfigError for an invalid configuration or a model that does not
fit it.
)doc")
      .def(py::init<const py::handle&, const py::handle&>(), py::arg("config") = py::none(), py::arg("model") = py::none())
      .def("update", &PyController::update, py::arg("position"), py::arg("force"), py::kw_only(),
           py::arg("orientation") = py::none(), py::arg("torque") = py::none(), py::arg("dt") = py::none(),
           py::arg("sample_age") = 0.0, py::arg("allow_invalid") = false,
           R"doc(One control cycle: the measured position [m] (3,) and orientation [x, y, z, w] of the end effector,
base frame, the raw F/T reading force [N] and torque [N m] (3,) in the sensor frame, dt [s] since the
previous cycle (default: the configured period), the sample's age [s]. Returns a sharc.Output.

A non-finite value raises ValueError naming it; with allow_invalid=True it is passed to the controller,
which holds (Status.INVALID_INPUT), as it would on the robot.)doc")
      .def("replay", &PyController::replay, py::arg("stream"), py::kw_only(), py::arg("pose") = "recorded",
           py::arg("allow_invalid") = false, py::arg("out") = py::none(),
           R"doc(Runs the controller over a whole stream in C++ (the loop of `sharc replay`, without the GIL).

stream: a mapping of column -> array: t [s], the measured position (x, y, z or 'position' (n, 3)), the
sensor force (fx, fy, fz or 'force' (n, 3)), optionally the orientation (qx, qy, qz, qw or 'orientation'
(n, 4), [x, y, z, w]), the sensor torque (tx, ty, tz or 'torque') and the sample age ('age'). A dict, an
npz file, a pandas DataFrame or a structured array; sharc.read_stream(path) reads a CSV.
pose: 'recorded' (the stream's poses) or 'command' (the previous command: an ideal robot, for a stream
recorded under another controller), as `sharc replay --pose`.

Returns a dict of arrays, one row per cycle: t, position (n, 3), orientation (n, 4), velocity,
angular_velocity, acceleration, force, force_measured, x_target (n, 3), force_norm, angle, distance,
posteriors (n, num_classes), belief (n, candidates), guidance, tracking_error, release_elapsed, status,
mode, behaviour, latch
(uint8 codes of sharc.Status, Mode, Behaviour, Latch), selected_target, reached_target, features_target
(int32), saturated (bool); and class_names and summary (rows, rows_not_ok, mode_switches, seconds,
mode_switches_per_minute, counters). Raises ValueError for a bad shape, a non-finite value (unless
allow_invalid), t not increasing or a non-unit quaternion, naming the row.

out: a previous result of a replay of as many rows (same model and candidates): its arrays are written
over and the same dict is returned, instead of new arrays (for sweeps: no fresh memory per replay).)doc")
      .def("set_candidates", &PyController::set_candidates, py::arg("positions"),
           "Replaces the candidate targets (k, 3) [m], base frame, at most 32; a new decision starts.")
      .def("select_target", &PyController::select_target, py::arg("index"),
           "Selects candidate `index` explicitly (IndexError if there is none).")
      .def("clear_target", &PyController::clear_target, "Drops the current target; a new decision starts.")
      .def("reset", &PyController::reset, py::arg("position"), py::arg("orientation") = py::none(),
           "Restarts at a pose: clears motion, selection, latches and counters; begins taring if configured.")
      .def("request_tare", &PyController::request_tare,
           "Re-estimates the sensor bias; False (refused) while the measured force is above safety.release_force.")
      .def_property("shared_enabled", &PyController::shared_enabled, &PyController::set_shared_enabled,
                    "Shared control on, or off (passive: pure admittance).")
      .def_property_readonly("candidates", &PyController::candidates)
      .def_property_readonly("learned_places", &PyController::learned_places,
                             R"(The learned places (targets.source learned or both): position [m], visits, idle [s],
confidence, promoted (a selectable candidate); a candidate that is one has "learned": True.)")
      .def("teach_target", &PyController::teach_target,
           "Makes the last measured position a learned candidate at once; False before any valid update().")
      .def("forget_targets", &PyController::forget_targets, "Forgets every learned place.")
      .def_property_readonly("class_names", &PyController::class_names, "The model's classes ([] without a model).")
      .def_property_readonly("config", &PyController::config)
      .def("set", &PyController::set, py::arg("changes") = py::none(),
           R"(Changes live parameters of the running controller, at its next update(): no reset, no re-tare.
Names are the YAML keys ({'admittance.damping': 100, 'admittance.damping[1]': 90}) or, as keywords, the
live table's names (damping=100, max_velocity=0.2, shared=False). All or none: a change the YAML would
refuse (including the cross-field checks) raises sharc.ConfigError naming the field and changes nothing.
M and D come in gradually when an instant change would shape the motion (docs/TUNING.md).)")
      .def_property_readonly("live", &PyController::live,
                             "The live parameters in force, by YAML key (M and D as far as they came).");

  m.def(
      "read_stream",
      [](const py::handle& path) {
        const auto p = to_path(path, "path");
        const io::CsvTable table = io::read_csv(p, io::stream_schema());
        io::validate_stream(table);
        py::dict d;
        for (std::size_t c = 0; c < table.header.size(); ++c) {
          py::array_t<double> a(static_cast<py::ssize_t>(table.rows.size()));
          double* out = a.mutable_data();
          for (std::size_t i = 0; i < table.rows.size(); ++i) out[i] = table.rows[i][c];
          d[py::str(table.header[c])] = a;
        }
        return d;
      },
      py::arg("path"),
      "Reads a stream CSV (t,x,y,z,fx,fy,fz[,qx,qy,qz,qw][,tx,ty,tz][,age]) as `sharc replay` does, with its checks "
      "and messages (sharc.InputError at file:line:column): a dict of column -> array.");
}

}  // namespace sharc::python
