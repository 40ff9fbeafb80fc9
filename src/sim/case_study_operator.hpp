#pragma once
//! The case study's operator: the simulated human of src/sim/operator.hpp in its goal-directed mode
//! (reach a target, let go, dwell), seen through the case study's GoalOperator interface.

#include "sim/case_study.hpp"
#include "sim/operator.hpp"

namespace sharc::sim {

//! Population ids (UserPopulation::draw) of the simulated users: each population has its own range, so
//! no user belongs to two of them at any size.
//!   [0, 1000)            the dataset generator's training users (`sharc generate`; 0-39 trained the default model)
//!   [1000, 2000)         its held-out test users (1000-1009)
//!   [2000, 3000)         the case study's users 0-999
//!   [3000, 1 000 000)    the passive-mode calibration's users (`sharc generate --passive-stats`, at most 100 000),
//!                        so the case study's figures are not the ones the operator was calibrated on
//!   [1 000 000, ...)     the case study's users from 1000 on
//! The case study's first thousand keep the ids every published figure was measured on.
inline constexpr int kCaseStudyFirstUser = 2000;
inline constexpr int kCaseStudyPassiveFirstUser = 3000;
inline constexpr std::uint64_t kCaseStudyLaterUsers = 1'000'000;
//! Case-study users (first_user + users) beyond this are refused: ids stay far below 2^32.
inline constexpr int kCaseStudyMaxUsers = 100'000'000;

//! The population id of case-study user `user` (0-based, CaseStudyRun::first_user included).
[[nodiscard]] constexpr std::uint64_t case_study_population_id(int user) noexcept {
  return user < 1000 ? static_cast<std::uint64_t>(kCaseStudyFirstUser + user)
                     : kCaseStudyLaterUsers + static_cast<std::uint64_t>(user - 1000);
}
static_assert(case_study_population_id(999) < kCaseStudyPassiveFirstUser);
static_assert(kCaseStudyPassiveFirstUser + 100'000 <= kCaseStudyLaterUsers);

class CaseStudyOperator final : public GoalOperator {
 public:
  //! `dwell` [s]: hands off at the goal; `give_up` [s]: beyond the planned reach duration.
  CaseStudyOperator(const UserParams& params, std::uint64_t seed, double dwell, double give_up)
      : operator_(params, seed), dwell_(dwell), give_up_(give_up) {}

  void set_goal(double t, const Vec3& goal, const Pose&) override {
    operator_.reach(goal, dwell_, t, /*tolerance=*/0.02, give_up_);
  }
  void release(double) override { operator_.release(); }
  Wrench hand_wrench(double t, double, const Pose& pose, const Twist& twist) override {
    return operator_.step(t, RobotState{pose.position, twist.linear});
  }
  [[nodiscard]] bool finished() const override { return operator_.phase() == Operator::Phase::Done; }
  //! The robot's admittance and the arm's response delay as the operator learned them (Operator::set_load).
  void set_load(double damping, double mass, double max_speed, double response_delay = 0.0) {
    operator_.set_load(damping, mass, max_speed, response_delay);
  }
  [[nodiscard]] const Operator& model() const noexcept { return operator_; }

 private:
  Operator operator_;
  double dwell_;
  double give_up_;
};

//! Operator factory for run_case_study(): user `i` is population user case_study_population_id(i); the
//! users have learned the robot of `controller` in passive mode (its admittance's x axis and its
//! speed limit) and, behind an interface, how long its arm takes to follow a command
//! (`response_delay` [s], the interface's delay).
[[nodiscard]] inline OperatorFactory case_study_operators(const CaseStudyConfig& config,
                                                          const ControllerConfig& controller = {},
                                                          std::uint64_t population_seed = 1,
                                                          UserPopulation population = {},
                                                          double response_delay = 0.0) {
  const double damping = controller.admittance.damping.x(), mass = controller.admittance.mass.x();
  const double max_speed = controller.safety.max_velocity;
  return [config, population_seed, population, damping, mass, max_speed, response_delay](
             int user, unsigned seed) -> std::unique_ptr<GoalOperator> {
    const UserParams params = population.draw(population_seed, case_study_population_id(user));
    auto op = std::make_unique<CaseStudyOperator>(params, seed, config.dwell_time, config.action_timeout);
    op->set_load(damping, mass, max_speed, response_delay);
    return op;
  };
}

}  // namespace sharc::sim
