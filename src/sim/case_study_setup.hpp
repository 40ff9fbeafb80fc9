#pragma once
//! The case study as `sharc case-study` sets it up, for every front end (the CLI, the Python binding):
//! the configuration document's controller and case_study sections, the front end's overrides, the
//! strategies to compare, the plant and the held-out simulated operators (the `operator` section's
//! population).

#include "sim/case_study.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace sharc::sim {

//! What a front end may set over the configuration document (`sharc case-study --users ...`).
struct CaseStudyOverrides {
  std::optional<int> users;
  std::optional<int> trials;
  std::optional<unsigned> seed;
  std::optional<int> first_user;  //!< CaseStudyRun::first_user
  bool faults = false;           //!< inject sensor faults (case_study.faults.enabled)
  std::string plant = "mujoco";  //!< "mujoco" (the simulated iiwa) or "ideal" (robot = command)
  std::string interface;         //!< "" (the document's `interface` section) or a profile name (none, iiwa_stack)
  std::vector<std::string> modes{"shared", "passive"};  //!< names from case_study_modes()
  //! The shared mode's prediction rule: "" (targets.prediction), "paper", "belief", or "both"
  //! (shared_paper and shared_belief in place of shared).
  std::string prediction;
  std::string tank;  //!< "" (tank.enabled), "on" or "off": the energy tank in every mode
  std::string targets;  //!< "" or "given" (task-aware), "all" or "learned": CaseStudyTargets
  int threads = 0;  //!< worker threads, 0: one per core (the results do not depend on it)
};

//! The run for `doc`, `model` and `overrides` (progress, out_dir unset). Throws io::InputError for a bad
//! document (at the offending key), ConfigError for an override out of range (`case_study.users`) and
//! std::invalid_argument for an unknown plant, interface profile, mode or prediction rule.
[[nodiscard]] CaseStudyRun case_study_run(const io::ConfigDocument& doc, std::optional<MlpModel> model,
                                          const CaseStudyOverrides& overrides);

//! What ran, as summary.json's `config` and run.json: the configuration and model (as named by the front
//! end), plant, interface profile, users, trials, seed, faults, modes, prediction, tank.
[[nodiscard]] nlohmann::json case_study_options(const CaseStudyRun& run, const std::string& config,
                                                const std::string& model, const std::string& plant);

}  // namespace sharc::sim
