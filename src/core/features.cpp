#include "sharc/features.hpp"

#include "simd.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

Features compute_features(const Vec3& force_base, const Vec3& x_c, const Segment& path) noexcept {
  Features f;
  f.force_norm = force_base.norm();
  f.distance = closest_point(path, x_c).distance;
  const Vec3 d_d = path.end - path.start;
  if (f.force_norm > 0.0 && d_d.squaredNorm() > 1e-18) {
    f.angle = std::atan2(d_d.cross(force_base).norm(), d_d.dot(force_base));
  } else {
    f.angle = kUndefinedAngle;
  }
  return f;
}

namespace {

using namespace simd;

// Up to W segments from `start`, one per lane: closest_point() and compute_features() written on
// vectors. Unused lanes get a zero-length segment and are not written back.
template <int W>
[[gnu::always_inline]] inline void features_lanes(const Vec3& force, double force_norm, const Vec3& x_c,
                                                  const Vec3& start, const Vec3* ends, std::size_t n,
                                                  Features* out) noexcept {
  double end[3][W];
  for (std::size_t i = 0; i < W; ++i)
    for (int k = 0; k < 3; ++k) end[k][i] = i < n ? ends[i][k] : start[k];
  const Vd<W> dx = load<W>(end[0]) - start.x(), dy = load<W>(end[1]) - start.y(), dz = load<W>(end[2]) - start.z();
  const Vd<W> len2 = (dx * dx + dy * dy) + dz * dz;
  const Vd<W> along = (dx * (x_c.x() - start.x()) + dy * (x_c.y() - start.y())) + dz * (x_c.z() - start.z());
  const Vd<W> progress = len2 > 1e-18 ? clamp<W>(along / (len2 > 1e-18 ? len2 : splat<W>(1.0)), 0.0, 1.0)
                                      : splat<W>(0.0);
  const Vd<W> ex = x_c.x() - (start.x() + progress * dx);
  const Vd<W> ey = x_c.y() - (start.y() + progress * dy);
  const Vd<W> ez = x_c.z() - (start.z() + progress * dz);
  const Vd<W> distance = simd::sqrt<W>((ex * ex + ey * ey) + ez * ez);
  const Vd<W> cx = dy * force.z() - dz * force.y();
  const Vd<W> cy = dz * force.x() - dx * force.z();
  const Vd<W> cz = dx * force.y() - dy * force.x();
  const Vd<W> across = simd::sqrt<W>((cx * cx + cy * cy) + cz * cz);
  const Vd<W> with = (dx * force.x() + dy * force.y()) + dz * force.z();
  Vd<W> angle = atan2_upper<W>(across, with);
  angle = len2 > 1e-18 ? angle : splat<W>(kUndefinedAngle);
  if (!(force_norm > 0.0)) angle = splat<W>(kUndefinedAngle);
  double d[W], a[W];
  store<W>(d, distance);
  store<W>(a, angle);
  for (std::size_t i = 0; i < n; ++i) out[i] = Features{.force_norm = force_norm, .angle = a[i], .distance = d[i]};
}

template <int W>
[[gnu::always_inline]] inline void features_batch(const Vec3& force, const Vec3& x_c, const Vec3& start,
                                                  const Vec3* ends, std::size_t count, Features* out) noexcept {
  const double force_norm = force.norm();
  std::size_t i = 0;
  for (; i + W <= count; i += W) features_lanes<W>(force, force_norm, x_c, start, ends + i, W, out + i);
  const std::size_t rest = count - i;
  if constexpr (W >= 8) {
    if (rest > 4) {
      features_lanes<8>(force, force_norm, x_c, start, ends + i, rest, out + i);
      return;
    }
  }
  if constexpr (W >= 4) {
    if (rest > 2) {
      features_lanes<4>(force, force_norm, x_c, start, ends + i, rest, out + i);
      return;
    }
  }
  if (rest > 0) features_lanes<2>(force, force_norm, x_c, start, ends + i, rest, out + i);
}

using BatchFn = void (*)(const Vec3&, const Vec3&, const Vec3&, const Vec3*, std::size_t, Features*) noexcept;
void batch_w2(const Vec3& f, const Vec3& x, const Vec3& s, const Vec3* e, std::size_t n, Features* o) noexcept {
  features_batch<2>(f, x, s, e, n, o);
}
#ifdef SHARC_SIMD_X86_KERNELS
[[gnu::target("avx2,fma")]] void batch_w4(const Vec3& f, const Vec3& x, const Vec3& s, const Vec3* e, std::size_t n,
                                          Features* o) noexcept {
  features_batch<4>(f, x, s, e, n, o);
}
[[gnu::target("avx512f,avx512dq,avx512vl,fma")]] void batch_w8(const Vec3& f, const Vec3& x, const Vec3& s, const Vec3* e,
                                                  std::size_t n, Features* o) noexcept {
  features_batch<8>(f, x, s, e, n, o);
}
#endif

BatchFn kernel(int requested) noexcept {
  [[maybe_unused]] const int width = choose_width(requested);
#ifdef SHARC_SIMD_X86_KERNELS
  if (width == 8) return batch_w8;
  if (width == 4) return batch_w4;
#endif
  return batch_w2;
}

}  // namespace

