//! `sharc config`: the effective configuration (defaults + a YAML file), config/default.yaml and
//! docs/PARAMETERS.md, all written from the parameter tables (sharc/parameters.hpp).
#include "commands.hpp"
#include "common.hpp"

#include "io/config_json.hpp"
#include "sim/case_study.hpp"
#include "sim/interface_config.hpp"
#include "sim/operator.hpp"

#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

namespace sharc::cli {

namespace {

constexpr const char* kYamlHeader =
    "# sharc configuration: one YAML document for the CLI, the simulator and the ROS node.\n"
    "# Units are SI, frames are named. Every key is optional: an omitted key has the value shown here.\n"
    "# Written by `sharc config --defaults` from the parameter tables; docs/PARAMETERS.md gives types and\n"
    "# bounds, docs/TUNING.md guidance. (authors): a value from the paper authors' own code.\n"
    "# The `ros` section is read by the ROS node only (docs/ROS.md, ros/config/*.yaml).\n";

std::string document_yaml(const ControllerConfig& controller, const sim::CaseStudyConfig& case_study,
                          const sim::InterfaceConfig& interface, const std::string& header) {
  std::ostringstream out;
  out << header << '\n';
  io::dump_yaml(out, controller, true);
  io::dump_yaml_section(out, sim::kCaseStudySection, case_study, true);
  io::dump_yaml_section(out, sim::kInterfaceSection, interface, true);
  return out.str();
}

std::string parameters_markdown() {
  std::ostringstream out;
  out << "# Parameters\n\n"
         "Every key of the YAML configuration (`config/default.yaml`), with its type, default, unit, bounds and\n"
         "meaning. This file is written by `build/bin/sharc config --markdown` from the parameter tables in the\n"
         "code (`include/sharc/*.hpp`, `src/sim/case_study.hpp`, `src/sim/interface.hpp`, `src/sim/operator.hpp`);\n"
         "a test checks that it, "
         "`config/default.yaml` and the tables agree. An omitted key has its default. `sharc config --dump\n"
         "--config FILE` prints the configuration a file gives, every key included. The ROS node's own `ros:`\n"
         "section is in [ROS.md](ROS.md), generated the same way from its table (`ros/src/ros_config.hpp`).\n\n"
         "Bounds hold for every component of a vector or list. Besides them: `admittance.damping * period /\n"
         "admittance.mass` must be below 1 per axis (the discrete admittance would oscillate), the workspace box\n"
         "must be non-empty, `safety.release_force` below `safety.force_limit`, `safety.max_dt` at least\n"
         "`period`, at most 32 `targets.candidates`, `intention.simd_width` 0, 2, 4 or 8, and\n"
         "`case_study.places` at least as many as `case_study.objects`.\n\n"
         "## The controller (the core)\n\n";
  const ControllerConfig controller;
  io::parameters_markdown(out, controller);
  out << "\n## The simulator\n";
  io::parameters_markdown(out, sim::kCaseStudySection, sim::CaseStudyConfig{});
  out << "\nThe robot's interface (docs/SIMULATION.md): a named `profile` gives every value below (a key that\n"
         "contradicts it is an error); `profile: custom` takes the keys.\n";
  io::parameters_markdown(out, sim::kInterfaceSection, sim::InterfaceConfig{});
  out << "\n## The simulated operator\n\n"
         "The optional `operator:` section sets the simulated users' population (`sharc generate`, `sharc\n"
         "case-study`; docs/LEARNING.md 5): every parameter is log-normal across users around its median\n"
         "(`operator.median.KEY`) with a log-standard deviation (`operator.spread.KEY`, dimensionless; 0: every\n"
         "user has the median). Both must be >= 0.\n\n"
         "| key | median | spread | unit (of the median) | description |\n|---|---|---|---|---|\n";
  std::vector<double> spreads;
  const sim::UserParams median_params{}, spread_params = sim::UserPopulation::default_spread();
  sim::UserParams::visit_parameters(spread_params,
                                    [&](const ParameterInfo&, const double& v) { spreads.push_back(v); });
  std::size_t k = 0;
  sim::UserParams::visit_parameters(median_params, [&](const ParameterInfo& p, const double& median) {
    out << "| `" << p.name << "` | `" << io::value_text(median).inline_text << "` | `"
        << io::value_text(spreads[k++]).inline_text << "` | " << p.unit << " | " << p.description << " |\n";
  });
  return out.str();
}

void add_config(CLI::App& app, Run& run) {
  struct Options {
    std::string config;
    bool dump = false, defaults = false, markdown = false, json = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "config", "print the effective configuration (every key, with its default where the file omits it)");
  cmd->add_option("--config", opt->config, "YAML configuration to read (default: config/default.yaml)");
  cmd->add_flag("--dump", opt->dump, "print the effective configuration of --config (the default action)");
  cmd->add_flag("--defaults", opt->defaults, "print the built-in defaults (what config/default.yaml holds)");
  cmd->add_flag("--markdown", opt->markdown, "print the parameter tables as Markdown (docs/PARAMETERS.md)");
  cmd->add_flag("--json", opt->json,
                "print the controller's sections of --config as JSON, every key included (for the WebAssembly "
                "page, which has no YAML reader)");
  cmd->callback([&run, opt] {
    run = [opt] {
      if (opt->markdown) {
        std::cout << parameters_markdown();
        return 0;
      }
      if (opt->defaults) {
        std::cout << document_yaml(ControllerConfig{}, sim::CaseStudyConfig{}, sim::InterfaceConfig{}, kYamlHeader);
        return 0;
      }
      const auto path = or_default(opt->config, "config/default.yaml");
      const auto doc = io::load_yaml(path);
      const ControllerConfig controller = io::controller_config(doc);
      if (opt->json) {
        std::cout << io::config_to_json(controller).dump(1) << '\n';
        return 0;
      }
      const sim::CaseStudyConfig case_study = sim::case_study_config(doc);
      std::cout << document_yaml(controller, case_study, sim::interface_config(doc),
                                 "# sharc: the effective configuration of " + path.string() +
                                     " (its keys, and the defaults of the keys it omits)\n");
      return 0;
    };
  });
}

const Registrar registrar(60, add_config);

}  // namespace

}  // namespace sharc::cli
