#include "sharc/learned_targets.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

namespace {
bool plausible(const Vec3& p) noexcept {
  return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxCandidateCoordinate;
}
}  // namespace

void TargetLearningConfig::validate() const {
  validate_parameters(*this, "target_learning");
  if (move_speed < dwell_speed)
    throw ConfigError("target_learning.move_speed", "must be >= target_learning.dwell_speed [m/s]");
}

// ---- dwell detection ------------------------------------------------------------------------------

namespace {
const TargetLearningConfig& validated(const TargetLearningConfig& c) {
  c.validate();
  return c;
}
}  // namespace

DwellDetector::DwellDetector(const TargetLearningConfig& config) : config_(validated(config)) {}

void DwellDetector::reset(bool armed) noexcept {
  has_previous_ = false;
  armed_ = armed;
  speed_ = 0.0;
  stop_in_progress_ends();
  way_in_ = Vec3::Zero();
  pending_ = PendingStop{};
}

void DwellDetector::resume(const PendingStop& stop) noexcept {
  if (pending_.valid || !stop.valid || !stop.position.allFinite() || !stop.way_in.allFinite()) return;
  pending_ = stop;
  dwell_position_ = stop.position;
}

void DwellDetector::stop_in_progress_ends() noexcept {
  elapsed_ = 0.0;
  sum_ = Vec3::Zero();
}

DwellEvents DwellDetector::update(double dt, const Vec3& position_measured, double force_measured, bool ok) noexcept {
  DwellEvents events;
  if (!ok || !(dt > 0.0) || !std::isfinite(dt) || !position_measured.allFinite() || !std::isfinite(force_measured)) {
    // A hold stops the robot, not the operator: nothing of it counts, and the next stop needs motion.
    // A stop made before it is still left (or not) as the operator goes on.
    has_previous_ = false;
    armed_ = false;
    speed_ = 0.0;
    stop_in_progress_ends();
    return events;
  }
  if (!has_previous_) {
    previous_ = position_measured;
    has_previous_ = true;
    speed_ = 0.0;
  }
  const Vec3 step = position_measured - previous_;
  const double raw = step.norm() / dt;
  previous_ = position_measured;
  const double a = config_.speed_filter_time > 0.0 ? std::min(1.0, dt / config_.speed_filter_time) : 1.0;
  speed_ += a * (raw - speed_);
  way_in_ = std::max(0.0, 1.0 - step.norm() / config_.turn_distance) * way_in_ + step;

  if (pending_.valid) {
    const Vec3 way_out = position_measured - pending_.position;
    if (way_out.norm() >= config_.turn_distance) {
      pending_.valid = false;
      events.left = true;
      events.left_position = pending_.position;
      armed_ = true;  // left by turn_distance, however slowly: the next stop may count
      // No way in to speak of (the robot stood from the start): nothing says the operator passed through.
      const double in = pending_.way_in.norm();
      events.visit = in < 0.5 * config_.turn_distance ||
                     way_out.dot(pending_.way_in) <= std::cos(config_.turn_angle) * way_out.norm() * in;
    }
  }

  if (speed_ >= config_.move_speed) armed_ = true;  // moving: the next stop may count
  if (!armed_ || speed_ >= config_.dwell_speed || force_measured > config_.dwell_force) {
    stop_in_progress_ends();
    return events;
  }
  elapsed_ += dt;
  sum_ += dt * position_measured;
  if (elapsed_ < config_.dwell_time) return events;
  events.stopped = true;
  // A second stop before the first is left is the same stop: it keeps the first one's place and way in.
  dwell_position_ = sum_ / elapsed_;
  if (!pending_.valid) pending_ = PendingStop{true, dwell_position_, way_in_};
  armed_ = false;  // one stop per standstill
  stop_in_progress_ends();
  return events;
}

// ---- the store ------------------------------------------------------------------------------------

LearnedTargetStore::LearnedTargetStore(const TargetLearningConfig& config) : config_(validated(config)) {}

void LearnedTargetStore::refresh(PlaceState& p) const noexcept {
  p.promoted = p.visits >= config_.promote_visits;
  const double fresh = std::clamp(1.0 - p.idle / config_.forget_time, 0.0, 1.0);
  p.confidence = (1.0 - std::ldexp(1.0, -static_cast<int>(std::min(p.visits, 60u)))) * fresh;
}

bool LearnedTargetStore::load(std::span<const LearnedPlace> places) noexcept {
  if (places.size() > kMaxCandidates) return false;
  for (const LearnedPlace& p : places)
    if (!plausible(p.position) || p.visits < 1 || !(std::isfinite(p.idle) && p.idle >= 0.0)) return false;
  count_ = 0;
  for (const LearnedPlace& p : places) {
    PlaceState& s = places_[count_++];
    s = PlaceState{p.position, p.visits, p.idle, 0.0, false};
    refresh(s);
  }
  ++revision_;
  return true;
}

