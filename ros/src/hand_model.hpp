#pragma once
//! A goal-directed operator hand for sharc_sim_node, used until src/sim/operator.hpp is available to
//! the ROS layer: the hand wants to carry the handle toward a goal at a comfortable speed, and pushes
//! in proportion to how far the robot's velocity falls short of that:
//!   v_des = speed * min(1, |g - x| / slow_radius) * u,   u = (g - x) / |g - x|
//!   F = gain * (v_des - v), then the part of F along -u is dropped (a leading hand lets go when the
//!   robot runs ahead; it does not pull back), and |F| is limited to max_force.
//! Against a free admittance D (robot velocity v = F / D) it settles at v = gain v_des / (gain + D),
//! with a force of D times that: 300 N s/m, 0.1 m/s and D = 255 N s/m give 0.054 m/s and 13.8 N, in the
//! 5-30 N range of human hand guiding (reference.md 5). Once the robot moves on its own toward the goal
//! faster than v_des, the force falls to zero: the operator accompanies.

#include "sharc/types.hpp"

#include <algorithm>

namespace sharc::ros1 {

struct HandConfig {
  double max_force = 25.0;   //!< [N]
  double speed = 0.1;        //!< preferred hand speed toward the goal [m/s]
  double gain = 300.0;       //!< force per velocity shortfall [N s/m]
  double slow_radius = 0.05; //!< the preferred speed ramps down to 0 within this distance [m]
};

//! The hand's force on the handle, base frame [N], for robot position `x_base` [m] and velocity
//! `v_base` [m/s] and the goal `goal_base` [m].
[[nodiscard]] inline Vec3 hand_force(const HandConfig& c, const Vec3& goal_base, const Vec3& x_base,
                                     const Vec3& v_base) noexcept {
  const Vec3 to_goal = goal_base - x_base;
  const double distance = to_goal.norm();
  if (!(distance > 1e-9)) return Vec3::Zero();  // at the goal the hand rests
  const Vec3 u = to_goal / distance;
  const Vec3 v_des = c.speed * std::min(1.0, distance / c.slow_radius) * u;
  Vec3 f = c.gain * (v_des - v_base);
  const double along = f.dot(u);
  if (along < 0.0) f -= along * u;
  const double norm = f.norm();
  if (norm > c.max_force) f *= c.max_force / norm;
  return f;
}

}  // namespace sharc::ros1
