#include "sharc/latch.hpp"

#include <algorithm>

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

void CommandTrail::reset(const Vec3& x_c) noexcept {
  clock_ = 0.0;
  first_ = 0;
  count_ = 1;
  points_[0] = x_c;
  stamps_[0] = 0.0;
}

double CommandTrail::update(double dt, const Vec3& x_measured, const Vec3& x_c) noexcept {
  if (!(lag_ > 0.0)) return (x_measured - x_c).norm();
  clock_ += dt;
  if (count_ == 0) reset(x_c);
  if (clock_ - stamps_[index(count_ - 1)] >= spacing_) {
    if (count_ == kPoints) {
      first_ = index(1);
      --count_;
    }
    points_[index(count_)] = x_c;
    stamps_[index(count_)] = clock_;
    ++count_;
  }
  // One point at or before the trail's start is kept, so the segments cover the whole lag.
  while (count_ >= 2 && stamps_[index(1)] <= clock_ - lag_) {
    first_ = index(1);
    --count_;
  }
  // The nearest point of the segments oldest -> ... -> newest -> x_c.
  double nearest = (x_measured - x_c).norm();
  for (std::size_t k = 0; k < count_; ++k) {
    const Vec3& a = points_[index(k)];
    const Vec3& b = k + 1 < count_ ? points_[index(k + 1)] : x_c;
    const Vec3 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((x_measured - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    nearest = std::min(nearest, (x_measured - (a + s * ab)).norm());
  }
  return nearest;
}

}  // namespace sharc