std::size_t LearnedTargetStore::save(std::span<LearnedPlace> out) const noexcept {
  const std::size_t n = std::min(out.size(), count_);
  for (std::size_t i = 0; i < n; ++i) out[i] = LearnedPlace{places_[i].position, places_[i].visits, places_[i].idle};
  return n;
}

double LearnedTargetStore::separation(const Vec3& a, const Vec3& b) const noexcept {
  const Vec3 d = a - b;
  return std::max(d.head<2>().norm() / config_.merge_radius, std::abs(d.z()) / config_.merge_height);
}

int LearnedTargetStore::nearest(const Vec3& position) const noexcept {
  int best = -1;
  double best_distance = 1.0;
  for (std::size_t i = 0; i < count_; ++i) {
    const double d = separation(places_[i].position, position);
    if (d <= best_distance) {
      best_distance = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void LearnedTargetStore::remove(std::size_t index) noexcept {
  // Shifted, not swapped: the candidates keep their order, so an index a reader holds moves by one at most.
  for (std::size_t i = index; i + 1 < count_; ++i) places_[i] = places_[i + 1];
  --count_;
}

std::size_t LearnedTargetStore::merge_into(std::size_t index) noexcept {
  // A moved place may come within merge_radius of another: they are one place, weighted by visits.
  for (std::size_t j = 0; j < count_;) {
    if (j == index || separation(places_[j].position, places_[index].position) > 1.0) {
      ++j;
      continue;
    }
    PlaceState& a = places_[index];
    const PlaceState& b = places_[j];
    const double wa = a.visits, wb = b.visits;
    a.position = (wa * a.position + wb * b.position) / (wa + wb);
    a.visits += b.visits;
    a.idle = std::min(a.idle, b.idle);
    remove(j);
    if (j < index) --index;
    j = 0;  // the merged position moved: check the others again
  }
  refresh(places_[index]);
  return index;
}

int LearnedTargetStore::record_dwell(const Vec3& position) noexcept {
  if (!plausible(position)) return -1;
  const int found = nearest(position);
  std::size_t index = 0;
  if (found >= 0) {
    index = static_cast<std::size_t>(found);
    PlaceState& p = places_[index];
    ++p.visits;
    // The mean of about the last position_memory visits: a fixture that moved a little is followed.
    const double weight = 1.0 / static_cast<double>(std::min(p.visits, config_.position_memory));
    p.position += weight * (position - p.position);
    p.idle = 0.0;
  } else {
    if (count_ == kMaxCandidates) {
      // Full: the new place replaces the least visited one, of those the longest idle.
      std::size_t worst = 0;
      for (std::size_t i = 1; i < count_; ++i) {
        const PlaceState& a = places_[i];
        const PlaceState& w = places_[worst];
        if (a.visits < w.visits || (a.visits == w.visits && a.idle > w.idle)) worst = i;
      }
      remove(worst);
    }
    index = count_++;
    places_[index] = PlaceState{position, 1, 0.0, 0.0, false};
  }
  const std::size_t at = merge_into(index);
  ++revision_;
  return static_cast<int>(at);
}

bool LearnedTargetStore::teach(const Vec3& position) noexcept {
  if (!plausible(position)) return false;
  const int at = record_dwell(position);
  if (at < 0) return false;
  PlaceState& p = places_[static_cast<std::size_t>(at)];
  p.visits = std::max(p.visits, config_.promote_visits);
  refresh(p);
  ++revision_;
  return true;
}

void LearnedTargetStore::clear() noexcept {
  count_ = 0;
  pending_stop_ = PendingStop{};
  ++revision_;
}

void LearnedTargetStore::advance(double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  for (std::size_t i = 0; i < count_;) {
    PlaceState& p = places_[i];
    p.idle += dt;
    if (p.idle > config_.forget_time) {
      remove(i);
      ++revision_;
      continue;
    }
    refresh(p);
    ++i;
  }
}

std::size_t LearnedTargetStore::candidates(std::span<Vec3> out) const noexcept {
  std::size_t n = 0;
  for (std::size_t i = 0; i < count_ && n < out.size(); ++i)
    if (places_[i].promoted) out[n++] = places_[i].position;
  return n;
}

std::size_t LearnedTargetStore::num_candidates() const noexcept {
  std::size_t n = 0;
  for (std::size_t i = 0; i < count_; ++i) n += places_[i].promoted ? 1 : 0;
  return n;
}

}  // namespace sharc
