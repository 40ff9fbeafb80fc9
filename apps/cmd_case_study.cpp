#include "commands.hpp"
#include "common.hpp"

#include "io/atomic_file.hpp"
#include "io/gnuplot.hpp"
#include "learn/progress.hpp"
#include "sim/case_study.hpp"
#include "sim/case_study_report.hpp"
#include "sim/mujoco_plant.hpp"
#include "sim/case_study_operator.hpp"

#include <iostream>
#include <memory>

namespace sharc::cli {

namespace {

void add_case_study(CLI::App& app, Run& run) {
  struct Options {
    std::string config, model, out = "out/case_study", plant = "mujoco";
    int trials = 0, users = 0;
    long seed = -1;
    bool json = false;
    bool faults = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "case-study", "the paper's pick-and-place case study (Sec. 7), shared vs passive, on simulated users");
  cmd->add_option("--config", opt->config, "YAML configuration (default: config/default.yaml)");
  cmd->add_option("--model", opt->model, "classifier model JSON (default: models/default.json)");
  cmd->add_option("--trials", opt->trials, "trials per user and mode (default: case_study.trials)")->check(CLI::Range(1, 100));
  cmd->add_option("--users", opt->users, "held-out simulated users (default: case_study.users)")->check(CLI::Range(1, 100));
  cmd->add_option("--seed", opt->seed, "seed of task orders and noise (default: case_study.seed)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--plant", opt->plant, "mujoco (the simulated iiwa) or ideal (robot = command)")
      ->check(CLI::IsMember({"mujoco", "ideal"}));
  cmd->add_option("--out", opt->out, "directory for logs, summary.json and figures");
  cmd->add_flag("--json", opt->json, "print summary.json instead of the table");
  cmd->add_flag("--faults", opt->faults,
                "inject sensor dropouts, NaN bursts, bias drift and force spikes (summary.json gets `faults`)");
  cmd->callback([&run, opt] {
    run = [opt] {
      const auto doc = io::load_yaml(or_default(opt->config, "config/default.yaml"));
      sim::CaseStudyRun cs;
      cs.controller = io::controller_config(doc);
      cs.config = sim::case_study_config(doc);
      if (opt->trials > 0) cs.config.trials = opt->trials;
      if (opt->users > 0) cs.config.users = opt->users;
      if (opt->seed >= 0) cs.config.seed = static_cast<unsigned>(opt->seed);
      if (opt->faults) cs.config.faults.enabled = true;
      cs.model = io::load_model(or_default(opt->model, "models/default.json")).model;
      const bool mujoco = opt->plant == "mujoco";
      cs.plant = [mujoco](unsigned seed) -> std::unique_ptr<sim::Plant> {
        sim::SensorModel sensor;
        sensor.seed = seed;
        if (mujoco) {
          sim::MujocoIiwaConfig mc;
          mc.sensor = sensor;
          return std::make_unique<sim::MujocoIiwaPlant>(mc);
        }
        return std::make_unique<sim::IdealPlant>(sensor);
      };
      // Held-out users: not those the default model was trained or tested on.
      cs.make_operator = sim::case_study_operators(cs.config);
      const std::filesystem::path dir = opt->out;
      std::filesystem::create_directories(dir);
      cs.out_dir = dir;
      learn::ProgressBar bar("case study", static_cast<std::size_t>(cs.config.users * cs.config.trials * 2));
      cs.progress = [&bar](int done, int) { bar.update(static_cast<std::size_t>(done)); };
      const sim::CaseStudyResult result = sim::run_case_study(cs);
      bar.finish();

      nlohmann::json summary = sim::summary_json(result);
      summary["config"] = {{"plant", opt->plant}, {"users", cs.config.users}, {"trials", cs.config.trials},
                           {"seed", cs.config.seed}, {"faults", cs.config.faults.enabled}};
      io::write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
      const std::string table = sim::format_table(result);
      io::write_file_atomically(dir / "table.txt", table);
      if (io::gnuplot_available()) {
        sim::write_figures(dir, cs.config, result);
      } else {
        std::cerr << "sharc: gnuplot not found, figures skipped\n";
      }
      if (opt->json) {
        std::cout << summary.dump(2) << "\n";
      } else {
        std::cout << table << "wrote " << (dir / "summary.json").string() << ", figures and per-step logs in "
                  << dir.string() << "\n";
      }
      return 0;
    };
  });
}

const Registrar registrar(0, add_case_study);

}  // namespace

}  // namespace sharc::cli
