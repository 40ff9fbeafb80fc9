#include "sharc/latch.hpp"

#include "simd.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

namespace {
Status status_of(Latch l) noexcept {
  switch (l) {
    case Latch::None: return Status::Ok;
    case Latch::AwaitingRelease: return Status::AwaitingRelease;
    case Latch::StaleSensor: return Status::StaleSensor;
    case Latch::ProtectiveStop: return Status::ProtectiveStop;
    case Latch::TrackingError: return Status::TrackingError;
  }
  return Status::AwaitingRelease;
}
using namespace simd;

// The least squared distance of `x` from the segments on the trail, `start` if none is nearer. Each lane
// computes what Eigen computes for one segment, in its order and without fused multiply-adds, so
// the result is the scalar loop's bit for bit (NaN distances are skipped, as std::min skips them).
template <int W>
[[gnu::always_inline]] inline double trail_nearest(const CommandTrail::Segments& s, const Vec3& x,
                                                    double start) noexcept {
  const double x0 = x.x(), x1 = x.y(), x2 = x.z();
  Vd<W> best = splat<W>(start);
  for (std::size_t i = 0; i < CommandTrail::kPoints; i += W) {
    const Vd<W> ax = load<W>(s.ax.data() + i), ay = load<W>(s.ay.data() + i), az = load<W>(s.az.data() + i);
    const Vd<W> abx = load<W>(s.abx.data() + i), aby = load<W>(s.aby.data() + i), abz = load<W>(s.abz.data() + i);
    const Vd<W> len2 = load<W>(s.len2.data() + i);  // set_end(): (abx abx + aby aby) + abz abz
    const Vd<W> dx = x0 - ax, dy = x1 - ay, dz = x2 - az;
    Vd<W> t = ((dx * abx + dy * aby) + dz * abz) / len2;
    t = clamp<W>(t, 0.0, 1.0);  // std::clamp(t, 0, 1), NaN passing through
    t = len2 > 0.0 ? t : splat<W>(0.0);
    const Vd<W> ex = x0 - (ax + t * abx), ey = x1 - (ay + t * aby), ez = x2 - (az + t * abz);
    const Vd<W> q = (ex * ex + ey * ey) + ez * ez;
    const Vd<W> q_live = q + load<W>(s.off.data() + i);  // +inf on a free slot
    best = q_live < best ? q_live : best;
  }
  double nearest = best[0];
  for (int l = 1; l < W; ++l) nearest = best[l] < nearest ? best[l] : nearest;
  return nearest;
}

using TrailFn = double (*)(const CommandTrail::Segments&, const Vec3&, double) noexcept;
double trail_w2(const CommandTrail::Segments& s, const Vec3& x, double start) noexcept {
  return trail_nearest<2>(s, x, start);
}
#ifdef SHARC_SIMD_X86_KERNELS
// This file is compiled with -ffp-contract=off (CMakeLists.txt): no multiply and add is fused, in any
// of the kernels.
[[gnu::target("avx")]] double trail_w4(const CommandTrail::Segments& s, const Vec3& x, double start) noexcept {
  return trail_nearest<4>(s, x, start);
}
[[gnu::target("avx512f,avx512dq,avx512vl")]] double trail_w8(const CommandTrail::Segments& s, const Vec3& x,
                                                             double start) noexcept {
  return trail_nearest<8>(s, x, start);
}
#endif

TrailFn trail_kernel() noexcept {
#ifdef SHARC_SIMD_X86_KERNELS
  const int width = choose_width();
  if (width >= 8) return trail_w8;
  if (width >= 4) return trail_w4;
#endif
  return trail_w2;
}

}  // namespace

Status SafetyLatch::supervise(double dt, const Findings& f, Latch& tripped, bool& released) noexcept {
  tripped = Latch::None;
  released = false;
  // Invalid input holds for as long as it lasts; it neither sets nor advances a latch.
  if (f.invalid_input) return Status::InvalidInput;
  const auto trip = [&](Latch l) {
    if (latch_ != l) tripped = l;
    latch_ = l;
    release_elapsed_ = 0.0;
  };
  if (f.stale) {
    trip(Latch::StaleSensor);
    return Status::StaleSensor;
  }
  if (f.taring) return Status::Taring;
  if (f.force > config_.force_limit) trip(Latch::ProtectiveStop);
  if (config_.tracking_error_limit > 0.0 && f.tracking_error > config_.tracking_error_limit)
    trip(Latch::TrackingError);
  if (latch_ == Latch::None) return Status::Ok;
  // Every latch ends the same way: fresh samples show the operator has let go for release_time. The
  // releasing sample itself must be below the threshold too (with release_time 0, one such sample).
  const bool let_go = f.force <= config_.release_force;
  release_elapsed_ = let_go ? release_elapsed_ + dt : 0.0;
  if (let_go && release_elapsed_ + 1e-12 >= config_.release_time) {
    latch_ = Latch::None;
    release_elapsed_ = 0.0;
    released = true;
    return Status::Ok;
  }
  return status_of(latch_);
}

void CommandTrail::set_start(std::size_t slot, const Vec3& p) noexcept {
  segments_.ax[slot] = p.x();
  segments_.ay[slot] = p.y();
  segments_.az[slot] = p.z();
}

// Every slot's end is set after its start (reset() and update() keep that order).
void CommandTrail::set_end(std::size_t slot, const Vec3& p) noexcept {
  const double abx = p.x() - segments_.ax[slot], aby = p.y() - segments_.ay[slot], abz = p.z() - segments_.az[slot];
  segments_.abx[slot] = abx;
  segments_.aby[slot] = aby;
  segments_.abz[slot] = abz;
  segments_.len2[slot] = (abx * abx + aby * aby) + abz * abz;
}

void CommandTrail::reset(const Vec3& x_c) noexcept {
  clock_ = 0.0;
  first_ = 0;
  count_ = 1;
  segments_.off.fill(kFree);
  segments_.off[0] = 0.0;
  set_start(0, x_c);
  stamps_[0] = 0.0;
}

double CommandTrail::update(double dt, const Vec3& x_measured, const Vec3& x_c) noexcept {
  if (!(lag_ > 0.0)) return (x_measured - x_c).norm();
  clock_ += dt;
  if (count_ == 0) reset(x_c);
  if (clock_ - stamps_[index(count_ - 1)] >= spacing_) {
    if (count_ == kPoints) {
      segments_.off[first_] = kFree;
      first_ = index(1);
      --count_;
    }
    set_end(index(count_ - 1), x_c);  // the newest segment ends at the new point
    const std::size_t slot = index(count_);
    set_start(slot, x_c);
    segments_.off[slot] = 0.0;
    stamps_[slot] = clock_;
    ++count_;
  }
  // One point at or before the trail's start is kept, so the segments cover the whole lag.
  while (count_ >= 2 && stamps_[index(1)] <= clock_ - lag_) {
    segments_.off[first_] = kFree;
    first_ = index(1);
    --count_;
  }
  // The nearest point of the segments oldest -> ... -> newest -> x_c: the squared distances, their
  // minimum, and one square root (it is monotonic: the same as the least of the distances).
  set_end(index(count_ - 1), x_c);
  static const TrailFn widest = trail_kernel();
  return std::sqrt(widest(segments_, x_measured, (x_measured - x_c).squaredNorm()));
}

}  // namespace sharc
