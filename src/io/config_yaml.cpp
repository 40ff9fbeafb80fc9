#include "io/config_yaml.hpp"

#include "io/error.hpp"
#include "sharc/config_error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

namespace sharc::io {

namespace {
long line_of(const YAML::Node& n) { return n.Mark().is_null() ? 0 : n.Mark().line + 1; }
long column_of(const YAML::Node& n) { return n.Mark().is_null() ? 0 : n.Mark().column + 1; }
}  // namespace

void fail_at(const ConfigDocument& doc, const YAML::Node& node, const std::string& message) {
  throw InputError(doc.file, line_of(node), column_of(node), message);
}

void fail_field(const ConfigDocument& doc, const YAML::Node& node, const std::string& field, const std::string& what) {
  throw InputError(doc.file, line_of(node), column_of(node), field + ": " + what, field);
}

ConfigDocument parse_yaml(const std::string& text, const std::string& name) {
  // YAML excludes NUL from its character set, and yaml-cpp is inconsistent with it: "force_limit: 1\0 40"
  // reads as 1. Refuse it where it is.
  if (const auto nul = text.find('\0'); nul != std::string::npos) {
    const auto line_start = text.rfind('\n', nul);
    const long line = 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n'));
    const long column = static_cast<long>(nul - (line_start == std::string::npos ? 0 : line_start + 1)) + 1;
    throw InputError(name, line, column, "NUL byte in text");
  }
  ConfigDocument doc{name, {}};
  try {
    doc.root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(name, e.mark.is_null() ? 0 : e.mark.line + 1, e.mark.is_null() ? 0 : e.mark.column + 1,
                     "YAML syntax: " + e.msg);
  }
  if (doc.root.IsNull()) doc.root = YAML::Node(YAML::NodeType::Map);
  if (!doc.root.IsMap()) fail_at(doc, doc.root, "the configuration must be a YAML mapping of sections");
  return doc;
}

ConfigDocument load_yaml(const std::filesystem::path& path) { return parse_yaml(read_text_file(path), path.string()); }

double get_double(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail_field(doc, node, path, "expected a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail_field(doc, node, path, "'" + node.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v)) fail_field(doc, node, path, "must be finite");
  return v;
}

int get_int(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail_field(doc, node, path, "expected an integer");
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    fail_field(doc, node, path, "'" + node.Scalar() + "' is not an integer");
  }
}

bool get_bool(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail_field(doc, node, path, "expected true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail_field(doc, node, path, "'" + node.Scalar() + "' is not true or false");
  }
}

std::string get_string(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail_field(doc, node, path, "expected a string");
  return node.Scalar();
}

Vec3 get_vec3(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence() || node.size() != 3) fail_field(doc, node, path, "expected a list of 3 numbers");
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = get_double(doc, node[i], path + "[" + std::to_string(i) + "]");
  return v;
}

namespace {
// YAML requires unique keys, but yaml-cpp keeps duplicates and node[key] returns the first: a file
// saying `force_limit: 100` and later `force_limit: 1000` would silently get 100. Refuse it.
void check_unique_keys(const ConfigDocument& doc, const YAML::Node& map, const std::string& path) {
  std::map<std::string, long> first_line;  // a map, not a scan: a hostile file may hold many keys
  for (const auto& kv : map) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    const auto [it, inserted] = first_line.emplace(key, line_of(kv.first));
    if (!inserted)
      fail_field(doc, kv.first, (path.empty() ? "" : path + ".") + key,
                 "duplicate key (first at line " + std::to_string(it->second) + ")");
  }
}
}  // namespace

YAML::Node locate(const YAML::Node& root, const std::string& field) {
  YAML::Node cur = root;
  YAML::Node last_valid = root;
  std::size_t pos = 0;
  while (pos < field.size()) {
    std::size_t end = field.find_first_of(".[", pos);
    const std::string key = field.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    if (!key.empty()) {
      if (!cur.IsMap() || !cur[key]) return last_valid;
      cur = cur[key];
      last_valid = cur;
    }
    if (end == std::string::npos) break;
    if (field[end] == '[') {
      const std::size_t close = field.find(']', end);
      if (close == std::string::npos) break;
      // The path can carry user text (a class name such as "x[abc]"): parse without throwing.
      std::size_t idx = 0;
      const char* first = field.data() + end + 1;
      const char* last = field.data() + close;
      const auto [ptr, ec] = std::from_chars(first, last, idx);
      if (ec != std::errc() || ptr != last || !cur.IsSequence() || idx >= cur.size()) return last_valid;
      cur = cur[idx];
      last_valid = cur;
      pos = close + 1;
      if (pos < field.size() && field[pos] == '.') ++pos;
    } else {
      pos = end + 1;
    }
  }
  return last_valid;
}

