#include "sim/reaching_operator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sharc::sim {

ReachingUser sample_reaching_user(int index, unsigned population_seed) {
  std::mt19937 rng(population_seed * 2654435761u + static_cast<unsigned>(index) * 40503u + 17u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto spread = [&](double nominal, double factor) { return nominal * std::pow(factor, u(rng)); };
  ReachingUser p;
  p.hand_stiffness = spread(400.0, 1.5);
  p.hand_damping = spread(40.0, 1.5);
  p.mean_speed = spread(0.09, 1.35);
  p.reaction_time = spread(0.2, 1.4);
  p.tremor_amplitude = spread(0.4, 1.5);
  p.tremor_frequency = spread(9.0, 1.2);
  p.force_noise = spread(0.5, 1.5);
  p.max_force = spread(90.0, 1.2);
  p.cooperation = std::clamp(0.85 + 0.15 * u(rng), 0.0, 1.0);
  return p;
}

ReachingOperator::ReachingOperator(const ReachingUser& user, unsigned seed) : user_(user), rng_(seed) {}

void ReachingOperator::set_goal(double t, const Vec3& goal, const Pose& pose) {
  engaged_ = true;
  start_ = pose.position;
  goal_ = goal;
  t_start_ = t + user_.reaction_time;
  duration_ = std::max(0.5, (goal - start_).norm() / user_.mean_speed);
  phase_ = 0.0;
}

void ReachingOperator::release(double) { engaged_ = false; }

namespace {
// Minimum-jerk position profile and its derivative w.r.t. the phase s in [0, 1].
double min_jerk(double s) { return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s); }
double min_jerk_rate(double s) { return 30.0 * s * s * (1.0 - s) * (1.0 - s); }
}  // namespace

Wrench ReachingOperator::hand_wrench(double t, double dt, const Pose& pose, const Twist& twist) {
  // Perception lags by the reaction time.
  perceived_.emplace_back(pose.position, twist.linear);
  const auto lag = static_cast<std::size_t>(std::max(1.0, user_.reaction_time / dt));
  while (perceived_.size() > lag) perceived_.pop_front();
  const Vec3 x = perceived_.front().first;
  const Vec3 v = perceived_.front().second;

  if (!engaged_) return Wrench{};

  const Vec3 path = goal_ - start_;
  const double length = path.norm();
  const Vec3 dir = length > 1e-9 ? Vec3(path / length) : Vec3::Zero();
  // The plan advances with time...
  if (t >= t_start_) phase_ = std::min(1.0, phase_ + dt / duration_);
  // ...and, for a cooperative operator, with the robot when it carries the hand ahead along the path.
  const double robot_phase = length > 1e-9 ? std::clamp((x - start_).dot(dir) / length, 0.0, 1.0) : 1.0;
  if (robot_phase > phase_) phase_ += user_.cooperation * (robot_phase - phase_);

  const Vec3 x_ref = start_ + min_jerk(phase_) * path;
  Vec3 v_ref = (t >= t_start_ && phase_ < 1.0) ? Vec3(min_jerk_rate(phase_) / duration_ * path) : Vec3::Zero();
  const double v_along = v.dot(dir);
  const double v_plan_along = v_ref.dot(dir);
  if (v_along > v_plan_along) v_ref += user_.cooperation * (v_along - v_plan_along) * dir;

  Vec3 force = user_.hand_stiffness * (x_ref - x) + user_.hand_damping * (v_ref - v);
  // Tremor and noise: what a real hand adds to any intention.
  std::normal_distribution<double> n01(0.0, 1.0);
  const double k_noise = dt / (dt + 1.0 / (2.0 * std::numbers::pi * 2.0));
  for (int i = 0; i < 3; ++i)
    noise_[i] += k_noise * (user_.force_noise * std::sqrt(2.0 / k_noise) * n01(rng_) - noise_[i]);
  tremor_phase_ += 2.0 * std::numbers::pi * user_.tremor_frequency * dt;
  const Vec3 tremor = user_.tremor_amplitude *
                      Vec3(std::sin(tremor_phase_), std::sin(1.3 * tremor_phase_ + 1.0), std::sin(0.7 * tremor_phase_ + 2.0));
  force += noise_ + tremor;
  const double n = force.norm();
  if (n > user_.max_force) force *= user_.max_force / n;
  return Wrench{force, Vec3::Zero()};
}

}  // namespace sharc::sim
