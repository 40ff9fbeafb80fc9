// The case study end to end (small: one user, one trial per mode) on both plants.
#include "rule_model.hpp"

#include "sim/case_study.hpp"
#include "sim/case_study_operator.hpp"
#include "sim/case_study_report.hpp"
#include "io/gnuplot.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

using namespace sharc;
using namespace sharc::sim;

namespace {
CaseStudyRun small_run(bool mujoco) {
  CaseStudyRun run;
  run.controller = ControllerConfig{};
  run.controller.wrench.tare_samples = 200;  // the simulated sensor carries the handle's weight
  run.controller.safety.workspace_min = Vec3(0.2, -0.6, 0.15);
  run.controller.safety.workspace_max = Vec3(0.8, 0.6, 0.8);
  run.model = test::rule_model();
  run.config.users = 1;
  run.config.trials = 1;
  run.config.seed = 5;
  if (const char* d = std::getenv("SHARC_CASE_STUDY_DEBUG_DIR")) run.out_dir = d;
  run.plant = plant_factory(mujoco);
  run.make_operator = case_study_operators(run.config);
  return run;
}

// The result of mode `name`; a missing mode is a test failure, not a crash.
const ModeResult& at(const CaseStudyResult& r, const char* name) {
  if (const ModeResult* m = r.find(name)) return *m;
  throw std::runtime_error(std::string("no mode ") + name + " in the result");
}

std::string two(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}
}  // namespace

TEST(CaseStudy, IdealPlantCompletesAllSixActionsInBothModes) {
  const CaseStudyResult r = run_case_study(small_run(false));
  EXPECT_EQ(at(r, "shared").tasks_completed, 6);
  EXPECT_EQ(at(r, "passive").tasks_completed, 6);
  EXPECT_EQ(at(r, "shared").tasks_attempted, 6);
  EXPECT_EQ(at(r, "passive").predictions, 0);  // H-L control disabled: nothing is predicted
  EXPECT_GT(at(r, "shared").predictions, 0);
  EXPECT_EQ(at(r, "shared").limit_violations, 0u);
  EXPECT_EQ(at(r, "passive").limit_violations, 0u);
  EXPECT_EQ(at(r, "shared").nonfinite_outputs, 0u);
  // The operator pushes: forces are those of hand guiding, not zero and not absurd.
  EXPECT_GT(at(r, "passive").force.mean, 5.0);
  EXPECT_LT(at(r, "passive").force.max, 120.0);
  EXPECT_EQ(at(r, "passive").force.min, 0.0);  // hands off between actions
  // Six actions among these targets cover at least the straight-line distances (> 2 m).
  EXPECT_GT(at(r, "passive").path_length, 2.0);
}

TEST(CaseStudy, MujocoPlantCompletesAllSixActionsInBothModes) {
  const CaseStudyResult r = run_case_study(small_run(true));
  EXPECT_EQ(at(r, "shared").tasks_completed, 6);
  EXPECT_EQ(at(r, "passive").tasks_completed, 6);
  EXPECT_EQ(at(r, "shared").limit_violations, 0u);
  EXPECT_EQ(at(r, "passive").limit_violations, 0u);
}

TEST(CaseStudy, IsDeterministicForAFixedSeed) {
  const CaseStudyResult a = run_case_study(small_run(false));
  const CaseStudyResult b = run_case_study(small_run(false));
  EXPECT_EQ(at(a, "shared").force.mean, at(b, "shared").force.mean);
  EXPECT_EQ(at(a, "passive").path_length, at(b, "passive").path_length);
}

