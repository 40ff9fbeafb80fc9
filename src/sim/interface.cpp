#include "sim/interface.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sharc::sim {

const std::vector<std::string>& interface_profiles() {
  static const std::vector<std::string> names{"none", "iiwa_stack"};
  return names;
}

InterfaceConfig interface_profile(std::string_view name) {
  InterfaceConfig c;
  if (name == "none") return c;
  if (name == "iiwa_stack") {
    // The real lab arm (KUKA iiwa through iiwa_stack), measured on a shared-mode session: the measured
    // pose lags the command by 0.26-0.29 s; while moving it ripples at 2.7-3.1 Hz with 0.3-0.7 mm rms
    // in x and 1.2-1.4 mm in y (peak = rms sqrt 2); z was not measured.
    c.profile = "iiwa_stack";
    c.delay = 0.28;
    c.ripple_amplitude = Vec3(0.0007, 0.0018, 0.0);
    c.ripple_frequency = 2.9;
    return c;
  }
  std::string known;
  for (const std::string& n : interface_profiles()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("interface profile '" + std::string(name) + "' is not one of " + known);
}

void InterfaceConfig::validate() const {
  validate_parameters(*this, "interface");
  if (profile == "custom") return;
  for (const std::string& n : interface_profiles())
    if (profile == n) return;
  throw ConfigError("interface.profile", "'" + profile + "' is not one of none, iiwa_stack, custom");
}

InterfacePlant::InterfacePlant(std::unique_ptr<Plant> robot, const InterfaceConfig& config, double period)
    : robot_(std::move(robot)), config_(config) {
  config_.validate();
  if (!(period > 0.0 && std::isfinite(period))) throw ConfigError("period", "must be > 0 [s]");
  const auto steps = static_cast<std::size_t>(std::lround(config_.delay / period));
  ring_.resize(steps + 1);
}

void InterfacePlant::reset(const Pose& start) {
  robot_->reset(start);
  latest_ = Sample{robot_->pose(), Twist{}};
  std::fill(ring_.begin(), ring_.end(), latest_);
  next_ = 0;
  clock_ = 0.0;
  ripple_on_ = 0.0;
}

void InterfacePlant::step(double dt, const Wrench& hand_wrench_base) {
  // The ring holds the last delay_steps()+1 commands; the slot written now is due after the others.
  ring_[next_] = latest_;
  next_ = (next_ + 1) % ring_.size();
  Sample due = ring_[next_];
  // The ripple: on while the arm's command moves, faded in and out so the position never jumps.
  const bool moving = due.twist.linear.norm() > config_.moving_speed;
  ripple_on_ = std::clamp(ripple_on_ + (moving ? dt : -dt) / config_.ripple_ramp_time, 0.0, 1.0);
  if (ripple_on_ > 0.0) {
    const double omega = 2.0 * std::numbers::pi * config_.ripple_frequency;
    due.pose.position += ripple_on_ * std::sin(omega * clock_) * config_.ripple_amplitude;
    due.twist.linear += ripple_on_ * omega * std::cos(omega * clock_) * config_.ripple_amplitude;
  }
  robot_->command(due.pose, due.twist);
  robot_->step(dt, hand_wrench_base);
  clock_ += dt;
}

std::unique_ptr<Plant> behind_interface(std::unique_ptr<Plant> robot, const InterfaceConfig& config, double period) {
  if (config.direct()) return robot;
  return std::make_unique<InterfacePlant>(std::move(robot), config, period);
}

}  // namespace sharc::sim
