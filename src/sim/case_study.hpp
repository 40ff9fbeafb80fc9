#pragma once
//! The paper's case study (Sec. 7): grasp three objects one at a time and place each at a location,
//! six actions, with the simulated operator choosing freely which object and which place. Run in the
//! shared mode (the paper's system, S) and the passive mode (H-L control disabled: pure admittance,
//! P), by several held-out simulated users, several trials each.

#include "sim/interface.hpp"
#include "sim/plant.hpp"
#include "sharc/controller.hpp"
#include "sharc/mode_changes.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <string_view>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sharc::io {
struct ConfigDocument;
}

namespace sharc::sim {

//! The simulated operator as the case study sees it: told a goal, it guides the handle there.
class GoalOperator {
 public:
  virtual ~GoalOperator() = default;
  //! Starts reaching for `goal` from the current `pose` at time `t` [s].
  virtual void set_goal(double t, const Vec3& goal, const Pose& pose) = 0;
  //! Lets go of the handle until the next set_goal().
  virtual void release(double t) = 0;
  //! The hand's wrench on the handle, base frame, at the tool point.
  virtual Wrench hand_wrench(double t, double dt, const Pose& pose, const Twist& twist) = 0;
  //! True once the operator believes the goal reached: it let go and its dwell is over.
  [[nodiscard]] virtual bool finished() const { return false; }
};

//! Builds the operator of user `user` (held-out population) for one trial.
using OperatorFactory = std::function<std::unique_ptr<GoalOperator>(int user, unsigned seed)>;
//! Builds a fresh plant for one trial.
using PlantFactory = std::function<std::unique_ptr<Plant>(unsigned seed)>;
//! The simulated robot of every front end: the MuJoCo iiwa (`mujoco`) or the ideal plant (robot =
//! command), each with the F/T sensor model seeded by the trial's seed.
[[nodiscard]] PlantFactory plant_factory(bool mujoco);
//! The same behind `interface` (sim/interface.hpp), whose delay counts steps of `period` [s].
[[nodiscard]] PlantFactory plant_factory(bool mujoco, const InterfaceConfig& interface, double period);

//! Sensor faults injected between the simulated sensor and the controller (`sharc case-study --faults`).
//! Events arrive as Poisson processes; rates are per second of simulated time.
// name, type, default, unit, bounds, description
#define SHARC_FAULT_PARAMETERS(P)                                                                            \
  P(enabled, bool, false, "", finite(), "inject sensor faults (also --faults)")                             \
  P(dropout_rate, double, 0.05, "1/s", at_least(0.0), "the wrench stream stops and the last sample ages")  \
  P(dropout_duration, double, 0.3, "s", at_least(0.0), "of a dropout (longer than safety.stale_timeout)")  \
  P(nan_burst_rate, double, 0.1, "1/s", at_least(0.0), "bursts of NaN readings")                           \
  P(nan_burst_samples, int, 20, "", in(0.0, 1e6), "consecutive NaN samples per burst")                     \
  P(spike_rate, double, 0.03, "1/s", at_least(0.0), "force spikes (a knock on the sensor)")                \
  P(spike_force, double, 180.0, "N", at_least(0.0), "of a spike (above the 140 N overload limit)")          \
  P(spike_duration, double, 0.005, "s", at_least(0.0), "of a spike")                                        \
  P(drift_rate, double, 0.05, "1/s", at_least(0.0), "bias drift episodes")                                 \
  P(drift_speed, double, 1.0, "N/s", at_least(0.0), "of the force bias during an episode")                 \
  P(drift_duration, double, 2.0, "s", at_least(0.0), "of an episode")

struct FaultConfig {
  SHARC_PARAMETERS(SHARC_FAULT_PARAMETERS)
};

//! Counts of what a fault-injected run saw.
struct FaultCounts {
  std::uint64_t injected = 0;  //!< fault events started
  std::uint64_t dropouts = 0, nan_bursts = 0, spikes = 0, drifts = 0;
};

// name, type, default, unit, bounds, description
#define SHARC_CASE_STUDY_PARAMETERS(P)                                                                       \
  P(objects, Points, (Points{Vec3(0.45, 0.40, 0.25), Vec3(0.62, 0.28, 0.25), Vec3(0.70, 0.05, 0.25)}), "m", \
    in(-10.0, 10.0), "positions of the objects to pick (1 to 8)")                                           \
  P(places, Points, (Points{Vec3(0.45, -0.40, 0.25), Vec3(0.62, -0.28, 0.25), Vec3(0.70, -0.05, 0.25)}), "m", \
    in(-10.0, 10.0), "positions to place them (at least as many as objects, at most 8)")                    \
  P(start, Vec3, (Vec3(0.50, 0.0, 0.45)), "m", in(-10.0, 10.0), "end-effector start, base frame")          \
  P(goal_tolerance, double, 0.025, "m", between(0.0, 0.2), "the gripper can act within this distance of a target") \
  P(dwell_time, double, 0.25, "s", from_below(0.0, 10.0),                                                    \
    "the robot holds still this long at a target while the gripper acts (with pause_time and the operator's " \
    "reaction time: the real passive session's stops)")                                                     \
  P(pause_time, double, 0.2, "s", from_below(0.0, 10.0), "hands off between actions")                     \
  P(action_timeout, double, 40.0, "s", above_to(1.0, 600.0), "an action not completed by then fails")       \
  P(users, int, 3, "", in(1.0, 100.0), "held-out simulated users")                                         \
  P(trials, int, 2, "", in(1.0, 100.0), "trials per user and mode")                                        \
  P(seed, unsigned, 1u, "", finite(), "seed of the task orders and the noise")                             \
  P(log_decimation, int, 10, "", in(1.0, 1e6), "per-step logs keep every n-th control step")               \
  P(fatigue_time_constant, double, 1.0, "s", above(0.0), "of the fatigue proxy, |F| low-passed")           \
  P(hold_release_time, double, 0.4, "s", above(0.0),                                                         \
    "an operator whose robot stays in a safety hold this long lets go, then starts the reach again")

struct CaseStudyConfig {
  SHARC_PARAMETERS(SHARC_CASE_STUDY_PARAMETERS)
  FaultConfig faults{};