TEST(CaseStudy, ShortRunMatchesItsGoldenDigest) {
  // Every random draw of the case study (task orders, operators, sensor noise, faults) comes from
  // sharc::Rng, whose uniform and normal mappings are sharc's own: another standard library, or a
  // change in one's distributions, cannot change the result, and this digest of summary.json (every
  // number to 17 digits) would catch it. The 2-wide kernels are the ones every CPU runs, and the ideal
  // plant keeps MuJoCo out. An intended change of behaviour changes the digest: update it from the
  // failure message.
  CaseStudyRun run = small_run(false);
  run.controller.intention.simd_width = 2;
  run.config.faults.enabled = true;  // the fault injector's draws too
  const std::string summary = summary_json(run_case_study(run)).dump();
  std::uint64_t digest = 0xcbf29ce484222325ULL;  // FNV-1a
  for (const unsigned char c : summary) digest = (digest ^ c) * 0x100000001b3ULL;
  char hex[32];
  std::snprintf(hex, sizeof hex, "0x%016llx", static_cast<unsigned long long>(digest));
  EXPECT_STREQ(hex, "0xd73925cc16d0cd64") << "summary.json of the short run:\n" << summary;
}

TEST(CaseStudy, SummaryJsonMatchesThePrintedTable) {
  const CaseStudyResult r = run_case_study(small_run(false));
  const std::string table = format_table(r);
  const nlohmann::json j = summary_json(r);
  for (const char* mode : {"shared", "passive"}) {
    const std::string tag = std::string(mode) == "shared" ? "(S)" : "(P)";
    const auto line_start = table.find("Force " + tag);
    ASSERT_NE(line_start, std::string::npos);
    const std::string line = table.substr(line_start, table.find('\n', line_start) - line_start);
    for (const char* key : {"force_min", "force_max", "force_mean", "force_std"})
      EXPECT_NE(line.find(two(j[mode][key].get<double>())), std::string::npos) << key << " in " << line;
  }
  EXPECT_NE(table.find(two(j["shared"]["path_length"].get<double>())), std::string::npos);
  EXPECT_NE(table.find(two(j["passive"]["completion_time"].get<double>())), std::string::npos);
  for (const char* key : {"force_mean", "force_max", "force_std", "path_length", "completion_time", "tasks_completed"}) {
    EXPECT_TRUE(j["shared"].contains(key)) << key;
    EXPECT_TRUE(j["passive"].contains(key)) << key;
  }
  EXPECT_TRUE(j["shared"].contains("target_prediction_accuracy"));
}

TEST(CaseStudyOperator, UsersAreHeldOutFromTheDatasetGenerator) {
  // The dataset generator's users are ids 0-39 (training) and 1000-1009 (test) of population seed 1.
  const UserPopulation population;
  const UserParams case_user = population.draw(1, kCaseStudyFirstUser);
  for (std::uint64_t id : {0ull, 39ull, 1000ull, 1009ull})
    EXPECT_NE(case_user.hand_stiffness, population.draw(1, id).hand_stiffness);
}

TEST(CaseStudy, InjectedFaultsNeverBreakTheEnvelope) {
  CaseStudyRun run = small_run(false);
  run.config.faults.enabled = true;
  run.config.faults.nan_burst_rate = 0.5;  // several of every kind within one trial
  run.config.faults.dropout_rate = 0.2;
  run.config.faults.spike_rate = 0.2;
  run.config.faults.drift_rate = 0.2;
  const CaseStudyResult r = run_case_study(run);
  for (const ModeResult* m : {&at(r, "shared"), &at(r, "passive")}) {
    EXPECT_GT(m->faults.nan_bursts, 0u);
    EXPECT_GT(m->faults.dropouts, 0u);
    EXPECT_GT(m->faults.spikes, 0u);
    EXPECT_EQ(m->limit_violations, 0u);
    EXPECT_EQ(m->nonfinite_outputs, 0u);
    EXPECT_GT(safe_stops(*m), 0u);  // spikes above 140 N and dropouts past the timeout do stop the robot
  }
  const nlohmann::json j = summary_json(r);
  ASSERT_TRUE(j.contains("faults"));
  for (const char* key : {"injected", "limit_violations", "nonfinite_outputs", "safe_stops", "tasks_completed"})
    EXPECT_TRUE(j["faults"].contains(key)) << key;
  EXPECT_EQ(j["faults"]["injected"].get<std::uint64_t>(), at(r, "shared").faults.injected + at(r, "passive").faults.injected);
}

