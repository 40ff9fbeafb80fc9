#pragma once
//! The passive-mode calibration (`sharc generate --passive-stats`): the case study's pick and place in
//! passive mode (H-L control off, pure admittance: the paper's baseline P) by simulated users, and the
//! statistics it is compared by with the lab's real passive session (passive_force.csv,
//! passive_pose.csv): the operator force, and the motion cut into moves.
//!
//! Cutting a session into moves (motion_stats()): the speed is the displacement over +-speed_window
//! divided by its time (it smooths the pose stream's sample jitter); the robot moves while that speed
//! exceeds moving_speed. A stop of at least min_stop separates two moves, a shorter one is a hesitation
//! within a move; a move must cover min_move between its ends (shorter ones are adjustments, not
//! counted). The task period runs from the first move's start to the last move's end; the dwell
//! fraction is the share of it spent below moving_speed.

#include "sim/case_study.hpp"
#include "sim/case_study_operator.hpp"
#include "sim/dataset.hpp"

#include <array>
#include <limits>
#include <vector>

namespace sharc::sim {

struct MotionSegmentation {
  double moving_speed = 0.02;  //!< [m/s]
  double min_stop = 0.25;      //!< [s]
  double min_move = 0.05;      //!< [m]
  double speed_window = 0.05;  //!< half-width of the speed's difference quotient [s]
};

//! Moves at least this long (between their ends) count as long for the rise statistics [m].
inline constexpr double kLongMove = 0.5;

//! Speed quantiles reported, in this order.
inline constexpr std::array<double, 5> kSpeedQuantiles{0.10, 0.25, 0.50, 0.75, 0.90};

struct MotionStats {
  int moves = 0;
  double task_time = 0.0;         //!< summed over sessions [s]
  double path_length = 0.0;       //!< within the moves [m]
  double dwell_fraction = 0.0;    //!< of the task time below moving_speed
  std::vector<double> path_ratios;  //!< per move: path length / distance between its ends
  double path_ratio_median = 0.0, path_ratio_mean = 0.0;
  std::array<double, kSpeedQuantiles.size()> speed_quantiles{};  //!< over the task time [m/s]
  double speed_mean = 0.0;        //!< over the task time [m/s]
  double move_duration_median = 0.0;  //!< [s]
  double submovements_per_move = 0.0; //!< speed peaks per move (speed smoothed over 0.2 s, >= 20 % of the move's peak, separated by a dip of >= 10 % of it)
  int hesitations = 0;            //!< stops shorter than min_stop within moves
  //! Per move, how far it rises above the higher of its ends (a lift over the table), median over the
  //! moves at least kLongMove long and over the shorter ones [m]; NaN without such a move.
  double rise_long_median = std::numeric_limits<double>::quiet_NaN();
  double rise_short_median = std::numeric_limits<double>::quiet_NaN();
  double dwell_per_stop = 0.0;    //!< time below moving_speed in the task period per stop between moves [s]; NaN without a stop
  std::vector<double> move_lengths;      //!< per move: distance between its ends [m]
  std::vector<double> move_peak_speeds;  //!< per move: largest speed smoothed over 0.2 s [m/s]
  //! Least-squares fit log(peak speed) = log(v_ref) + k log(length / kReachReferenceLength) over the
  //! moves: k, and v_ref [m/s] (the amplitude scaling of human reaching). NaN without two distinct
  //! move lengths.
  double speed_amplitude_exponent = std::numeric_limits<double>::quiet_NaN();
  double peak_speed_at_reference = std::numeric_limits<double>::quiet_NaN();
};

//! Statistics of one or more sessions of positions [m] sampled every `dt` [s].
[[nodiscard]] MotionStats motion_stats(const std::vector<std::vector<Vec3>>& sessions, double dt,
                                       const MotionSegmentation& segmentation = {});

//! The samples of `force_norm` from the first to the last one above `threshold` [N]: the session
//! without the idle time before the operator first pushes and after the last release.
[[nodiscard]] std::vector<double> task_window(const std::vector<double>& force_norm, double threshold = 1.0);

struct PassiveSessionOptions {
  int users = 10;
  int first_user = kCaseStudyPassiveFirstUser;  //!< see case_study_operator.hpp
  int trials = 1;               //!< trials per user
  unsigned seed = 1;            //!< task orders and noise (the case study's seed)
  std::uint64_t population_seed = 1;
  double sample_rate = 100.0;   //!< of the recorded signals [Hz]
  bool mujoco = true;           //!< the simulated iiwa (as the case study), or the ideal plant
  UserPopulation population{};
};

struct PassiveSession {
  ForceStats force;             //!< of the controller's preprocessed operator force, task windows
  MotionStats motion;
  double duration = 0.0;        //!< simulated task time, all trials [s]
  std::vector<double> force_norm;            //!< the sampled force, task windows concatenated [N]
  std::vector<std::vector<Vec3>> positions;  //!< per trial, sampled at sample_rate [m]
};

//! Runs the case study (`case_study` configuration, with `controller` as the controller's) in passive
//! mode only, for users first_user.. of the population, and collects its statistics.
[[nodiscard]] PassiveSession simulate_passive_session(const ControllerConfig& controller,
                                                      const CaseStudyConfig& case_study,
                                                      const PassiveSessionOptions& options);

}  // namespace sharc::sim