ControllerConfig controller_config(const ConfigDocument& doc) {
  const YAML::Node& root = doc.root;
  ControllerConfig c;
  std::vector<std::string> others(std::begin(kOtherSections), std::end(kOtherSections));
  detail::read_into(doc, root, "", c, others);
  try {
    c.validate();
  } catch (const ConfigError& e) {
    fail_field(doc, locate(root, e.field()), e.field(), e.message());
  }
  return c;
}

void check_keys(const ConfigDocument& doc, const YAML::Node& map, const std::string& path,
                const std::vector<std::string>& allowed) {
  if (!map.IsMap()) {
    if (path.empty()) fail_at(doc, map, "the configuration must be a YAML mapping of sections");
    fail_field(doc, map, path, "expected a mapping");
  }
  check_unique_keys(doc, map, path);
  for (const auto& kv : map) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    const bool top = path.empty();
    fail_field(doc, kv.first, (top ? "" : path + ".") + key,
               std::string(top ? "unknown section" : "unknown key") + " (expected one of: " + list + ")");
  }
}

void check_keys(const ConfigDocument& doc, const YAML::Node& map, const std::string& path,
                std::initializer_list<const char*> allowed) {
  check_keys(doc, map, path, std::vector<std::string>(allowed.begin(), allowed.end()));
}

// ---- values -------------------------------------------------------------------------------------

void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, double& v) {
  v = get_double(doc, n, path);
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, int& v) {
  v = get_int(doc, n, path);
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, unsigned& v) {
  const int i = get_int(doc, n, path);
  if (i < 0) fail_field(doc, n, path, "must be >= 0");
  v = static_cast<unsigned>(i);
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, std::size_t& v) {
  const int i = get_int(doc, n, path);
  if (i < 0) fail_field(doc, n, path, "must be >= 0");
  v = static_cast<std::size_t>(i);
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, bool& v) {
  v = get_bool(doc, n, path);
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, std::string& v) {
  v = get_string(doc, n, path);
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, Vec3& v) {
  v = get_vec3(doc, n, path);
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, Quat& q) {
  if (!n.IsSequence() || n.size() != 4) fail_field(doc, n, path, "expected a quaternion [x, y, z, w]");
  double c[4];
  for (std::size_t i = 0; i < 4; ++i) c[i] = get_double(doc, n[i], path + "[" + std::to_string(i) + "]");
  q = Quat(c[3], c[0], c[1], c[2]);
  if (std::abs(q.norm() - 1.0) > 1e-3) fail_field(doc, n, path, "quaternion must have unit norm");
  q.normalize();
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, AxisFlags& v) {
  if (!n.IsSequence() || n.size() != 3) fail_field(doc, n, path, "expected a list of 3 booleans");
  for (std::size_t i = 0; i < 3; ++i) v[i] = get_bool(doc, n[i], path + "[" + std::to_string(i) + "]");
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, Points& v) {
  if (!n.IsSequence()) fail_field(doc, n, path, "expected a list of [x, y, z]");
  v.clear();
  for (std::size_t i = 0; i < n.size(); ++i) v.push_back(get_vec3(doc, n[i], path + "[" + std::to_string(i) + "]"));
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, BehaviourMap& v) {
  if (!n.IsMap()) fail_field(doc, n, path, "expected a mapping class name -> behaviour");
  check_unique_keys(doc, n, path);
  v.clear();
  for (const auto& kv : n) {
    const std::string cls = kv.first.Scalar();
    const std::string name = get_string(doc, kv.second, path + "." + cls);
    Behaviour beh{};
    if (!behaviour_from_string(name, beh) || beh == Behaviour::None)
      fail_field(doc, kv.second, path + "." + cls,
                 "'" + name + "' is not one of accompany, opposite, coinciding, coinciding_deviation");
    v.emplace_back(cls, beh);
  }
}

