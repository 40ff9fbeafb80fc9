#pragma once
//! The paper's case study (Sec. 7): grasp three objects one at a time and place each at a location,
//! six actions, with the simulated operator choosing freely which object and which place. Run in the
//! shared mode (the paper's system, S) and the passive mode (H-L control disabled: pure admittance,
//! P), by several held-out simulated users, several trials each.

#include "sim/plant.hpp"
#include "sharc/controller.hpp"

#include <nlohmann/json.hpp>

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
};

//! Builds the operator of user `user` (held-out population) for one trial.
using OperatorFactory = std::function<std::unique_ptr<GoalOperator>(int user, unsigned seed)>;
//! Builds a fresh plant for one trial.
using PlantFactory = std::function<std::unique_ptr<Plant>(unsigned seed)>;

//! Sensor faults injected between the simulated sensor and the controller (`sharc case-study --faults`).
//! Events arrive as Poisson processes; rates are per second of simulated time.
struct FaultConfig {
  bool enabled = false;
  double dropout_rate = 0.05;      //!< the wrench stream stops (the last sample ages) [1/s]
  double dropout_duration = 0.3;   //!< [s], longer than safety.stale_timeout
  double nan_burst_rate = 0.1;     //!< NaN readings [1/s]
  int nan_burst_samples = 20;      //!< consecutive NaN samples per burst
  double spike_rate = 0.03;        //!< force spikes (a knock on the sensor) [1/s]
  double spike_force = 180.0;      //!< above the 140 N overload limit [N]
  double spike_duration = 0.005;   //!< [s]
  double drift_rate = 0.05;        //!< bias drift episodes [1/s]
  double drift_speed = 1.0;        //!< of the force bias during an episode [N/s]
  double drift_duration = 2.0;     //!< [s]
};

//! Counts of what a fault-injected run saw.
struct FaultCounts {
  std::uint64_t injected = 0;  //!< fault events started
  std::uint64_t dropouts = 0, nan_bursts = 0, spikes = 0, drifts = 0;
};

struct CaseStudyConfig {
  std::vector<Vec3> objects{{0.45, 0.40, 0.25}, {0.62, 0.28, 0.25}, {0.70, 0.05, 0.25}};  //!< pick [m]
  std::vector<Vec3> places{{0.45, -0.40, 0.25}, {0.62, -0.28, 0.25}, {0.70, -0.05, 0.25}}; //!< place [m]
  Vec3 start{0.50, 0.0, 0.45};  //!< end-effector start, base frame [m]
  double goal_tolerance = 0.025;  //!< the gripper can act within this distance of a target [m]
  double dwell_time = 0.5;        //!< the operator holds still this long before the gripper acts [s]
  double pause_time = 0.4;        //!< hands off between actions [s]
  double action_timeout = 40.0;   //!< an action not completed by then fails [s]
  int users = 3;                  //!< held-out simulated users
  int trials = 2;                 //!< trials per user and mode
  unsigned seed = 1;              //!< task orders and noise
  int log_decimation = 10;        //!< per-step logs keep every n-th 1 kHz step
  double fatigue_time_constant = 1.0;  //!< of the fatigue proxy [s]
  //! An operator whose robot stays in a safety hold this long lets go, then starts the reach again [s].
  double hold_release_time = 0.4;
  FaultConfig faults{};

  void validate() const;
};

//! Reads the `case_study` section (all keys optional). Throws io::InputError at the offending key.
[[nodiscard]] CaseStudyConfig case_study_config(const io::ConfigDocument& doc);

//! Summary statistics of one signal.
struct Stats {
  double min = 0.0, max = 0.0, mean = 0.0, std = 0.0;
  std::size_t count = 0;
};

//! Results of one mode over all users and trials.
struct ModeResult {
  std::string mode;            //!< "shared" or "passive"
  Stats force;                 //!< operator hand force norm [N], every step of every trial
  Stats fatigue;               //!< fatigue proxy: |F| low-passed with fatigue_time_constant [N]
  double path_length = 0.0;    //!< end-effector path per trial, mean [m]
  double completion_time = 0.0;  //!< time to finish the six actions, mean over trials [s]
  int tasks_completed = 0;     //!< actions completed, total over trials
  int tasks_attempted = 0;
  int trials = 0;
  // Target prediction (shared mode): the first target selected during an action vs the operator's goal.
  int predictions = 0;          //!< actions with at least two candidates
  int predictions_correct = 0;
  double prediction_latency = 0.0;  //!< mean time from the operator's first push to a correct selection [s]
  std::uint64_t limit_violations = 0;   //!< commanded speed/acceleration/workspace beyond the limits
  std::uint64_t nonfinite_outputs = 0;
  std::uint64_t safe_stops = 0;         //!< protective stops + stale holds
  FaultCounts faults{};
};

struct CaseStudyResult {
  ModeResult shared;
  ModeResult passive;
};

struct CaseStudyRun {
  ControllerConfig controller;
  std::optional<MlpModel> model;
  CaseStudyConfig config;
  PlantFactory plant;
  OperatorFactory make_operator;
  std::filesystem::path out_dir;  //!< per-step logs; empty: none
  std::function<void(int done, int total)> progress;  //!< optional
};

//! Runs every user and trial in both modes. Deterministic for a given configuration.
[[nodiscard]] CaseStudyResult run_case_study(const CaseStudyRun& run);

//! Table 3 as text (min, max, mean, std of force and fatigue for S and P) plus path, time, prediction.
[[nodiscard]] std::string format_table(const CaseStudyResult& r);
//! The summary.json object: `shared` and `passive` with force_mean, force_max, force_std, path_length,
//! completion_time, tasks_completed (and more); `shared` also target_prediction_accuracy.
[[nodiscard]] nlohmann::json summary_json(const CaseStudyResult& r);

}  // namespace sharc::sim
