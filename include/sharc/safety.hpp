#pragma once
//! Safety envelope inside the loop: speed, acceleration and workspace limits on the compliant state,
//! and the thresholds of the sensor checks. The limits are enforced on the state itself (not only on
//! the output) so no integrator winds up against them.

#include "sharc/types.hpp"

namespace sharc {

struct SafetyConfig {
  double max_velocity = 0.25;             //!< |X_c'| [m/s]; ISO 10218 reduced speed for hand guiding
  double max_acceleration = 3.0;          //!< |X_c''| [m/s^2]
  double max_angular_velocity = 1.0;      //!< [rad/s]
  double max_angular_acceleration = 5.0;  //!< [rad/s^2]
  Vec3 workspace_min{-0.85, -0.85, 0.10}; //!< axis-aligned workspace box, base frame [m]
  Vec3 workspace_max{0.85, 0.85, 1.20};
  double force_limit = 140.0;     //!< protective stop above this operator force [N] (ISO/TS 15066, hands)
  double stale_timeout = 0.1;     //!< wrench samples older than this are stale [s]
  double release_force = 2.0;     //!< a hold is released only below this force [N]
  double release_time = 0.2;      //!< ... held for this long [s]
  double max_dt = 0.1;            //!< a time step above this is invalid input [s]

  void validate(double period) const;
};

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