void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, PredictionRule& v) {
  const std::string name = get_string(doc, n, path);
  if (!prediction_rule_from_string(name, v)) fail_field(doc, n, path, "'" + name + "' is not one of paper, belief");
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, TargetSource& v) {
  const std::string name = get_string(doc, n, path);
  if (!target_source_from_string(name, v)) fail_field(doc, n, path, "'" + name + "' is not one of given, learned, both");
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, LearnedPlaces& v) {
  if (!n.IsSequence()) fail_field(doc, n, path, "expected a list of {position: [x, y, z], visits: n, idle: s}");
  v.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string at = path + "[" + std::to_string(i) + "]";
    const YAML::Node& place = n[i];
    if (!place.IsMap()) fail_field(doc, place, at, "expected {position: [x, y, z], visits: n, idle: s}");
    check_keys(doc, place, at, {"position", "visits", "idle"});
    if (!place["position"]) fail_field(doc, place, at + ".position", "is missing");
    LearnedPlace p;
    p.position = get_vec3(doc, place["position"], at + ".position");
    if (place["visits"]) {
      const int visits = get_int(doc, place["visits"], at + ".visits");
      if (visits < 1) fail_field(doc, place["visits"], at + ".visits", "must be >= 1");
      p.visits = static_cast<unsigned>(visits);
    }
    if (place["idle"]) {
      p.idle = get_double(doc, place["idle"], at + ".idle");
      if (!(p.idle >= 0.0)) fail_field(doc, place["idle"], at + ".idle", "must be >= 0 [s]");
    }
    v.push_back(p);
  }
}
void read_value(const ConfigDocument& doc, const YAML::Node& n, const std::string& path, AdmittanceLaw& v) {
  const std::string name = get_string(doc, n, path);
  if (!admittance_law_from_string(name, v))
    fail_at(doc, n, path + ": '" + name + "' is not one of constant, duchaine, lecours");
}

namespace {
// Shortest decimal text that reads back as the same double.
std::string number(double x) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : std::string(".nan");
}
std::string triple(double a, double b, double c) { return "[" + number(a) + ", " + number(b) + ", " + number(c) + "]"; }
}  // namespace

ValueText value_text(double v) { return {number(v), {}}; }
ValueText value_text(int v) { return {std::to_string(v), {}}; }
ValueText value_text(unsigned v) { return {std::to_string(v), {}}; }
ValueText value_text(std::size_t v) { return {std::to_string(v), {}}; }
ValueText value_text(bool v) { return {v ? "true" : "false", {}}; }
ValueText value_text(const std::string& v) {
  YAML::Emitter e;
  e << v;
  return {e.c_str(), {}};
}
ValueText value_text(const Vec3& v) { return {triple(v.x(), v.y(), v.z()), {}}; }
ValueText value_text(const Quat& q) {
  return {"[" + number(q.x()) + ", " + number(q.y()) + ", " + number(q.z()) + ", " + number(q.w()) + "]", {}};
}
ValueText value_text(const AxisFlags& v) {
  return {std::string("[") + (v[0] ? "true" : "false") + ", " + (v[1] ? "true" : "false") + ", " +
              (v[2] ? "true" : "false") + "]",
          {}};
}
ValueText value_text(const Points& v) {
  if (v.empty()) return {"[]", {}};
  ValueText t;
  for (const Vec3& p : v) t.block.push_back("- " + triple(p.x(), p.y(), p.z()));
  return t;
}
ValueText value_text(const BehaviourMap& v) {
  if (v.empty()) return {"{}", {}};
  ValueText t;
  for (const auto& [name, behaviour] : v) t.block.push_back(name + ": " + std::string(to_string(behaviour)));
  return t;
}

ValueText value_text(PredictionRule v) { return {std::string(to_string(v)), {}}; }
ValueText value_text(TargetSource v) { return {std::string(to_string(v)), {}}; }
ValueText value_text(const LearnedPlaces& v) {
  if (v.empty()) return {"[]", {}};
  ValueText t;
  for (const LearnedPlace& p : v)
    t.block.push_back("- {position: " + triple(p.position.x(), p.position.y(), p.position.z()) +
                      ", visits: " + std::to_string(p.visits) + ", idle: " + number(p.idle) + "}");
  return t;
}
ValueText value_text(AdmittanceLaw v) { return {std::string(to_string(v)), {}}; }

std::string_view type_name(double) { return "number"; }
std::string_view type_name(int) { return "integer"; }
std::string_view type_name(unsigned) { return "integer"; }
std::string_view type_name(std::size_t) { return "integer"; }
std::string_view type_name(bool) { return "bool"; }
std::string_view type_name(const std::string&) { return "string"; }
std::string_view type_name(const Vec3&) { return "[x, y, z]"; }
std::string_view type_name(const Quat&) { return "quaternion [x, y, z, w]"; }
std::string_view type_name(const AxisFlags&) { return "[bool, bool, bool]"; }
std::string_view type_name(const Points&) { return "list of [x, y, z]"; }
std::string_view type_name(const BehaviourMap&) { return "map: class name -> behaviour"; }
std::string_view type_name(PredictionRule) { return "paper | belief"; }
std::string_view type_name(TargetSource) { return "given | learned | both"; }
std::string_view type_name(const LearnedPlaces&) { return "list of {position: [x, y, z], visits, idle [s]}"; }
std::string_view type_name(AdmittanceLaw) { return "constant | duchaine | lecours"; }

}  // namespace sharc::io