void compute_features_batch(const Vec3& force_base, const Vec3& x_c, const Vec3& start, std::span<const Vec3> ends,
                            std::span<Features> out, int simd_width) noexcept {
  // The widest kernel is chosen once (a CPUID query); a capped one on each call.
  static const BatchFn widest_kernel = kernel(0);
  const BatchFn f = simd_width == 0 ? widest_kernel : kernel(simd_width);
  f(force_base, x_c, start, ends.data(), std::min(ends.size(), out.size()), out.data());
}

std::string feature_list(bool memory) {
  std::string list;
  if (memory) {
    for (const auto name : kMemoryInputNames) list += (list.empty() ? "" : ", ") + std::string(name);
  } else {
    for (const auto name : kFeatureNames) list += (list.empty() ? "" : ", ") + std::string(name);
  }
  return list;
}

std::string feature_list(InputLayout layout) {
  const auto join = [](const auto& names) {
    std::string list;
    for (const auto name : names) list += (list.empty() ? "" : ", ") + std::string(name);
    return list;
  };
  switch (layout) {
    case InputLayout::Rich: return join(kRichInputNames);
    case InputLayout::Memory: return join(kMemoryInputNames);
    default: return join(kFeatureNames);
  }
}

bool known_input_layout(const std::vector<std::string>& names, InputLayout& layout) noexcept {
  const auto same = [&](const auto& list) {
    if (names.size() != list.size()) return false;
    for (std::size_t i = 0; i < list.size(); ++i)
      if (names[i] != list[i]) return false;
    return true;
  };
  if (same(kFeatureNames)) layout = InputLayout::Paper;
  else if (same(kMemoryInputNames)) layout = InputLayout::Memory;
  else if (same(kRichInputNames)) layout = InputLayout::Rich;
  else return false;
  return true;
}

bool known_model_inputs(const std::vector<std::string>& names, bool& memory) noexcept {
  InputLayout layout = InputLayout::Paper;
  const bool known = known_input_layout(names, layout);
  memory = known && layout != InputLayout::Paper;
  return known;
}

void advance_force_history(double dt, const Vec3& force_base, ForceHistory& h) noexcept {
  if (!(std::isfinite(dt) && dt > 0.0 && force_base.allFinite())) return;
  const bool push = force_base.norm() >= kRichPushForce;
  if (!h.started) {
    h.force_previous = force_base;
    h.force_lowpass = force_base;
    h.force_rate.setZero();
    h.push_age = push ? 0.0 : kRichPushAgeCap;
    h.started = true;
    return;
  }
  // dF_lp/dt = (F - F_lp) / T solved exactly for F linear over the step (slope s = dF / dt):
  // F_lp(dt) = F_lp(0) + (F(0) - F_lp(0)) e + dF (1 - T e / dt), e = 1 - exp(-dt / T). A ramp's rate is
  // then its slope at any dt. Written with expm1 and e / dt, it stays finite for any dt > 0 (a slope
  // times T / dt would overflow for a denormal dt).
  constexpr double T = kRichForceRateTime;
  const double e = -std::expm1(-dt / T);
  const Vec3 step = force_base - h.force_previous;
  h.force_lowpass += (h.force_previous - h.force_lowpass) * e + step * (1.0 - T * (e / dt));
  h.force_previous = force_base;
  if (!h.force_lowpass.allFinite()) h.force_lowpass = force_base;
  h.force_rate = (force_base - h.force_lowpass) / T;
  h.push_age = push ? 0.0 : std::min(kRichPushAgeCap, h.push_age + dt);
}

void write_rich_inputs(const RichCycle& cycle, const Vec3& path_direction, double* out) noexcept {
  const double length = path_direction.norm();
  const Vec3 u = length > 1e-9 ? Vec3(path_direction / length) : Vec3::Zero();
  const double rate_along = u.dot(cycle.force_rate);
  const double velocity_along = u.dot(cycle.velocity_command);
  out[0] = rate_along;
  out[1] = (cycle.force_rate - rate_along * u).norm();
  out[2] = velocity_along;
  out[3] = (cycle.velocity_command - velocity_along * u).norm();
  out[4] = cycle.push_age;
}

}  // namespace sharc
