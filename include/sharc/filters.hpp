#pragma once
//! Small pure signal functions used by the preprocessing and safety stages.

#include "sharc/types.hpp"

#include <cmath>
#include <numbers>

namespace sharc {

//! Gain of a first-order low-pass with cutoff `cutoff_hz` [Hz] sampled every `dt` [s]:
//! y += k (u - y) with k = dt / (dt + 1 / (2 pi fc)). cutoff <= 0 disables the filter (k = 1).
[[nodiscard]] inline double lowpass_gain(double dt, double cutoff_hz) noexcept {
  if (cutoff_hz <= 0.0) return 1.0;
  const double time_constant = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
  return dt / (dt + time_constant);
}

//! One step of the first-order low-pass: returns the new output from the sample `u` and the last output.
[[nodiscard]] inline double lowpass(double dt, double u, double y_last, double cutoff_hz) noexcept {
  return y_last + lowpass_gain(dt, cutoff_hz) * (u - y_last);
}

//! Radial deadband: vectors shorter than `width` become zero, longer ones shrink by `width` so the map
//! stays continuous (no step at the threshold).
[[nodiscard]] inline Vec3 deadband(const Vec3& v, double width) noexcept {
  const double n = v.norm();
  if (n <= width || n == 0.0) return Vec3::Zero();
  return v * ((n - width) / n);
}

//! Scales `v` down so that its norm is at most `limit` (limit >= 0).
[[nodiscard]] inline Vec3 clamp_norm(const Vec3& v, double limit) noexcept {
  const double n = v.norm();
  if (n <= limit) return v;
  return v * (limit / n);
}

//! Largest speed toward a wall at distance `d` [m] from which a constant deceleration `a` [m/s^2],
//! applied in steps of `dt` [s] (semi-implicit Euler), stops before reaching it. Obtained from the
//! distance covered while braking from m a dt: a dt^2 m (m + 1) / 2 = d.
[[nodiscard]] inline double braking_speed(double d, double a, double dt) noexcept {
  if (d <= 0.0) return 0.0;
  const double adt = a * dt;
  return adt * (std::sqrt(0.25 + 2.0 * d / (adt * dt)) - 0.5);
}

}  // namespace sharc
