#include "sim/case_study_setup.hpp"

#include "io/config_yaml.hpp"
#include "sim/case_study_operator.hpp"
#include "sim/interface_config.hpp"
#include "sim/mujoco_plant.hpp"
#include "sim/population_config.hpp"

#include <stdexcept>

namespace sharc::sim {

PlantFactory plant_factory(bool mujoco) { return plant_factory(mujoco, InterfaceConfig{}, 0.001); }

PlantFactory plant_factory(bool mujoco, const InterfaceConfig& interface, double period) {
  interface.validate();
  return [mujoco, interface, period](unsigned seed) -> std::unique_ptr<Plant> {
    SensorModel sensor;
    sensor.seed = seed;
    std::unique_ptr<Plant> robot;
    if (mujoco) {
      MujocoIiwaConfig mc;
      mc.sensor = sensor;
      robot = std::make_unique<MujocoIiwaPlant>(mc);
    } else {
      robot = std::make_unique<IdealPlant>(sensor);
    }
    return behind_interface(std::move(robot), interface, period);
  };
}

CaseStudyRun case_study_run(const io::ConfigDocument& doc, std::optional<MlpModel> model,
                            const CaseStudyOverrides& overrides) {
  if (overrides.plant != "mujoco" && overrides.plant != "ideal")
    throw std::invalid_argument("plant: '" + overrides.plant + "' is not one of mujoco, ideal");
  const std::string& rule = overrides.prediction;
  if (!rule.empty() && rule != "paper" && rule != "belief" && rule != "both")
    throw std::invalid_argument("prediction: '" + rule + "' is not one of paper, belief, both");
  for (const auto& m : overrides.modes) (void)case_study_mode(m);  // std::invalid_argument naming the known ones
  if (!overrides.tank.empty() && overrides.tank != "on" && overrides.tank != "off")
    throw std::invalid_argument("tank: '" + overrides.tank + "' is not one of on, off");
  if (overrides.threads < 0) throw std::invalid_argument("threads: must be >= 0");
  InterfaceConfig interface = interface_config(doc);
  if (!overrides.interface.empty()) interface = interface_profile(overrides.interface);  // names the known ones
  CaseStudyRun cs;
  cs.controller = io::controller_config(doc);
  cs.config = case_study_config(doc);
  if (overrides.users) cs.config.users = *overrides.users;
  if (overrides.trials) cs.config.trials = *overrides.trials;
  if (overrides.seed) cs.config.seed = *overrides.seed;
  if (overrides.faults) cs.config.faults.enabled = true;
  cs.config.validate();  // the overrides against the same bounds as the document's values
  cs.modes = overrides.modes;
  if (rule == "both") {
    std::vector<std::string> expanded;
    for (const auto& m : cs.modes) {
      if (m == "shared") {
        expanded.insert(expanded.end(), {"shared_paper", "shared_belief"});
      } else {
        expanded.push_back(m);
      }
    }
    cs.modes = expanded;
  } else if (!rule.empty()) {
    cs.controller.targets.prediction = rule == "paper" ? PredictionRule::Paper : PredictionRule::Belief;
  }
  if (!overrides.tank.empty()) cs.controller.tank.enabled = overrides.tank == "on";
  if (!overrides.targets.empty() && !case_study_targets_from_string(overrides.targets, cs.targets))
    throw std::invalid_argument("--targets '" + overrides.targets + "' is not one of given, all, learned");
  cs.threads = overrides.threads;
  if (overrides.first_user) cs.first_user = *overrides.first_user;
  cs.model = std::move(model);
  cs.interface = interface;
  cs.plant = plant_factory(overrides.plant == "mujoco", interface, cs.controller.period);
  // Held-out users: not those the default model was trained or tested on; the population of the
  // document's `operator` section, who have learned how long the arm behind `interface` lags.
  cs.make_operator = case_study_operators(cs.config, cs.controller, 1, population_config(doc), interface.delay);
  return cs;
}

nlohmann::json case_study_options(const CaseStudyRun& cs, const std::string& config, const std::string& model,
                                  const std::string& plant) {
  nlohmann::json options = {{"config", config},
          {"model", model.empty() ? nlohmann::json(nullptr) : nlohmann::json(model)},
          {"plant", plant},
          {"interface", cs.interface.profile},
          {"users", cs.config.users},
          {"trials", cs.config.trials},
          {"seed", cs.config.seed},
          {"faults", cs.config.faults.enabled},
          {"modes", cs.modes},
          {"prediction", io::value_text(cs.controller.targets.prediction).inline_text},
          {"tank", cs.controller.tank.enabled}};
  if (cs.targets != CaseStudyTargets::Given) options["targets"] = std::string(to_string(cs.targets));
  return options;
}

}  // namespace sharc::sim