TEST(CaseStudy, ThreadsGiveTheSerialResultBitForBit) {
  CaseStudyRun run = small_run(false);
  run.config.users = 2;
  run.config.trials = 2;
  run.threads = 1;
  const std::string serial = summary_json(run_case_study(run)).dump();
  run.threads = 3;
  EXPECT_EQ(summary_json(run_case_study(run)).dump(), serial);
}

TEST(CaseStudy, EveryModeMeetsTheSamePeople) {
  CaseStudyRun run = small_run(false);
  const nlohmann::json two = summary_json(run_case_study(run));
  run.modes = {"passive", "shared_paper", "shared_belief"};
  const nlohmann::json three = summary_json(run_case_study(run));
  // The passive mode does not depend on which other modes ran; shared is the configured rule (belief).
  EXPECT_EQ(three["passive"], two["passive"]);
  EXPECT_EQ(three["shared_belief"], two["shared"]);
  EXPECT_TRUE(three["shared_paper"].contains("target_prediction_accuracy"));
  EXPECT_FALSE(three["passive"].contains("target_prediction_accuracy"));
  for (const char* key : {"failed_actions", "fight_time", "force_mean_ci95", "tracking_holds"})
    EXPECT_TRUE(three["passive"].contains(key)) << key;
  EXPECT_EQ(three["force_mean_p_modes"][0], "shared_paper");  // the first shared mode against passive
  EXPECT_THROW((void)case_study_mode("sharde"), std::invalid_argument);
}

