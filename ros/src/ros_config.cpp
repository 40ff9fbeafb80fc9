#include "ros_config.hpp"

#include "sharc/config_error.hpp"

#include <optional>
#include <string>
#include <vector>

namespace sharc::ros1 {

namespace {

void merge_into(YAML::Node target, const YAML::Node& source) {
  for (const auto& kv : source) {
    const std::string key = kv.first.Scalar();
    YAML::Node existing = target[key];
    if (existing && existing.IsMap() && kv.second.IsMap()) {
      merge_into(existing, kv.second);
    } else {
      target[key] = YAML::Clone(kv.second);
    }
  }
}

// A ROS name (topic, namespace) or tf frame: letters, digits, _ and /.
bool is_name(const std::string& s) {
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '/';
    if (!ok) return false;
  }
  return true;
}

std::string with_unit(const RosParameterInfo& p, const std::string& what) {
  return p.unit.empty() ? what : what + " [" + std::string(p.unit) + "]";
}

// Reads one key of the section, checked by its row (io::InputError at the key).
struct Reader {
  const io::ConfigDocument& doc;
  const YAML::Node& section;

  [[nodiscard]] std::string path(const RosParameterInfo& p) const { return "ros." + std::string(p.key); }
  void number(const RosParameterInfo& p, const YAML::Node& n, double v) const {
    if (!p.bounds.contains(v)) io::fail_at(doc, n, path(p) + ": " + with_unit(p, p.bounds.requirement()));
  }
  void read(const RosParameterInfo& p, const YAML::Node& n, double& v) const {
    v = io::get_double(doc, n, path(p));
    number(p, n, v);
  }
  void read(const RosParameterInfo& p, const YAML::Node& n, int& v) const {
    v = io::get_int(doc, n, path(p));
    number(p, n, v);
  }
  void read(const RosParameterInfo& p, const YAML::Node& n, bool& v) const { v = io::get_bool(doc, n, path(p)); }
  void read(const RosParameterInfo& p, const YAML::Node& n, std::string& v) const {
    v = io::get_string(doc, n, path(p));
    if (p.names == RosName::None) return;
    if (p.names == RosName::Topic && v.empty()) io::fail_at(doc, n, path(p) + ": must not be empty");
    if (!is_name(v)) {
      const char* what = p.names == RosName::Frame ? "frame name" : "ROS name";
      io::fail_at(doc, n, path(p) + ": '" + v + "' is not a valid " + what + " (letters, digits, _ and /)");
    }
  }
  void read(const RosParameterInfo& p, const YAML::Node& n, StampPolicy& v) const {
    const std::string name = io::get_string(doc, n, path(p));
    if (name == to_string(StampPolicy::Arrival)) {
      v = StampPolicy::Arrival;
    } else if (name == to_string(StampPolicy::Sensor)) {
      v = StampPolicy::Sensor;
    } else {
      io::fail_at(doc, n, path(p) + ": '" + name + "' is neither 'arrival' nor 'sensor'");
    }
  }
  template <class T>
  void read(const RosParameterInfo& p, const YAML::Node& n, std::optional<T>& v) const {
    T value{};
    read(p, n, value);
    v = value;
  }
  template <class T>
  void operator()(const RosParameterInfo& p, T& field) const {
    const YAML::Node n = section[std::string(p.key)];
    if (n) read(p, n, field);
  }
};

// The default column of docs/ROS.md.
std::string default_text(double v) { return io::value_text(v).inline_text; }
std::string default_text(int v) { return std::to_string(v); }
std::string default_text(bool v) { return v ? "true" : "false"; }
std::string default_text(const std::string& v) { return "`" + v + "`"; }
std::string default_text(StampPolicy v) { return "`" + std::string(to_string(v)) + "`"; }
template <class T>
std::string default_text(const std::optional<T>& v) {
  return v ? default_text(*v) : "unset";
}

}  // namespace

RosConfig ros_config(const io::ConfigDocument& doc) {
  RosConfig c;
  const YAML::Node n = doc.root["ros"];
  if (!n || n.IsNull()) return c;
  std::vector<std::string> keys;
  RosConfig::visit_parameters(c, [&](const RosParameterInfo& p, const auto&) { keys.emplace_back(p.key); });
  io::check_keys(doc, n, "ros", keys);
  RosConfig::visit_parameters(c, Reader{doc, n});
  return c;
}

std::string ros_parameters_markdown() {
  std::string out = "| key (`ros:`) | default | unit | meaning |\n| --- | --- | --- | --- |\n";
  const RosConfig defaults;
  RosConfig::visit_parameters(defaults, [&](const RosParameterInfo& p, const auto& value) {
    out += "| `" + std::string(p.key) + "` | " + default_text(value) + " | " + std::string(p.unit) + " | " +
           std::string(p.description) + " |\n";
  });
  return out;
}

void apply_ros_config(const RosConfig& ros, ControllerConfig& config) {
  config.period = 1.0 / ros.rate;
  if (ros.watchdog_timeout) config.safety.stale_timeout = *ros.watchdog_timeout;
  // A watchdog shorter than a cycle would trip between every two wrench samples.
  if (config.safety.stale_timeout < config.period)
    throw ConfigError("ros.watchdog_timeout", "must be at least one control period (1 / ros.rate) [s]");
  if (config.safety.max_dt < config.period) config.safety.max_dt = config.period;
  config.validate();
}

InputChecks input_checks(const RosConfig& ros, const ControllerConfig& config) {
  InputChecks c;
  c.pose_frame = ros.pose_frame();
  c.wrench_frame = ros.state_wrench_frame;
  c.stamps = ros.stamp_policy;
  c.stamp_tolerance_s = ros.stamp_tolerance;
  c.stamp_late_s = config.safety.stale_timeout;
  c.max_reach_m = ros.max_reach;
  c.workspace_margin_m = config.safety.measured_position_margin;  // the core's bound, named by the node
  c.workspace_min = config.safety.workspace_min;
  c.workspace_max = config.safety.workspace_max;
  return c;
}

io::ConfigDocument merge_overlay(const io::ConfigDocument& base, const io::ConfigDocument& overlay) {
  io::ConfigDocument merged{base.file + " + " + overlay.file, YAML::Clone(base.root)};
  merge_into(merged.root, overlay.root);
  return merged;
}

std::string resolve_topic(const std::string& ns, const std::string& topic) {
  if (!topic.empty() && topic.front() == '/') return topic;
  if (ns.empty()) return topic;
  return ns.back() == '/' ? ns + topic : ns + "/" + topic;
}

}  // namespace sharc::ros1
