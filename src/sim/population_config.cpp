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
  using Field = double UserParams::*;
  static const std::vector<std::pair<std::string, Field>> fields{
      {"hand_stiffness", &UserParams::hand_stiffness},
      {"hand_damping", &UserParams::hand_damping},
      {"relaxed_stiffness", &UserParams::relaxed_stiffness},
      {"relaxed_damping", &UserParams::relaxed_damping},
      {"follow_time", &UserParams::follow_time},
      {"hand_weight", &UserParams::hand_weight},
      {"force_noise", &UserParams::force_noise},
      {"force_noise_ratio", &UserParams::force_noise_ratio},
      {"tremor_amplitude", &UserParams::tremor_amplitude},
      {"tremor_frequency", &UserParams::tremor_frequency},
      {"max_force", &UserParams::max_force},
      {"reaction_time", &UserParams::reaction_time},
      {"rise_time", &UserParams::rise_time},
      {"release_time", &UserParams::release_time},
      {"push_force", &UserParams::push_force},
      {"oppose_force", &UserParams::oppose_force},
      {"touch_force", &UserParams::touch_force},
      {"push_time", &UserParams::push_time},
      {"rest_time", &UserParams::rest_time},
      {"force_wander", &UserParams::force_wander},
      {"aim_error", &UserParams::aim_error},
      {"aim_wander", &UserParams::aim_wander},
      {"deviation_angle", &UserParams::deviation_angle},
      {"deviation_distance", &UserParams::deviation_distance},
      {"reach_speed", &UserParams::reach_speed},
      {"stroke_log_spread", &UserParams::stroke_log_spread},
      {"stroke_duration", &UserParams::stroke_duration},
      {"stroke_gain", &UserParams::stroke_gain},
      {"aim_decay", &UserParams::aim_decay},
      {"lift_height", &UserParams::lift_height},
      {"carry_time", &UserParams::carry_time},
      {"path_curvature", &UserParams::path_curvature},
      {"amplitude_error", &UserParams::amplitude_error},
      {"replan_interval", &UserParams::replan_interval},
      {"hesitation_rate", &UserParams::hesitation_rate},
      {"reaim_rate", &UserParams::reaim_rate},
      {"load_model_error", &UserParams::load_model_error},
      {"adaptation_time", &UserParams::adaptation_time},
      {"deviate_force", &UserParams::deviate_force},
      {"opposite_aim_factor", &UserParams::opposite_aim_factor}};
  std::vector<std::string> names;
  for (const auto& f : fields) names.push_back(f.first);
  const auto read = [&](const char* which, UserParams& p) {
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
    for (const auto& [key, member] : fields) {
      if (!n[key]) continue;
      const double v = io::get_double(doc, n[key], path + "." + key);
      if (v < 0.0) io::fail_at(doc, n[key], path + "." + key + ": must be >= 0");
      p.*member = v;
    }
  };
  read("median", population.median);
  read("spread", population.spread);
  return population;
}

}  // namespace sharc::sim
