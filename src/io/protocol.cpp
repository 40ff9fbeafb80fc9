#include "io/protocol.hpp"

#include <algorithm>

namespace sharc::io {

namespace {
std::string list_of(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}
std::string read_label(const ConfigDocument& doc, const YAML::Node& n, const std::string& path,
                       const std::vector<std::string>& labels) {
  const std::string label = get_string(doc, n, path);
  if (std::find(labels.begin(), labels.end(), label) == labels.end())
    fail_field(doc, n, path, "'" + label + "' is not a class (" + list_of(labels) + ")");
  return label;
}
}  // namespace

Protocol read_protocol(const ConfigDocument& doc, const std::vector<std::string>& labels, std::size_t num_targets) {
  Protocol p;
  p.file = doc.file;
  const YAML::Node root = doc.root;
  if (!root.IsMap() || !root["protocol"]) fail_at(doc, root, "expected a `protocol` section");
  check_keys(doc, root, "", {"protocol"});
  const YAML::Node proto = root["protocol"];
  check_keys(doc, proto, "protocol", {"version", "max_velocity", "steps"});
  if (!proto["version"]) fail_field(doc, proto, "protocol.version", "missing (this sharc reads version 1)");
  if (const int v = get_int(doc, proto["version"], "protocol.version"); v != kProtocolVersion)
    fail_field(doc, proto["version"], "protocol.version",
               std::to_string(v) + ": this sharc reads version " + std::to_string(kProtocolVersion));
  if (const YAML::Node v = proto["max_velocity"]) {
    p.max_velocity = get_double(doc, v, "protocol.max_velocity");
    if (!(*p.max_velocity > 0.0 && *p.max_velocity <= 1.0))
      fail_field(doc, v, "protocol.max_velocity", "must be in (0, 1] [m/s]");
  }
  const YAML::Node steps = proto["steps"];
  if (!steps || !steps.IsSequence() || steps.size() == 0)
    fail_field(doc, steps ? steps : proto, "protocol.steps", "expected a list of at least one step");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string at = "protocol.steps[" + std::to_string(i) + "]";
    const YAML::Node s = steps[i];
    check_keys(doc, s, at, {"class", "target", "duration", "change"});
    for (const char* key : {"class", "target", "duration"})
      if (!s[key]) fail_field(doc, s, at + "." + key, "missing");
    ProtocolStep step;
    step.label = read_label(doc, s["class"], at + ".class", labels);
    step.target = get_int(doc, s["target"], at + ".target");
    if (step.target < 0 || (num_targets > 0 && static_cast<std::size_t>(step.target) >= num_targets))
      fail_field(doc, s["target"], at + ".target",
                 std::to_string(step.target) + " is not an index of targets.candidates (" +
                     std::to_string(num_targets) + " of them)");
    step.duration = get_double(doc, s["duration"], at + ".duration");
    if (!(step.duration > 0.0 && step.duration <= 3600.0))
      fail_field(doc, s["duration"], at + ".duration", "must be in (0, 3600] [s]");
    if (const YAML::Node c = s["change"]) {
      check_keys(doc, c, at + ".change", {"to", "after"});
      if (!c["to"] || !c["after"]) fail_field(doc, c, at + ".change", "needs `to` (a class) and `after` [s]");
      step.change_to = read_label(doc, c["to"], at + ".change.to", labels);
      if (*step.change_to == step.label)
        fail_field(doc, c["to"], at + ".change.to", "is the step's own class: no change");
      step.change_after = get_double(doc, c["after"], at + ".change.after");
      if (!(step.change_after > 0.0 && step.change_after < step.duration))
        fail_field(doc, c["after"], at + ".change.after", "must be inside the step: in (0, duration) [s]");
    }
    p.steps.push_back(std::move(step));
  }
  return p;
}

}  // namespace sharc::io
