#pragma once
//! The simulated operator of the case study: a hand on the handle that reaches for a goal.
//!
//! The hand is an impedance (stiffness K_h, damping D_h) around the operator's intended motion, a
//! minimum-jerk trajectory from where the action starts to the goal, started after a reaction delay and
//! acting on delayed perception of the handle. On top: physiological tremor and force noise, and a
//! saturation at the user's maximum force. The one modelling assumption beyond a passive hand is
//! *cooperation*: when the robot carries the hand along the intended path faster than planned, a
//! trained operator lets it (the plan's phase and speed follow the robot, weighted by `cooperation`)
//! instead of holding it back. Sideways, or backwards, the hand keeps to its own plan, so a robot that
//! heads for the wrong target is resisted.

#include "sim/case_study.hpp"

#include <deque>
#include <random>

namespace sharc::sim {

struct ReachingUser {
  double hand_stiffness = 400.0;  //!< K_h [N/m]
  double hand_damping = 40.0;     //!< D_h [N s/m]
  double mean_speed = 0.09;       //!< average speed of the intended reach [m/s]
  double reaction_time = 0.2;     //!< delay of perception and of the start of a reach [s]
  double tremor_amplitude = 0.4;  //!< [N]
  double tremor_frequency = 9.0;  //!< [Hz]
  double force_noise = 0.5;       //!< std of the low-pass (2 Hz) force noise [N]
  double max_force = 90.0;        //!< the hand saturates here [N]
  double cooperation = 0.9;       //!< 0: never lets the robot lead; 1: always goes with it
};

//! User `index` of a population drawn with `population_seed` (parameters spread log-uniformly around
//! the defaults). Different seeds give disjoint groups, e.g. training users vs case-study users.
[[nodiscard]] ReachingUser sample_reaching_user(int index, unsigned population_seed);

class ReachingOperator final : public GoalOperator {
 public:
  ReachingOperator(const ReachingUser& user, unsigned seed);

  void set_goal(double t, const Vec3& goal, const Pose& pose) override;
  void release(double t) override;
  Wrench hand_wrench(double t, double dt, const Pose& pose, const Twist& twist) override;

  [[nodiscard]] const ReachingUser& user() const noexcept { return user_; }

 private:
  ReachingUser user_;
  std::mt19937 rng_;
  bool engaged_ = false;
  Vec3 start_{Vec3::Zero()};
  Vec3 goal_{Vec3::Zero()};
  double t_start_ = 0.0;
  double duration_ = 1.0;
  double phase_ = 0.0;       //!< progress of the intended motion, 0..1
  Vec3 noise_{Vec3::Zero()}; //!< low-pass force noise state [N]
  double tremor_phase_ = 0.0;
  std::deque<std::pair<Vec3, Vec3>> perceived_;  //!< delayed (position, velocity) of the handle
};

}  // namespace sharc::sim
