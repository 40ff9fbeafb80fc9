#include "sharc/energy_tank.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

void TankConfig::validate() const {
  validate_parameters(*this, "tank");
  if (!(fade_level < resume_level)) throw ConfigError("tank.fade_level", "must be below tank.resume_level");
  if (!(resume_level <= capacity)) throw ConfigError("tank.resume_level", "must be at most tank.capacity");
  if (!(initial <= capacity)) throw ConfigError("tank.initial", "must be at most tank.capacity");
}

EnergyTank::EnergyTank(const TankConfig& config) noexcept : config_(config) { reset(); }

void EnergyTank::reset() noexcept {
  level_ = config_.initial;
  depleted_ = config_.enabled && level_ <= config_.fade_level;
}

void EnergyTank::reset_counters() noexcept {
  depletions_ = 0;
  control_work_ = 0.0;
  spilled_ = 0.0;
}

void EnergyTank::integrate(double dt, const Flows& f, double operator_force) noexcept {
  const double next = level_after(dt, f);
  if (!std::isfinite(next)) {
    // Unreachable from finite inputs; should it happen, the level stays and the autonomy stops (a NaN
    // level would never compare as empty and would switch the guard off for good).
    if (config_.enabled && !depleted_) {
      depleted_ = true;
      ++depletions_;
    }
    return;
  }
  control_work_ += dt * f.control;
  spilled_ += std::max(0.0, next - config_.capacity);
  level_ = std::min(next, config_.capacity);
  if (!config_.enabled) return;  // measured only: the level may go below zero
  if (!depleted_ && level_ <= config_.fade_level) {
    depleted_ = true;
    ++depletions_;
  } else if (depleted_ && level_ > config_.resume_level && operator_force <= config_.resume_force) {
    depleted_ = false;
  }
}

}  // namespace sharc
