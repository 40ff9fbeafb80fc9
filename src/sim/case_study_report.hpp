#pragma once
//! The case study's report: the table and summary.json (format_table, summary_json: case_study.hpp) and
//! the figures (gnuplot PNGs from the per-step logs, each with the .gp script beside it
//! that regenerates it: `cd out/case_study && gnuplot workspace.png.gp`).

#include "sim/case_study.hpp"

#include <filesystem>

namespace sharc::sim {

//! The trial the figures show.
struct FigureTrial {
  int user = 0, trial = 0;
  int classes = 0;  //!< distinct classes among its virtual trajectories at the decisions (0-4)
};

//! The first trial (user, then trial order) whose virtual trajectories show the most distinct classes
//! at the decisions, read from the shared-mode decision logs in `dir` (all four if any trial has them).
[[nodiscard]] FigureTrial choose_figure_trial(const std::filesystem::path& dir, const CaseStudyConfig& config);

//! Writes into `dir`, for the trial choose_figure_trial() picks: force_shared.png (Fig. 5: the operator
//! force in shared mode, with the same trial's passive-mode mean and maximum as reference lines),
//! workspace.png (Fig. 4: top view with the objects, places, start and robot base, the virtual
//! trajectories coloured by class at each decision, and the executed paths of both modes on top) and
//! modes.png (the classified behaviour and the controller mode over time, one time axis). Uses the modes
//! `shared` and `passive`; writes nothing when either was not run.
//! Throws io::InputError if gnuplot fails.
void write_figures(const std::filesystem::path& dir, const CaseStudyConfig& config, const CaseStudyResult& result);

}  // namespace sharc::sim
