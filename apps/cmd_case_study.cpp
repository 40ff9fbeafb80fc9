#include "commands.hpp"
#include "common.hpp"

#include "io/atomic_file.hpp"
#include "io/error.hpp"
#include "io/config_yaml.hpp"
#include "io/gnuplot.hpp"
#include "learn/progress.hpp"
#include "sim/case_study.hpp"
#include "sim/case_study_report.hpp"
#include "sim/case_study_setup.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace sharc::cli {

namespace {

// The folder a run writes to when --out is not given: the main job's out/case_study, or, for a run
// with other options, a folder named after them, so that a quick --plant ideal run cannot overwrite
// the main job's figures.
std::filesystem::path default_out_dir(const std::vector<std::string>& changed) {
  std::string name = "case_study";
  for (const auto& c : changed) name += "-" + c;
  return std::filesystem::path("out") / name;
}

struct CaseStudyOptions {
  std::string config, model, out, plant = "mujoco", interface, targets;
  sim::CaseStudyConfig defaults{};
  int trials = defaults.trials, users = defaults.users;
  unsigned seed = defaults.seed;
  bool json = false, faults = false, force = false;
  std::vector<std::string> modes{"shared", "passive"};
  std::string prediction, tank;
  int threads = 0;
  // Given on the command line (else the configuration's case_study section decides).
  bool given_trials = false, given_users = false, given_seed = false, given_modes = false;
};

// The command line's overrides of the configuration, and in `changed` the options that make this run
// other than the main job (they name its default folder).
sim::CaseStudyOverrides overrides_of(const CaseStudyOptions& opt, std::vector<std::string>& changed) {
  if (!opt.config.empty()) changed.push_back("config_" + std::filesystem::path(opt.config).stem().string());
  if (!opt.model.empty()) changed.push_back("model_" + std::filesystem::path(opt.model).stem().string());
  if (opt.plant != "mujoco") changed.push_back("plant_" + opt.plant);
  sim::CaseStudyOverrides overrides;
  overrides.plant = opt.plant;
  overrides.interface = opt.interface;
  if (!opt.interface.empty()) changed.push_back("interface_" + opt.interface);
  if (opt.given_users) {
    overrides.users = opt.users;
    changed.push_back("users_" + std::to_string(opt.users));
  }
  if (opt.given_trials) {
    overrides.trials = opt.trials;
    changed.push_back("trials_" + std::to_string(opt.trials));
  }
  if (opt.given_seed) {
    overrides.seed = opt.seed;
    changed.push_back("seed_" + std::to_string(opt.seed));
  }
  if (opt.faults) {
    overrides.faults = true;
    changed.push_back("faults");
  }
  overrides.modes = opt.modes;
  if (opt.given_modes) {
    std::string joined;
    for (const auto& m : opt.modes) joined += (joined.empty() ? "" : "+") + m;
    changed.push_back("modes_" + joined);
  }
  overrides.prediction = opt.prediction;
  if (!opt.prediction.empty()) changed.push_back("prediction_" + opt.prediction);
  if (!opt.tank.empty()) changed.push_back("tank_" + opt.tank);
  overrides.tank = opt.tank;
  if (!opt.targets.empty() && opt.targets != "given") changed.push_back("targets_" + opt.targets);
  overrides.targets = opt.targets;
  overrides.threads = opt.threads;
  return overrides;
}

// Writes `options` to dir/run.json. A folder of another run is not overwritten by accident (the same
// run again is: it is deterministic), unless --force.
void claim_out_dir(const std::filesystem::path& dir, const nlohmann::json& options, bool force) {
  const std::filesystem::path run_file = dir / "run.json";
  if (!force && std::filesystem::exists(run_file)) {
    nlohmann::json previous;
    try {
      previous = nlohmann::json::parse(io::read_text_file(run_file));
    } catch (const nlohmann::json::exception&) {
      previous = nullptr;
    }
    if (previous != options)
      throw io::InputError(dir.string(), 0, 0,
                           "holds a case study run with other options (" + run_file.string() +
                               "); choose another --out or pass --force to overwrite it");
  }
  std::filesystem::create_directories(dir);
  io::write_file_atomically(run_file, options.dump(2) + "\n");
}

int run_case_study(const CaseStudyOptions& opt) {
  const auto doc = io::load_yaml(or_default(opt.config, "config/default.yaml"));
  std::vector<std::string> changed;
  const sim::CaseStudyOverrides overrides = overrides_of(opt, changed);
  sim::CaseStudyRun cs =
      sim::case_study_run(doc, io::load_model(or_default(opt.model, "models/default.json")).model, overrides);

  const std::filesystem::path dir = opt.out.empty() ? default_out_dir(changed) : std::filesystem::path(opt.out);
  const nlohmann::json options = sim::case_study_options(cs, or_default(opt.config, "config/default.yaml").string(),
                                                         or_default(opt.model, "models/default.json").string(),
                                                         opt.plant);
  claim_out_dir(dir, options, opt.force);
  cs.out_dir = dir;
  learn::ProgressBar bar("case study", static_cast<std::size_t>(cs.config.users * cs.config.trials) * cs.modes.size());
  cs.progress = [&bar](int done, int) { bar.update(static_cast<std::size_t>(done)); };
  const sim::CaseStudyResult result = sim::run_case_study(cs);
  bar.finish();

  nlohmann::json summary = sim::summary_json(result);
  summary["config"] = options;
  io::write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  const std::string table = sim::format_table(result);
  io::write_file_atomically(dir / "table.txt", table);
  if (io::gnuplot_available()) {
    sim::write_figures(dir, cs.config, result);
  } else {
    std::cerr << "sharc: gnuplot not found, figures skipped\n";
  }
  if (opt.json) {
    std::cout << summary.dump(2) << "\n";
  } else {
    std::cout << table << "wrote " << (dir / "summary.json").string() << ", figures and per-step logs in "
              << dir.string() << "\n";
  }
  return 0;
}

void add_case_study(CLI::App& app, Run& run) {
  auto opt = std::make_shared<CaseStudyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "case-study", "the paper's pick-and-place case study (Sec. 7), shared vs passive and the variable-admittance "
      "baselines, on simulated users");
  cmd->add_option("--config", opt->config, "YAML configuration (default: config/default.yaml)");
  cmd->add_option("--model", opt->model, "classifier model JSON (default: models/default.json)");
  cmd->add_option("--trials", opt->trials, "trials per user and mode (overrides case_study.trials)")->check(in_range(1, 100));
  cmd->add_option("--users", opt->users, "held-out simulated users (overrides case_study.users)")->check(in_range(1, 100));
  cmd->add_option("--seed", opt->seed, "seed of task orders and noise (overrides case_study.seed)")
      ->check(in_range(0, 4294967295.0));
  cmd->add_option("--plant", opt->plant, "mujoco (the simulated iiwa) or ideal (robot = command)")
      ->check(CLI::IsMember({"mujoco", "ideal"}));
  cmd->add_option("--interface", opt->interface,
                  "the robot's interface between command and measured pose: none or iiwa_stack (the real lab arm's "
                  "delay and ripple; overrides interface.profile)")
      ->check(CLI::IsMember(sim::interface_profiles()));
  cmd->add_option("--out", opt->out,
                  "directory for logs, summary.json and figures (default: out/case_study, or a folder named after "
                  "the options that differ from the defaults)");
  cmd->add_flag("--force", opt->force, "overwrite a --out folder that holds a run with other options");
  cmd->add_flag("--json", opt->json, "print summary.json instead of the table");
  std::string mode_names;
  for (const auto& m : sim::case_study_modes()) mode_names += (mode_names.empty() ? "" : ", ") + m.name;
  cmd->add_option("--modes", opt->modes, "comma-separated strategies to run on the same users (" + mode_names + ")")
      ->delimiter(',')
      ->check([](const std::string& name) -> std::string {
        try {
          (void)sim::case_study_mode(name);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      });
  cmd->add_option("--prediction", opt->prediction,
                  "target prediction rule of the shared mode: paper (Sec. 6), belief, or both (shared_paper and "
                  "shared_belief in place of shared); default: targets.prediction")
      ->check(CLI::IsMember({"paper", "belief", "both"}));
  cmd->add_option("--targets", opt->targets,
                  "candidate targets: given (task-aware: the objects left or the places free), all (every object and "
                  "place at every action) or learned (none typed: learned from the dwells, each user's over its trials)")
      ->check(CLI::IsMember({"given", "all", "learned"}));
  cmd->add_option("--tank", opt->tank, "energy tank on the autonomy: on or off (overrides tank.enabled)")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--threads", opt->threads, "worker threads (0: one per core); the results do not depend on it")
      ->check(in_range(0, 256));
  cmd->add_flag("--faults", opt->faults,
                "inject sensor dropouts, NaN bursts, bias drift and force spikes (summary.json gets `faults`)");
  cmd->callback([&run, opt, cmd] {
    opt->given_trials = cmd->count("--trials") > 0;
    opt->given_users = cmd->count("--users") > 0;
    opt->given_seed = cmd->count("--seed") > 0;
    opt->given_modes = cmd->count("--modes") > 0;
    run = [opt] { return run_case_study(*opt); };
  });
}

const Registrar registrar(0, add_case_study);

}  // namespace

}  // namespace sharc::cli
