#include "sim/population_config.hpp"

#include "io/config_yaml.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace sharc::sim {

// The optional `operator:` section of the configuration: population medians and log-spreads.
//   operator:
//     median: {hand_stiffness: 350, reach_speed: 0.12, ...}
//     spread: {push_force: 0.3, ...}
UserPopulation population_config(const io::ConfigDocument& doc) {
  UserPopulation population;
  const YAML::Node section = doc.root["operator"];
  if (!section) return population;
  io::check_keys(doc, section, "operator", {"median", "spread"});
  // The keys and their bounds: UserParams' table (sim/operator.hpp).
  std::vector<std::string> names;
  UserParams::visit_parameters(population.median, [&](const ParameterInfo& p, const double&) { names.emplace_back(p.name); });
  const auto read = [&](const char* which, UserParams& params) {
    const YAML::Node n = section[which];
    if (!n) return;
    const std::string path = std::string("operator.") + which;
    if (!n.IsMap()) io::fail_at(doc, n, path + ": expected a map of parameter: value");
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(names.begin(), names.end(), key) == names.end()) {
        std::string list;
        for (const auto& name : names) list += (list.empty() ? "" : ", ") + name;
        io::fail_at(doc, kv.first, path + "." + key + ": unknown operator parameter (expected one of: " + list + ")");
      }
    }
    UserParams::visit_parameters(params, [&](const ParameterInfo& p, double& value) {
      const std::string key(p.name);
      if (!n[key]) return;
      const double v = io::get_double(doc, n[key], path + "." + key);
      if (!p.bounds.contains(v)) io::fail_at(doc, n[key], path + "." + key + ": " + p.bounds.requirement());
      value = v;
    });
  };
  read("median", population.median);
  read("spread", population.spread);
  return population;
}

}  // namespace sharc::sim
