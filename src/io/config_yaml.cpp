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

ConfigDocument load_yaml(const std::filesystem::path& path) {
  // A directory opens and reads as empty on Linux, which would silently give the defaults.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string(), 0, 0, "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), 0, 0, "read error");
  return parse_yaml(ss.str(), path.string());
}

double get_double(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail_at(doc, node, path + ": expected a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail_at(doc, node, path + ": '" + node.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v)) fail_at(doc, node, path + ": must be finite");
  return v;
}

int get_int(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail_at(doc, node, path + ": expected an integer");
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    fail_at(doc, node, path + ": '" + node.Scalar() + "' is not an integer");
  }
}

bool get_bool(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail_at(doc, node, path + ": expected true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail_at(doc, node, path + ": '" + node.Scalar() + "' is not true or false");
  }
}

std::string get_string(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) fail_at(doc, node, path + ": expected a string");
  return node.Scalar();
}

Vec3 get_vec3(const ConfigDocument& doc, const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence() || node.size() != 3) fail_at(doc, node, path + ": expected a list of 3 numbers");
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
      fail_at(doc, kv.first, (path.empty() ? "" : path + ".") + key + ": duplicate key (first at line " +
                                 std::to_string(it->second) + ")");
  }
}
}  // namespace

void check_keys(const ConfigDocument& doc, const YAML::Node& map, const std::string& path,
                std::initializer_list<const char*> allowed) {
  if (!map.IsMap()) fail_at(doc, map, path + ": expected a mapping");
  check_unique_keys(doc, map, path);
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail_at(doc, kv.first, (path.empty() ? "" : path + ".") + key + ": unknown key (expected one of: " + list + ")");
    }
  }
}

namespace {

// Reads `key` of `section` into `value` when present, with the value's type deciding the parser.
struct SectionReader {
  const ConfigDocument& doc;
  const YAML::Node node;
  std::string path;

  [[nodiscard]] bool has(const char* key) const { return node && node[key]; }
  [[nodiscard]] std::string at(const char* key) const { return path + "." + key; }
  void read(const char* key, double& v) const { if (has(key)) v = get_double(doc, node[key], at(key)); }
  void read(const char* key, int& v) const { if (has(key)) v = get_int(doc, node[key], at(key)); }
  void read(const char* key, bool& v) const { if (has(key)) v = get_bool(doc, node[key], at(key)); }
  void read(const char* key, Vec3& v) const { if (has(key)) v = get_vec3(doc, node[key], at(key)); }
  void read(const char* key, std::size_t& v) const {
    if (!has(key)) return;
    const int i = get_int(doc, node[key], at(key));
    if (i < 0) fail_at(doc, node[key], at(key) + ": must be >= 0");
    v = static_cast<std::size_t>(i);
  }
  void read(const char* key, std::array<bool, 3>& v) const {
    if (!has(key)) return;
    const YAML::Node n = node[key];
    if (!n.IsSequence() || n.size() != 3) fail_at(doc, n, at(key) + ": expected a list of 3 booleans");
    for (std::size_t i = 0; i < 3; ++i) v[i] = get_bool(doc, n[i], at(key) + "[" + std::to_string(i) + "]");
  }
  void read(const char* key, Quat& q) const {
    if (!has(key)) return;
    const YAML::Node n = node[key];
    if (!n.IsSequence() || n.size() != 4) fail_at(doc, n, at(key) + ": expected a quaternion [x, y, z, w]");
    double c[4];
    for (std::size_t i = 0; i < 4; ++i) c[i] = get_double(doc, n[i], at(key) + "[" + std::to_string(i) + "]");
    q = Quat(c[3], c[0], c[1], c[2]);
    if (std::abs(q.norm() - 1.0) > 1e-3) fail_at(doc, n, at(key) + ": quaternion must have unit norm");
    q.normalize();
  }
};

// Finds the node a core field path ("admittance.mass[1]") points at, for locating validation errors.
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

}  // namespace

