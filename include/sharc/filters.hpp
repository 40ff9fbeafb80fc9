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

//! Scales `v` down so that its norm is at most `limit` (limit >= 0). Robust to overflow: a vector
//! whose norm is not representable keeps its direction; a non-finite vector becomes zero.
[[nodiscard]] inline Vec3 clamp_norm(const Vec3& v, double limit) noexcept {
  const double scale = v.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return Vec3::Zero();   // zero, or NaN somewhere
  if (!std::isfinite(scale)) return Vec3::Zero();
  const Vec3 unit_ish = v / scale;           // components in [-1, 1]: its norm cannot overflow
  const double n = unit_ish.norm();
  if (n * scale <= limit) return v;
  return unit_ish * (limit / n);
}

//! Largest speed toward a wall at distance `d` [m] such that, after moving at it for `dt` [s], the
//! robot can still stop before the wall decelerating at `a` [m/s^2]: v <= sqrt(2 a (d - v dt)), i.e.
//! v = sqrt((a dt)^2 + 2 a d) - a dt. The state after every step then lies under the continuous braking
//! curve sqrt(2 a d), so the braking any later step demands costs at most a times *its* dt, whatever
//! the time steps do.
[[nodiscard]] inline double braking_speed(double d, double a, double dt) noexcept {
  if (d <= 0.0) return 0.0;
  const double adt = a * dt;
  return std::sqrt(adt * adt + 2.0 * a * d) - adt;
}

}  // namespace sharc
