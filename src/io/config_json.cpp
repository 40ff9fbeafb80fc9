#include "io/config_json.hpp"

#include "io/error.hpp"
#include "sharc/config_error.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

namespace sharc::io {

using nlohmann::json;

namespace {

// Values of the parameter types (sharc/parameters.hpp), written as the YAML writes them. (Not every
// type is in the controller's tables today: the unused ones are kept so that a new row compiles.)
json to_value(double v) { return v; }
json to_value(int v) { return v; }
[[maybe_unused]] json to_value(unsigned v) { return v; }
[[maybe_unused]] json to_value(std::size_t v) { return v; }
json to_value(bool v) { return v; }
[[maybe_unused]] json to_value(const std::string& v) { return v; }
json to_value(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json to_value(const Quat& q) { return json::array({q.x(), q.y(), q.z(), q.w()}); }  // [x, y, z, w] as in YAML
json to_value(const AxisFlags& a) { return json::array({a[0], a[1], a[2]}); }
json to_value(const Points& list) {
  json j = json::array();
  for (const Vec3& v : list) j.push_back(to_value(v));
  return j;
}
json to_value(PredictionRule r) { return std::string(to_string(r)); }
json to_value(AdmittanceLaw law) { return std::string(to_string(law)); }
json to_value(TargetSource source) { return std::string(to_string(source)); }
json to_value(const LearnedPlaces& places) {
  json j = json::array();
  for (const LearnedPlace& p : places)
    j.push_back({{"position", to_value(p.position)}, {"visits", p.visits}, {"idle", p.idle}});
  return j;
}
json to_value(const BehaviourMap& map) {
  // An array of pairs, not an object: the order of the class -> behaviour list is kept.
  json j = json::array();
  for (const auto& [cls, b] : map) j.push_back(json::array({cls, std::string(to_string(b))}));
  return j;
}

struct Reader {
  const std::string& name;
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw InputError(name, 0, 0, path + ": " + message);
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "must be finite");
    return v;
  }
  std::int64_t integer(const json& j, const std::string& path, std::int64_t lo, std::int64_t hi) const {
    if (!j.is_number_integer()) fail(path, "expected an integer");
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) fail(path, "out of range");
    const auto v = j.get<std::int64_t>();
    if (v < lo || v > hi) fail(path, "out of range");
    return v;
  }
  void array(const json& j, const std::string& path, std::size_t size) const {
    if (!j.is_array() || j.size() != size) fail(path, "expected a list of " + std::to_string(size));
  }
  static std::string at(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

  void read(const json& j, const std::string& path, double& v) const { v = number(j, path); }
  void read(const json& j, const std::string& path, int& v) const {
    v = static_cast<int>(integer(j, path, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }
  void read(const json& j, const std::string& path, unsigned& v) const {
    v = static_cast<unsigned>(integer(j, path, 0, std::numeric_limits<unsigned>::max()));
  }
  void read(const json& j, const std::string& path, std::size_t& v) const {
    v = static_cast<std::size_t>(integer(j, path, 0, std::numeric_limits<std::int64_t>::max()));
  }
  void read(const json& j, const std::string& path, bool& v) const {
    if (!j.is_boolean()) fail(path, "expected true or false");
    v = j.get<bool>();
  }
  void read(const json& j, const std::string& path, std::string& v) const {
    if (!j.is_string()) fail(path, "expected a string");
    v = j.get<std::string>();
  }
  void read(const json& j, const std::string& path, PredictionRule& v) const {
    if (!j.is_string()) fail(path, "expected a string");
    const auto text = j.get<std::string>();
    if (!prediction_rule_from_string(text, v)) fail(path, "'" + text + "' is not one of paper, belief");
  }
  void read(const json& j, const std::string& path, TargetSource& v) const {
    if (!j.is_string()) fail(path, "expected a string");
    const auto text = j.get<std::string>();
    if (!target_source_from_string(text, v)) fail(path, "'" + text + "' is not one of given, learned, both");
  }
  void read(const json& j, const std::string& path, LearnedPlaces& places) const {
    if (!j.is_array()) fail(path, "expected a list of {position, visits, idle}");
    places.clear();
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string p = at(path, i);
      const json& e = j[i];
      if (!e.is_object()) fail(p, "expected {position, visits, idle}");
      for (const auto& [key, value] : e.items())
        if (key != "position" && key != "visits" && key != "idle") fail(p + "." + key, "unknown key (position, visits, idle)");
      if (!e.contains("position")) fail(p + ".position", "is missing");
      LearnedPlace place;
      read(e["position"], p + ".position", place.position);
      if (e.contains("visits")) place.visits = static_cast<unsigned>(integer(e["visits"], p + ".visits", 1, 1000000000));
      if (e.contains("idle")) {
        place.idle = number(e["idle"], p + ".idle");
        if (place.idle < 0.0) fail(p + ".idle", "must be >= 0");
      }
      places.push_back(place);
    }
  }
  void read(const json& j, const std::string& path, AdmittanceLaw& v) const {
    if (!j.is_string()) fail(path, "expected a string");
    const auto text = j.get<std::string>();
    if (!admittance_law_from_string(text, v)) fail(path, "'" + text + "' is not one of constant, duchaine, lecours");
  }
  void read(const json& j, const std::string& path, Vec3& v) const {
    array(j, path, 3);
    for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = number(j[i], at(path, i));
  }
  void read(const json& j, const std::string& path, Quat& q) const {
    array(j, path, 4);
    double c[4];
    for (std::size_t i = 0; i < 4; ++i) c[i] = number(j[i], at(path, i));
    q = Quat(c[3], c[0], c[1], c[2]);
    if (std::abs(q.norm() - 1.0) > 1e-3) fail(path, "quaternion must have unit norm");
    q.normalize();
  }
  void read(const json& j, const std::string& path, AxisFlags& a) const {
    array(j, path, 3);
    for (std::size_t i = 0; i < 3; ++i) {
      if (!j[i].is_boolean()) fail(at(path, i), "expected true or false");
      a[i] = j[i].get<bool>();
    }
  }
  void read(const json& j, const std::string& path, Points& list) const {
    if (!j.is_array()) fail(path, "expected a list of [x, y, z]");
    list.clear();
    for (std::size_t i = 0; i < j.size(); ++i) read(j[i], at(path, i), list.emplace_back());
  }
  void read(const json& j, const std::string& path, BehaviourMap& map) const {
    if (!j.is_array()) fail(path, "expected a list of [class name, behaviour]");
    map.clear();
    for (std::size_t i = 0; i < j.size(); ++i) {
      const json& e = j[i];
      if (!e.is_array() || e.size() != 2 || !e[0].is_string() || !e[1].is_string())
        fail(at(path, i), "expected [class name, behaviour]");
      Behaviour b{};
      const auto text = e[1].get<std::string>();
      if (!behaviour_from_string(text, b) || b == Behaviour::None)
        fail(at(path, i), "'" + text + "' is not one of accompany, opposite, coinciding, coinciding_deviation");
      map.emplace_back(e[0].get<std::string>(), b);
    }
  }
};

// The parameter tables walked by a writer and by a reader: the same keys, sections and order as the
// YAML (io/config_yaml.hpp), with no list of their own.
struct Writer {
  json& out;
  template <class T>
  void operator()(const ParameterInfo& p, const T& value) const { out[std::string(p.name)] = to_value(value); }
  template <class Sub>
  void section(const SectionInfo& s, const Sub& sub) const {
    json nested = json::object();
    const Writer w{nested};
    Sub::visit_parameters(sub, w);
    if constexpr (HasSections<Sub>) Sub::visit_sections(sub, w);
    out[std::string(s.name)] = std::move(nested);
  }
};

struct Names {
  std::set<std::string>& names;
  template <class T>
  void operator()(const ParameterInfo& p, const T&) const { names.emplace(p.name); }
  template <class Sub>
  void section(const SectionInfo& s, const Sub&) const { names.emplace(s.name); }
};

template <class Config>
void read_object(const Reader& r, const json& j, const std::string& path, Config& config);

struct ObjectReader {
  const Reader& r;
  const json& j;
  std::string prefix;  //!< "safety." ("" at the top level)

  const json& member(std::string_view name) const {
    const std::string key(name);
    if (!j.contains(key)) r.fail(prefix + key, "missing (every key is required: no default stands in for it)");
    return j.at(key);
  }
  template <class T>
  void operator()(const ParameterInfo& p, T& value) const { r.read(member(p.name), prefix + std::string(p.name), value); }
  template <class Sub>
  void section(const SectionInfo& s, Sub& sub) const { read_object(r, member(s.name), prefix + std::string(s.name), sub); }
};

template <class Config>
void read_object(const Reader& r, const json& j, const std::string& path, Config& config) {
  if (!j.is_object()) r.fail(path.empty() ? "(document)" : path, "expected an object");
  std::set<std::string> known;
  const Names names{known};
  Config::visit_parameters(config, names);
  if constexpr (HasSections<Config>) Config::visit_sections(config, names);
  // Nothing unknown: a key this reader skipped would be a value silently not applied.
  for (const auto& item : j.items())
    if (!known.count(item.key())) r.fail((path.empty() ? "" : path + ".") + item.key(), "unknown key");
  const ObjectReader reader{r, j, path.empty() ? std::string() : path + "."};
  Config::visit_parameters(config, reader);
  if constexpr (HasSections<Config>) Config::visit_sections(config, reader);
}

}  // namespace

json config_to_json(const ControllerConfig& config) {
  json j = json::object();
  const Writer w{j};
  ControllerConfig::visit_parameters(config, w);
  ControllerConfig::visit_sections(config, w);
  return j;
}

ControllerConfig config_from_json(const json& j, const std::string& name) {
  const Reader r{name};
  ControllerConfig c;
  read_object(r, j, "", c);
  try {
    c.validate();
  } catch (const ConfigError& e) {
    throw InputError(name, 0, 0, e.what());
  }
  return c;
}

ControllerConfig config_from_json_text(const std::string& text, const std::string& name) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(name, 0, 0, std::string("JSON syntax: ") + e.what());
  }
  return config_from_json(j, name);
}

}  // namespace sharc::io
