#pragma once
//! Safety envelope inside the loop: speed, acceleration and workspace limits on the compliant state,
//! and the thresholds of the sensor checks. The limits are enforced on the state itself (not only on
//! the output) so no integrator winds up against them.

#include "sharc/parameters.hpp"
#include "sharc/types.hpp"

namespace sharc {

// name, type, default, unit, bounds, description
#define SHARC_SAFETY_PARAMETERS(P)                                                                          \
  P(max_velocity, double, 0.25, "m/s", above(0.0), "Cartesian speed limit (ISO 10218 reduced speed for hand guiding)") \
  P(max_acceleration, double, 3.0, "m/s^2", above(0.0), "Cartesian acceleration limit")                    \
  P(max_angular_velocity, double, 1.0, "rad/s", above(0.0), "angular speed limit")                         \
  P(max_angular_acceleration, double, 5.0, "rad/s^2", above(0.0), "angular acceleration limit")            \
  P(workspace_min, Vec3, (Vec3(0.20, -0.60, 0.15)), "m", finite(), "workspace box, lower corner, base frame") \
  P(workspace_max, Vec3, (Vec3(0.80, 0.60, 0.80)), "m", finite(), "workspace box, upper corner, base frame") \
  P(force_limit, double, 140.0, "N", above(0.0), "protective stop above this operator force (ISO/TS 15066, hands)") \
  P(stale_timeout, double, 0.1, "s", above(0.0), "wrench samples older than this are stale: hold")        \
  P(release_force, double, 2.0, "N", above(0.0), "a hold is released only below this force ...")          \
  P(release_time, double, 0.2, "s", at_least(0.0), "... sustained this long")                               \
  P(max_dt, double, 0.1, "s", above(0.0), "a time step above this is invalid input")                      \
  P(tracking_error_limit, double, 0.05, "m", at_least(0.0),                                                 \
    "a measured position this far from the command's trail holds and re-synchronises to the robot; 0 = off") \
  P(tracking_lag, double, 0.35, "s", in(0.0, 2.0),                                                         \
    "the trail: where the command was over this long (the robot's driver may lag it so much); 0 = the last command") \
  P(measured_position_margin, double, 0.10, "m", above(0.0),                                                \
    "a measured position farther than this outside the workspace box is a sensor fault: invalid input, the command holds")

struct SafetyConfig {
  SHARC_PARAMETERS(SHARC_SAFETY_PARAMETERS)

  //! Bounds, and that the box is non-empty, release_force < force_limit and max_dt >= `period` [s].
  void validate(double period) const;
};

//! Euclidean distance of `position` from the workspace box [m]; 0 inside it.
[[nodiscard]] double distance_outside_workspace(const SafetyConfig& config, const Vec3& position) noexcept;

//! Result of one limited integration step.
struct LimitedStep {
  Vec3 velocity{Vec3::Zero()};
  Vec3 acceleration{Vec3::Zero()};
  bool saturated = false;  //!< any limit changed the requested motion
};

//! Chooses the next velocity from the current position/velocity and the requested acceleration so that
//! (1) the workspace box is never left: per axis the speed toward a wall is at most
//! braking_speed(distance, a_max / sqrt(3), dt), so a deceleration within the acceleration limit always
//! stops in time, for any sequence of time steps; (2) |v_next - v| <= a_max dt; (3) |v_next| <= v_max. Each step keeps the previous ones.
[[nodiscard]] LimitedStep limit_translation(const SafetyConfig& config, const Vec3& position,
                                            const Vec3& velocity, const Vec3& acceleration_requested,
                                            double dt) noexcept;

}  // namespace sharc