TEST(CaseStudyReport, FiguresShowAChosenTrialAndTheirScriptsRegenerateThem) {
  if (!io::gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  const auto dir = std::filesystem::temp_directory_path() / ("sharc_figures_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  CaseStudyRun run = small_run(false);
  run.config.trials = 2;
  run.out_dir = dir;
  const CaseStudyResult r = run_case_study(run);
  const FigureTrial ft = choose_figure_trial(dir, run.config);
  EXPECT_EQ(ft.user, 0);
  EXPECT_GE(ft.trial, 0);
  EXPECT_LT(ft.trial, 2);
  EXPECT_GE(ft.classes, 2) << "the decisions show more than one class";
  write_figures(dir, run.config, r);
  for (const char* name : {"force_shared.png", "workspace.png", "modes.png"}) {
    const auto png = dir / name;
    ASSERT_TRUE(std::filesystem::exists(png)) << name;
    EXPECT_FALSE(std::filesystem::exists(dir / (std::string(name) + ".tmp.png"))) << name;
    // The script left beside the figure draws it again, from its own directory.
    std::filesystem::remove(png);
    const std::string cmd = "cd '" + dir.string() + "' && gnuplot '" + name + ".gp' > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << name;
    EXPECT_TRUE(std::filesystem::exists(png)) << name << " not regenerated by its .gp";
    EXPECT_FALSE(std::filesystem::exists(dir / (std::string(name) + ".tmp.png"))) << name;
  }
  std::filesystem::remove_all(dir);
}

TEST(CaseStudy, VariableAdmittanceBaselinesMeetTheSamePeopleAndReportTheirEnergy) {
  CaseStudyRun run = small_run(false);
  run.modes = {"passive", "variable_duchaine", "variable_lecours", "shared"};
  const CaseStudyResult r = run_case_study(run);
  const nlohmann::json j = summary_json(r);
  for (const char* mode : {"passive", "variable_duchaine", "variable_lecours", "shared"}) {
    EXPECT_EQ(at(r, mode).tasks_completed, 6) << mode;
    EXPECT_EQ(at(r, mode).limit_violations, 0u) << mode;
    for (const char* key : {"force_mean", "force_mean_ci95", "force_max", "fatigue_mean", "path_length",
                            "completion_time", "failed_actions", "fight_time", "tank_depletions"})
      EXPECT_TRUE(j[mode].contains(key)) << mode << " " << key;
    for (const char* key : {"total", "per_action", "max"})
      EXPECT_TRUE(j[mode]["energy_injected"].contains(key)) << mode << " " << key;
    EXPECT_EQ(at(r, mode).energy_actions, 6) << mode;
  }
  // The baselines are H-L control off: nothing predicted, and they differ from the constant admittance.
  EXPECT_EQ(at(r, "variable_duchaine").predictions, 0);
  EXPECT_NE(at(r, "variable_duchaine").force.mean, at(r, "passive").force.mean);
  EXPECT_NE(at(r, "variable_lecours").force.mean, at(r, "passive").force.mean);
  // Physics: a passive admittance can give the hand back at most the kinetic energy it holds, here
  // 1/2 * 10 kg * (0.25 m/s)^2 = 0.31 J; over an action the operator does net work on it.
  EXPECT_LT(at(r, "passive").energy_injected_max, 0.32);
  EXPECT_LT(at(r, "passive").energy_injected_total, 0.0);
  EXPECT_LT(at(r, "variable_duchaine").energy_injected_max, 0.32);  // varying D keeps it passive
  // The autonomy does part of the work: the hand supplies less, net, than with the passive robot.
  EXPECT_GT(at(r, "shared").energy_injected_total, at(r, "passive").energy_injected_total);
  // The passive mode does not depend on which other modes ran.
  CaseStudyRun alone = small_run(false);
  alone.modes = {"passive"};
  EXPECT_EQ(summary_json(run_case_study(alone))["passive"], j["passive"]);
  EXPECT_NE(format_table(r).find("variable_lecours"), std::string::npos);
}

TEST(CaseStudy, TheTankOnTheSharedModeIsMeasuredAndCounted) {
  CaseStudyRun run = small_run(false);
  run.modes = {"shared"};
  run.controller.tank.enabled = true;
  // A tank far smaller than the virtual mass's kinetic energy at speed (0.31 J): the autonomy's
  // accelerations alone empty it.
  run.controller.tank.capacity = 0.05;
  run.controller.tank.initial = 0.05;
  run.controller.tank.fade_level = 0.01;
  run.controller.tank.resume_level = 0.02;
  const CaseStudyResult r = run_case_study(run);
  EXPECT_GT(at(r, "shared").counters.tank_depletions, 0u);
  EXPECT_EQ(summary_json(r)["shared"]["tank_depletions"].get<std::uint64_t>(), at(r, "shared").counters.tank_depletions);
  EXPECT_EQ(at(r, "shared").limit_violations, 0u);
}

TEST(CaseStudy, FirstUserGivesEachUserItsOwnTrials) {
  // Users 1 and 2 of a three-user run, run alone as blocks starting at first_user: the same trials.
  CaseStudyRun whole = small_run(false);
  whole.config.users = 3;
  whole.modes = {"shared"};
  const CaseStudyResult all = run_case_study(whole);
  for (int user : {1, 2}) {
    CaseStudyRun one = whole;
    one.config.users = 1;
    one.first_user = user;
    const CaseStudyResult r = run_case_study(one);
    ASSERT_EQ(at(r, "shared").user_force_mean.size(), 1u);
    EXPECT_EQ(at(r, "shared").user_force_mean[0], at(all, "shared").user_force_mean[static_cast<std::size_t>(user)]);
  }
  CaseStudyRun bad = whole;
  bad.first_user = -1;
  EXPECT_THROW((void)run_case_study(bad), std::invalid_argument);
}

TEST(CaseStudyOperator, EveryPopulationHasItsOwnIds) {
  // The case study's first thousand users keep ids 2000-2999; the later ones start above the passive
  // calibration's range (3000 on, at most 100 000 users), so no id is in two populations at any size.
  EXPECT_EQ(case_study_population_id(0), 2000u);
  EXPECT_EQ(case_study_population_id(999), 2999u);
  EXPECT_EQ(case_study_population_id(1000), kCaseStudyLaterUsers);
  EXPECT_GE(case_study_population_id(1000), static_cast<std::uint64_t>(kCaseStudyPassiveFirstUser) + 100'000u);
  EXPECT_EQ(case_study_population_id(kCaseStudyMaxUsers - 1) - case_study_population_id(1000),
            static_cast<std::uint64_t>(kCaseStudyMaxUsers - 1001));
}

TEST(CaseStudy, SummaryJsonHasEveryCounterOfEveryMode) {
  CaseStudyResult r;
  r.modes.resize(2);
  r.modes[0].mode = "shared";
  r.modes[1].mode = "passive";
  r.modes[1].shared = false;
  std::uint64_t k = 1;
  for (ModeResult& m : r.modes)
    Counters::visit_fields(m.counters, [&](const FieldInfo&, std::uint64_t& n) { n = k++; });
  const nlohmann::json j = summary_json(r);
  std::size_t checked = 0;
  for (const ModeResult& m : r.modes) {
    Counters::visit_fields(m.counters, [&](const FieldInfo& f, std::uint64_t n) {
      const std::string name(f.name);
      ASSERT_TRUE(j[m.mode]["counters"].contains(name)) << m.mode << ": " << name;
      EXPECT_EQ(j[m.mode]["counters"][name].get<std::uint64_t>(), n) << m.mode << ": " << name;
      ++checked;
    });
    EXPECT_EQ(j[m.mode]["tank_depletions"].get<std::uint64_t>(), m.counters.tank_depletions);
    EXPECT_EQ(j[m.mode]["safe_stops"].get<std::uint64_t>(), m.counters.protective_stops + m.counters.stale_events);
  }
  EXPECT_EQ(checked, 2 * 14u);
}

TEST(CaseStudy, LearnedTargetsStartEmptyAndAreLearnedOverAUsersTrials) {
  // One user, three trials on the same layout: trial 0 has no candidates (shared mode can predict
  // nothing), and by the end of the session every object and place is a learned candidate near its
  // true position (each is visited once per trial). The passive mode learns too but cannot use them.
  CaseStudyRun run = small_run(false);
  run.config.trials = 3;
  run.targets = CaseStudyTargets::Learned;
  const CaseStudyResult r = run_case_study(run);
  const ModeResult& shared = at(r, "shared");
  EXPECT_EQ(shared.tasks_completed, 18);
  ASSERT_EQ(shared.force_mean_by_trial.size(), 3u);
  EXPECT_TRUE(shared.learned);
  EXPECT_GE(shared.learned_candidates, 6.0);
  // The gripper acts anywhere within goal_tolerance of a target, so that is where the dwells are, give or
  // take what a dwell may creep (dwell_speed x dwell_time).
  const TargetLearningConfig& learning = run.controller.target_learning;
  EXPECT_LE(shared.learned_position_error_p90,
            run.config.goal_tolerance + learning.dwell_speed * learning.dwell_time);
  EXPECT_EQ(shared.false_candidates, 0);
  const nlohmann::json j = summary_json(r);
  EXPECT_EQ(j["shared"]["force_mean_by_trial"].size(), 3u);
  EXPECT_TRUE(j["shared"].contains("learned_position_error_p90"));
  EXPECT_NE(format_table(r).find("learned from the operator's dwells"), std::string::npos);
  // Every object and every place at every action: no learning fields, a force by trial.
  run.targets = CaseStudyTargets::All;
  const CaseStudyResult all = run_case_study(run);
  EXPECT_EQ(at(all, "shared").tasks_completed, 18);
  EXPECT_FALSE(at(all, "shared").learned);
  EXPECT_EQ(at(all, "shared").force_mean_by_trial.size(), 3u);
}
