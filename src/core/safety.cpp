#include "sharc/safety.hpp"

#include "sharc/config_error.hpp"
#include "sharc/filters.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

void SafetyConfig::validate(double period) const {
  validate_parameters(*this, "safety");
  if (!(max_dt >= period))
    throw ConfigError("safety.max_dt", "must be >= the controller period [s]");
  if (release_force >= force_limit)
    throw ConfigError("safety.release_force", "must be below safety.force_limit");
  for (int i = 0; i < 3; ++i) {
    if (!(workspace_min[i] < workspace_max[i]))
      throw ConfigError("safety.workspace_min[" + std::to_string(i) + "]", "must be below safety.workspace_max");
  }
}

double distance_outside_workspace(const SafetyConfig& config, const Vec3& position) noexcept {
  return (config.workspace_min - position).cwiseMax(position - config.workspace_max).cwiseMax(0.0).norm();
}

LimitedStep limit_translation(const SafetyConfig& config, const Vec3& position, const Vec3& velocity,
                              const Vec3& acceleration_requested, double dt) noexcept {
  // Per-axis braking budget a/sqrt(3): three axes braking at once stay within |a| <= a_max.
  const double a_axis = config.max_acceleration / std::sqrt(3.0);
  Vec3 lo, hi;
  for (int i = 0; i < 3; ++i) {
    hi[i] = braking_speed(config.workspace_max[i] - position[i], a_axis, dt);
    lo[i] = -braking_speed(position[i] - config.workspace_min[i], a_axis, dt);
  }
  const double dv_max = config.max_acceleration * dt;
  // (1) The braking the workspace demands is mandatory; it costs at most dv_max by construction.
  Vec3 v_box = velocity.cwiseMax(lo).cwiseMin(hi);
  double budget = std::max(0.0, dv_max - (v_box - velocity).norm());
  // (1b) A speed above the limit (one lowered below the speed while running) comes down next, with what
  // remains, before any other change: the two never add up beyond dv_max.
  double v_limit = config.max_velocity;
  if (const double speed = v_box.norm(); speed > config.max_velocity * (1.0 + 1e-12)) {
    const double cut = std::min(speed - config.max_velocity, budget);
    v_box *= (speed - cut) / speed;
    budget -= cut;
    v_limit = speed - cut;
  }
  // (2) Move from there toward the requested velocity (clipped to the box) with what remains.
  const Vec3 v_request = velocity + acceleration_requested * dt;
  const Vec3 v_target = v_request.cwiseMax(lo).cwiseMin(hi);
  Vec3 v_next = v_box + clamp_norm(v_target - v_box, budget);
  // (3) Speed limit: scaling toward zero stays in the box (it contains 0) and, the ball containing
  // v_box, within (2)'s ball around it.
  v_next = clamp_norm(v_next, v_limit);

  LimitedStep step;
  step.velocity = v_next;
  step.acceleration = (v_next - velocity) / dt;
  step.saturated = (v_next - v_request).squaredNorm() > 1e-24;
  return step;
}

}  // namespace sharc
