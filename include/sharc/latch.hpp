#pragma once
//! The safety latch: the holds that outlast their cause (start-up, a stale sensor, an overload, a robot
//! that does not follow its command) and the release check that ends them all: the operator's force at
//! most safety.release_force for safety.release_time. A hold for invalid input or for taring alone ends
//! with its cause. Stage "supervise" of Controller::update.

#include "sharc/safety.hpp"
#include "sharc/status.hpp"

#include <array>
#include <cstddef>
#include <limits>

namespace sharc {

//! What the checks before it found this cycle.
struct Findings {
  bool invalid_input = false;   //!< non-finite or out-of-range input
  bool stale = false;           //!< the wrench sample is older than safety.stale_timeout
  bool taring = false;          //!< the preprocessor is estimating the sensor bias
  double force = 0.0;           //!< the measured force (filtered, before the deadband) [N]; fresh samples only
  double tracking_error = 0.0;  //!< distance of the measured position from the command's trail [m]
};

//! The tracking check's reference: the path the command X_c took over the last safety.tracking_lag
//! seconds. A robot whose driver delays the command by up to that lag is somewhere on it (plus its
//! ripple); one that stopped following (blocked, in collision, its driver dead) falls off it once the
//! command has moved on. Fixed-size: points a lag/(kPoints - 2) apart, joined by segments.
class CommandTrail {
 public:
  static constexpr std::size_t kPoints = 64;

  explicit CommandTrail(double lag) noexcept : lag_(lag), spacing_(lag / static_cast<double>(kPoints - 2)) {}
  //! Forgets the trail: the command is at `x_c` [m].
  void reset(const Vec3& x_c) noexcept;
  //! Advances by `dt` [s] with `x_c` the command the robot was last sent; returns the distance [m] of
  //! `x_measured` from the trail (with lag 0: from `x_c`).
  [[nodiscard]] double update(double dt, const Vec3& x_measured, const Vec3& x_c) noexcept;

  //! The segments, one per slot of the ring, one array per coordinate so that a vector kernel reads
  //! them as lanes: slot i runs from its point a to b, the next point (the newest: to X_c), held as
  //! a and b - a with |b - a|^2, which change only when b does; `off` is added to a slot's squared
  //! distance: 0 on the trail, +inf for a free slot.
  struct Segments {
    std::array<double, kPoints> ax{}, ay{}, az{}, abx{}, aby{}, abz{}, len2{}, off{};
  };
  static constexpr double kFree = std::numeric_limits<double>::infinity();

 private:
  [[nodiscard]] std::size_t index(std::size_t k) const noexcept { return (first_ + k) % kPoints; }
  void set_start(std::size_t slot, const Vec3& p) noexcept;
  void set_end(std::size_t slot, const Vec3& p) noexcept;

  double lag_, spacing_;
  double clock_ = 0.0;  //!< [s] since reset
  Segments segments_{};
  std::array<double, kPoints> stamps_{};  //!< clock_ when each point was recorded [s]
  std::size_t first_ = 0, count_ = 0;     //!< the oldest point, and how many are held
};

class SafetyLatch {
 public:
  explicit SafetyLatch(const SafetyConfig& config) noexcept : config_(config) {}

  //! Start-up: latched until the release check passes.
  void reset() noexcept {
    latch_ = Latch::AwaitingRelease;
    release_elapsed_ = 0.0;
  }
  //! After a tare: the new zero is checked like the first one.
  void await_release() noexcept {
    if (latch_ == Latch::None) latch_ = Latch::AwaitingRelease;
    release_elapsed_ = 0.0;
  }
  //! One cycle. Returns the status (Ok when nothing holds); `tripped` says which latch was newly set this
  //! cycle (None if none) and `released` whether a latch ended this cycle.
  Status supervise(double dt, const Findings& f, Latch& tripped, bool& released) noexcept;

  [[nodiscard]] Latch latch() const noexcept { return latch_; }
  //! [s] the force has stayed at most safety.release_force (0 when nothing is latched).
  [[nodiscard]] double release_elapsed() const noexcept { return latch_ == Latch::None ? 0.0 : release_elapsed_; }

 private:
  SafetyConfig config_;
  Latch latch_ = Latch::AwaitingRelease;
  double release_elapsed_ = 0.0;
};

}  // namespace sharc
