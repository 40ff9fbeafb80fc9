#pragma once
//! Closed-loop simulated recordings with the operator model (sim/operator.hpp):
//! - generate_dataset(): the paper's training protocol (Sec. 4). The robot moves toward waypoints under
//!   the real sharc::Controller (each waypoint given by select_target(), no target prediction) on an
//!   IdealPlant, while each simulated user acts out every class of Table 1. The hand force goes through
//!   the plant's sensor model and the controller's own preprocessing and feature code, and the
//!   features are read from Output, so training sees exactly what the controller computes online.
//! (The passive-mode calibration, simulate_passive_session(), is in sim/passive_session.hpp.)

#include "sim/feature_compare.hpp"
#include "sim/operator.hpp"
#include "sim/plant.hpp"
#include "sharc/controller.hpp"

#include <functional>
#include <optional>
#include <vector>

namespace sharc::sim {

struct DatasetOptions {
  int users = 10;                  //!< number of simulated users
  int first_user = 0;              //!< id of the first user (ids first_user .. first_user + users - 1)
  std::uint64_t seed = 1;          //!< population, waypoints, noise: everything derives from it
  std::size_t samples = 10000;     //!< rows in total, split evenly over users and classes
  double sample_rate = 100.0;      //!< rows per second of contact [Hz] (the authors' loop rate)
  //! Waypoints are drawn inside this box (inside the safety workspace, so pushes have room) [m].
  Vec3 waypoint_min{0.30, -0.50, 0.25};
  Vec3 waypoint_max{0.70, 0.50, 0.70};
  double min_path_length = 0.50;   //!< length of a planned segment [m]
  double max_path_length = 0.90;
  //! An episode ends (the operator lets go) when the robot's closest point on the segment passes this
  //! fraction of it, the target is reached, or episode_timeout passes.
  double end_progress = 0.9;
  //! Each user's session runs the robot's autonomous motion at a speed drawn uniformly from this range
  //! (motion.max_velocity) [m/s]: the lab's recording speed is not known, and its recordings' 4 s
  //! segments and small resting drag point to a slower robot than the default 0.25 m/s.
  double min_robot_speed = 0.08;
  double max_robot_speed = 0.25;
  double episode_timeout = 5.0;    //!< [s]
  //! Without a classifier in the loop the robot heads for its waypoint whatever the operator does, as
  //! the authors' recording setup did (their planner has no yielding; reference.md 3): sharc's guidance
  //! yielding (shared.yield_onset/yield_full) is then off unless this is true. With a classifier in the
  //! loop the controller is sharc's, yielding included.
  bool open_loop_guidance_yields = false;
  UserPopulation population{};
  SensorModel sensor{};
  //! The distance written to each row: the controller's own (the distance of X_c from the segment,
  //! continuous), or the one the lab's recorder wrote (lab_distance(), for like-for-like comparisons
  //! with the lab's recordings; docs/LEARNING.md).
  enum class Distance : std::uint8_t { Controller, Lab };
  Distance distance = Distance::Controller;
  //! Lab distance: the first point spacing, the lab's `check_sspace` [m].
  double lab_point_spacing = 0.005;
  //! Lab distance: the start point P0 is the measured position this long after the segment starts,
  //! uniform in [0, lab_start_delay] [s] (the lab's waypoint loop runs at 10 Hz).
  double lab_start_delay = 0.1;
};

//! The distance the lab's recorder wrote (`/iiwa/dist_from_traj` of the paper authors' ROS code): from
//! the measured end effector `x` [m] to the nearest of the points P0 + s k (k + 1) / 2 u, k = 0, 1, ...,
//! that lie no farther from P0 than the waypoint, u the unit direction from P0 to `waypoint` and s =
//! `spacing` [m]: points spaced ever more widely along the path, not the path itself. |x - P0| when the
//! waypoint is at P0.
[[nodiscard]] double lab_distance(const Vec3& p0, const Vec3& waypoint, double spacing, const Vec3& x);

//! One recorded row: the features the controller computed at that cycle.
struct DatasetRow {
  Features features{};
  Intention label = Intention::Accompany;
  int user = 0;
  double t = 0.0;  //!< time in that user's session [s]
  // What the rich inputs read (learn::Dataset::motion), base frame:
  Vec3 force_base{Vec3::Zero()};        //!< the operator force the controller acted on [N]
  Vec3 velocity_command{Vec3::Zero()};  //!< x_c' the controller had when it classified the row [m/s]
  Vec3 path_direction{Vec3::Zero()};    //!< the executed path, start -> goal [m]
};

//! Called with (rows done, rows in total) as the generation progresses.
using ProgressFn = std::function<void(std::size_t, std::size_t)>;

//! Generates the dataset. `config` is the controller's configuration (its targets.predict is turned
//! off and its candidates replaced); with `model` the classifier runs in the loop, so the robot reacts to
//! the operator as it would online (Algorithm 1), otherwise it always heads for the waypoint.
//! Throws std::invalid_argument for options out of range.
[[nodiscard]] std::vector<DatasetRow> generate_dataset(const ControllerConfig& config,
                                                       const std::optional<MlpModel>& model,
                                                       const DatasetOptions& options,
                                                       const ProgressFn& progress = {});

//! One step of a guided recording's protocol (io/protocol.hpp) as the simulated operator acts it.
struct ProtocolStepPlan {
  Intention intention = Intention::Accompany;
  int target = 0;         //!< index into the configuration's targets.candidates
  double duration = 0.0;  //!< [s]; the step ends early when the robot reaches the target
  std::optional<Intention> change_to;  //!< the operator's own change of intention part way
  double change_after = 0.0;           //!< [s] into the step
};

//! Guided recordings of simulated users (docs/ROS.md, "Record your operators"): for every user of
//! `options` (population, seed, users, first_user, sample_rate, sensor), the protocol's steps in order
//! toward the configuration's candidates, the hand staying on from step to step, the operator changing
//! intention where a step says so. The rows are labelled with the class the operator acts at the time
//! (its own changes, no splice) and kept as a recording's rows are read for training: every row while
//! touching and Ok, but the zero-force rows of every class but accompany. `max_velocity` > 0 sets
//! motion.max_velocity (the protocol's). Throws std::invalid_argument for a target out of range.
[[nodiscard]] std::vector<DatasetRow> generate_protocol_sessions(const ControllerConfig& config,
                                                                 const std::optional<MlpModel>& model,
                                                                 const std::vector<ProtocolStepPlan>& steps,
                                                                 double max_velocity, const DatasetOptions& options,
                                                                 const ProgressFn& progress = {});

//! Statistics of a force-norm signal [N].
struct ForceStats {
  std::size_t samples = 0;
  double mean = 0.0;
  double std = 0.0;           //!< population standard deviation
  double max = 0.0;
  double nonzero_mean = 0.0;  //!< mean over samples > 0
  double zero_fraction = 0.0; //!< fraction of samples exactly 0
  std::array<double, kReportQuantiles.size()> quantiles{};  //!< at kReportQuantiles [N]
};
[[nodiscard]] ForceStats force_stats(const std::vector<double>& force_norm);

}  // namespace sharc::sim