  template <class Self, class Visitor>
  static void visit_sections(Self& self, Visitor&& visitor) {
    visitor.section(SectionInfo{"faults", "sensor faults injected between the simulated sensor and the controller"},
                    self.faults);
  }

  //! Throws ConfigError naming the first bad field.
  void validate() const;
};

//! The section's name and description in the configuration document.
inline constexpr SectionInfo kCaseStudySection{"case_study", "the simulated case study of Sec. 7 (sharc case-study)"};

//! Reads the `case_study` section (all keys optional). Throws io::InputError at the offending key.
[[nodiscard]] CaseStudyConfig case_study_config(const io::ConfigDocument& doc);

//! Summary statistics of one signal.
struct Stats {
  double min = 0.0, max = 0.0, mean = 0.0, std = 0.0;
  std::size_t count = 0;
};

//! One strategy the case study runs: a column of its comparison. The same users, goals and noise for
//! every mode; only the controller differs.
struct CaseStudyMode {
  std::string name;  //!< as in summary.json and the log file names
  bool shared = true;  //!< H-L control on (false: pure admittance)
  std::optional<PredictionRule> prediction;  //!< overrides targets.prediction; none: the configuration's
  std::string description;
  std::optional<AdmittanceLaw> law;  //!< overrides admittance.law; none: the configuration's
};

//! The modes `--modes` accepts: passive (constant admittance), variable_duchaine and variable_lecours
//! (the variable-admittance baselines, H-L control off), shared (the configuration's prediction rule),
//! shared_paper (Sec. 6's rule), shared_belief (the target belief).
[[nodiscard]] const std::vector<CaseStudyMode>& case_study_modes();
//! The mode called `name`; throws std::invalid_argument listing the known names otherwise.
[[nodiscard]] const CaseStudyMode& case_study_mode(std::string_view name);

//! The candidate targets each action offers the controller (`sharc case-study --targets`).
enum class CaseStudyTargets : std::uint8_t {
  Given,    //!< task-aware: the objects still to pick, or the places still free (the default)
  All,      //!< every object position and every place, at every action: what a learned set can know
  Learned,  //!< none typed: targets.source learned; each user starts empty, the layout repeats over its trials
};
[[nodiscard]] std::string_view to_string(CaseStudyTargets t) noexcept;
//! False for a name that is not given, all or learned.
[[nodiscard]] bool case_study_targets_from_string(std::string_view name, CaseStudyTargets& out) noexcept;

//! Results of one mode over all users and trials.
struct ModeResult {
  std::string mode;            //!< CaseStudyMode::name
  bool shared = true;
  Stats force;                 //!< operator hand force norm [N], every step of every trial
  Stats fatigue;               //!< fatigue proxy: |F| low-passed with fatigue_time_constant [N]
  std::vector<double> user_force_mean;  //!< per user: mean |F| over all steps of its trials [N]
  std::array<double, 2> force_mean_ci95{};  //!< 95 % t interval of the mean over user_force_mean [N]
  double path_length = 0.0;    //!< end-effector path per trial, mean [m]
  double completion_time = 0.0;  //!< time to finish the six actions, mean over trials [s]
  int tasks_completed = 0;     //!< actions completed, total over trials
  int tasks_attempted = 0;
  int failed_actions = 0;      //!< actions started but not completed before case_study.action_timeout
  int trials = 0;
  //! [s] summed over the run: the hand pushes more than kFightForce while the controller assists
  //! (active or guiding): the time spent fighting the robot.
  double fight_time = 0.0;
  //! [s] summed over the run: the controller assists (active or guiding), the robot streaming a motion.
  double assisted_time = 0.0;
  //! Shares of the assisted time and of all measured time with the hand force below kLightForce.
  double assisted_light_share = 0.0;
  double light_share = 0.0;
  // Target prediction (shared modes): the first target selected during an action vs the operator's goal.
  int predictions = 0;          //!< actions with at least two candidates
  int predictions_correct = 0;
  double prediction_latency = 0.0;  //!< mean time from the operator's first push to a correct selection [s]
  std::uint64_t limit_violations = 0;   //!< commanded speed/acceleration/workspace beyond the limits
  std::uint64_t nonfinite_outputs = 0;
  //! Energy the robot put into the operator's hand during each action: -integral of F_hand . v dt at the
  //! real port (the simulated hand's force, the plant's velocity), net over the action [J].
  double energy_injected_total = 0.0;   //!< summed over all actions
  double energy_injected_max = 0.0;     //!< of the action with the most (-inf: no action)
  int energy_actions = 0;               //!< actions measured
  Counters counters{};                  //!< the controller's, summed over the trials
  FaultCounts faults{};
  // With --targets all or learned (reported then only).
  std::vector<double> force_mean_by_trial;  //!< mean |F| over every user's trial k, by k [N]
  bool learned = false;                     //!< --targets learned: the fields below are measured
  //! At the end of each user's session: the mean count of learned candidates, the 90th percentile over
  //! users of the largest horizontal distance from a true target (object or place) to its nearest learned
  //! candidate [m], and the candidates farther than 5 cm (horizontally) from every true target and from
  //! the start, summed over users.
  double learned_candidates = 0.0;
  double learned_position_error_p90 = 0.0;
  int false_candidates = 0;
  ModeChangeCounter mode_changes;       //!< changes of Output::mode during the tasks, per cause
  double task_time = 0.0;               //!< the tasks' time, summed over trials [s]
};

//! Protective stops and stale holds, summed over the trials.
[[nodiscard]] inline std::uint64_t safe_stops(const ModeResult& m) noexcept {
  return m.counters.protective_stops + m.counters.stale_events;
}

//! Mode changes per minute of task time: of `cause`, or of all causes.
[[nodiscard]] double mode_changes_per_minute(const ModeResult& m, ModeChangeCause cause);
[[nodiscard]] double mode_changes_per_minute(const ModeResult& m);

//! The force above which an assisting controller counts as fought (fight_time) [N].
inline constexpr double kFightForce = 20.0;
//! The force below which the hand counts as off or resting lightly (assisted_light_share, light_share) [N].
inline constexpr double kLightForce = 1.0;

struct CaseStudyResult {
  std::vector<ModeResult> modes;  //!< in the order asked for
  CaseStudyTargets targets = CaseStudyTargets::Given;
  //! The mode called `name`, or nullptr.
  [[nodiscard]] const ModeResult* find(std::string_view name) const noexcept;
};

//! One 1 kHz step of a trial, for a caller that wants the raw signals (the passive-session calibration).
struct StepTrace {
  bool shared = true;
  int user = 0, trial = 0;
  double t = 0.0;                       //!< time in the trial [s]
  Vec3 position{Vec3::Zero()};          //!< measured end-effector position [m]
  Vec3 hand_force{Vec3::Zero()};        //!< the operator's force on the handle [N]
  Vec3 force_processed{Vec3::Zero()};   //!< the controller's preprocessed operator force F_t [N]
  bool task = false;                    //!< between the first action's cue and the last action's end
};

struct CaseStudyRun {
  ControllerConfig controller;
  std::optional<MlpModel> model;
  CaseStudyConfig config;
  PlantFactory plant;
  InterfaceConfig interface{};  //!< what `plant` puts between the command and the measured pose (for the record)
  OperatorFactory make_operator;
  std::vector<std::string> modes{"shared", "passive"};  //!< names from case_study_modes()
  //! The first user's index: the run's users are first_user .. first_user + users - 1, each with the
  //! seed and operator it has in any run, so a population split into blocks gives the same trials.
  int first_user = 0;
  CaseStudyTargets targets = CaseStudyTargets::Given;
  //! Worker threads over the trials; 0: one per core. The result does not depend on it: every trial
  //! is computed alone and the trials are merged in a fixed order.
  int threads = 0;
  std::filesystem::path out_dir;  //!< per-step logs; empty: none
  //! Optional; called from the worker threads, one call at a time.
  std::function<void(int done, int total)> progress;
  //! Optional, called every step of every trial. With a trace the trials run on one thread, in order
  //! (mode, user, trial), so the callback needs no locking and sees each trial's steps in sequence.
  std::function<void(const StepTrace&)> trace;
};

//! Runs every user and trial in every mode. Deterministic for a given configuration.
[[nodiscard]] CaseStudyResult run_case_study(const CaseStudyRun& run);

//! Table 3 as text (min, max, mean, std of force and fatigue, shared against passive) and the
//! comparison of every mode (force with its CI, path, time, failures, fight time, prediction).
[[nodiscard]] std::string format_table(const CaseStudyResult& r);
//! The summary.json object: one object per mode (force_mean, force_mean_ci95, force_max, path_length,
//! completion_time, tasks_completed, failed_actions, fight_time, energy_injected {total, per_action,
//! max}, tank_depletions, ...; shared modes also target_prediction_accuracy), and at the top level
//! force_mean_p: the paired Wilcoxon signed-rank test over users of the first shared mode against passive.
[[nodiscard]] nlohmann::json summary_json(const CaseStudyResult& r);

}  // namespace sharc::sim