ControllerConfig controller_config(const ConfigDocument& doc) {
  const YAML::Node& root = doc.root;
  check_unique_keys(doc, root, "");
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    bool known = false;
    for (const char* k : {"period", "wrench", "admittance", "motion", "intention", "targets", "shared", "safety"})
      known = known || key == k;
    for (const char* k : kOtherSections) known = known || key == k;
    if (!known) fail_at(doc, kv.first, key + ": unknown section");
  }

  ControllerConfig c;
  if (root["period"]) c.period = get_double(doc, root["period"], "period");

  if (const YAML::Node n = root["wrench"]) {
    check_keys(doc, n, "wrench", {"sensor_to_tool", "tool_mass", "tool_cog", "gravity", "tare_samples",
                                  "lowpass_cutoff", "force_deadband", "torque_deadband"});
    const SectionReader r{doc, n, "wrench"};
    r.read("sensor_to_tool", c.wrench.sensor_to_tool);
    r.read("tool_mass", c.wrench.tool_mass);
    r.read("tool_cog", c.wrench.tool_cog_sensor);
    r.read("gravity", c.wrench.gravity_base);
    r.read("tare_samples", c.wrench.tare_samples);
    r.read("lowpass_cutoff", c.wrench.lowpass_cutoff);
    r.read("force_deadband", c.wrench.force_deadband);
    r.read("torque_deadband", c.wrench.torque_deadband);
  }
  if (const YAML::Node n = root["admittance"]) {
    check_keys(doc, n, "admittance", {"mass", "damping", "stiffness", "rotation_enabled",
                                      "rotational_inertia", "rotational_damping"});
    const SectionReader r{doc, n, "admittance"};
    r.read("mass", c.admittance.mass);
    r.read("damping", c.admittance.damping);
    r.read("stiffness", c.admittance.stiffness);
    r.read("rotation_enabled", c.admittance.rotation_enabled);
    r.read("rotational_inertia", c.admittance.rotational_inertia);
    r.read("rotational_damping", c.admittance.rotational_damping);
  }
  if (const YAML::Node n = root["motion"]) {
    check_keys(doc, n, "motion", {"omega", "zeta", "max_velocity", "max_acceleration"});
    const SectionReader r{doc, n, "motion"};
    r.read("omega", c.motion.omega);
    r.read("zeta", c.motion.zeta);
    r.read("max_velocity", c.motion.max_velocity);
    r.read("max_acceleration", c.motion.max_acceleration);
  }
  if (const YAML::Node n = root["intention"]) {
    check_keys(doc, n, "intention", {"posterior_time_constant", "behaviours"});
    const SectionReader r{doc, n, "intention"};
    r.read("posterior_time_constant", c.intention.posterior_time_constant);
    if (const YAML::Node b = n["behaviours"]) {
      if (!b.IsMap()) fail_at(doc, b, "intention.behaviours: expected a mapping class name -> behaviour");
      check_unique_keys(doc, b, "intention.behaviours");
      c.intention.class_behaviours.clear();
      for (const auto& kv : b) {
        const std::string cls = kv.first.Scalar();
        const std::string name = get_string(doc, kv.second, "intention.behaviours." + cls);
        Behaviour beh{};
        if (!behaviour_from_string(name, beh) || beh == Behaviour::None)
          fail_at(doc, kv.second, "intention.behaviours." + cls + ": '" + name +
                                      "' is not one of accompany, opposite, coinciding, coinciding_deviation");
        c.intention.class_behaviours.emplace_back(cls, beh);
      }
    }
  }
  if (const YAML::Node n = root["targets"]) {
    check_keys(doc, n, "targets", {"candidates", "max_candidates", "predict", "decision_time",
                                   "reach_tolerance", "min_path_length"});
    const SectionReader r{doc, n, "targets"};
    if (const YAML::Node cands = n["candidates"]) {
      if (!cands.IsSequence()) fail_at(doc, cands, "targets.candidates: expected a list of [x, y, z]");
      for (std::size_t i = 0; i < cands.size(); ++i)
        c.targets.candidates.push_back(get_vec3(doc, cands[i], "targets.candidates[" + std::to_string(i) + "]"));
    }
    r.read("max_candidates", c.targets.max_candidates);
    r.read("predict", c.targets.predict);
    r.read("decision_time", c.targets.decision_time);
    r.read("reach_tolerance", c.targets.reach_tolerance);
    r.read("min_path_length", c.targets.min_path_length);
  }
  if (const YAML::Node n = root["shared"]) {
    check_keys(doc, n, "shared", {"enabled", "transition_time", "restart_on_opposite"});
    const SectionReader r{doc, n, "shared"};
    r.read("enabled", c.shared.enabled);
    r.read("transition_time", c.shared.transition_time);
    r.read("restart_on_opposite", c.shared.restart_on_opposite);
  }
  if (const YAML::Node n = root["safety"]) {
    check_keys(doc, n, "safety", {"max_velocity", "max_acceleration", "max_angular_velocity",
                                  "max_angular_acceleration", "workspace_min", "workspace_max", "force_limit",
                                  "stale_timeout", "release_force", "release_time", "max_dt"});
    const SectionReader r{doc, n, "safety"};
    r.read("max_velocity", c.safety.max_velocity);
    r.read("max_acceleration", c.safety.max_acceleration);
    r.read("max_angular_velocity", c.safety.max_angular_velocity);
    r.read("max_angular_acceleration", c.safety.max_angular_acceleration);
    r.read("workspace_min", c.safety.workspace_min);
    r.read("workspace_max", c.safety.workspace_max);
    r.read("force_limit", c.safety.force_limit);
    r.read("stale_timeout", c.safety.stale_timeout);
    r.read("release_force", c.safety.release_force);
    r.read("release_time", c.safety.release_time);
    r.read("max_dt", c.safety.max_dt);
  }

  try {
    c.validate();
  } catch (const ConfigError& e) {
    fail_at(doc, locate(root, e.field()), e.what());
  }
  return c;
}

}  // namespace sharc::io
