#pragma once
//! Targets from demonstration: the places an operator keeps going to become candidate targets.
//!
//! - DwellDetector: a stop is the measured end-effector speed below target_learning.dwell_speed for at
//!   least dwell_time, with the hand on or off (a push above dwell_force while the robot stands is a stall
//!   against a limit, not a stop). A cycle that is not Ok ends the stop: a hold is the controller's stop,
//!   not the operator's, and the next stop needs motion first. A stop is a visit to a place once the
//!   robot has left it by turn_distance in a direction that turns by at least turn_angle from the one it
//!   came in: the operator goes elsewhere from a place, and goes on from a pause on the way.
//! - LearnedTargetStore: the dwells clustered online into places (position, visits, confidence). A dwell
//!   within merge_radius of a place horizontally, and merge_height vertically, is a visit to it; a place visited promote_visits times is a candidate;
//!   two places that drift closer than merge_radius merge; a place unvisited for forget_time of operation
//!   is forgotten. Fixed capacity (kMaxCandidates places); it outlives any Controller (a session of
//!   trials, a node restart) and loads from and saves to the `targets:` YAML block (src/io).
//!
//! Both are noexcept and allocation-free after construction. Why each rule: docs/ARCHITECTURE.md.

#include "sharc/parameters.hpp"
#include "sharc/targets.hpp"

#include <array>
#include <cstdint>
#include <span>

namespace sharc {

// name, type, default, unit, bounds, description
#define SHARC_TARGET_LEARNING_PARAMETERS(P)                                                                   \
  P(dwell_speed, double, 0.03, "m/s", above(0.0),                                                           \
    "a dwell: the measured speed (low-passed) stays below this (4.5 mm in dwell_time) ...")                  \
  P(dwell_time, double, 0.15, "s", above(0.0), "... for at least this long")                                \
  P(move_speed, double, 0.05, "m/s", above(0.0),                                                            \
    "a stop counts once: the next needs the speed above this first (at least dwell_speed), or the stop left by turn_distance")            \
  P(speed_filter_time, double, 0.05, "s", at_least(0.0), "time constant of the low-pass on the measured speed") \
  P(dwell_force, double, 20.0, "N", above(0.0),                                                             \
    "a push above this while the robot stands is a stall against a limit, not a dwell")                     \
  P(merge_radius, double, 0.05, "m", above(0.0),                                                            \
    "a dwell this close to a place in the horizontal plane is a visit to it; two places this close merge")   \
  P(merge_height, double, 0.10, "m", above(0.0),                                                            \
    "... and at most this far above or below it (the hand lowers to grasp; a shelf above is another place)") \
  P(turn_distance, double, 0.05, "m", above(0.0),                                                          \
    "a stop's way in is the last this much of the path; its way out, the first this much after it")          \
  P(turn_angle, double, 1.05, "rad", in(0.0, 3.1416),                                                          \
    "a stop is a visit when the way out turns from the way in by at least this, 60 deg (0: every stop)")      \
  P(promote_visits, unsigned, 2u, "", at_least(1.0), "a place visited this often is a selectable candidate") \
  P(position_memory, unsigned, 8u, "", at_least(1.0),                                                       \
    "a place's position is the mean of its last visits, about this many (a moved fixture is followed)")      \
  P(forget_time, double, 900.0, "s", above(0.0),                                                            \
    "a place unvisited for this much operating time (cycles that are Ok) is forgotten")

struct TargetLearningConfig {
  SHARC_PARAMETERS(SHARC_TARGET_LEARNING_PARAMETERS)

  void validate() const;
};

//! A stop not yet left by turn_distance: whether it was a visit is not known yet. It is kept with the
//! places (LearnedTargetStore), so a session that ends at a place counts it when the next one moves on.
struct PendingStop {
  bool valid = false;
  Vec3 position{Vec3::Zero()};  //!< the mean measured position over the stop [m]
  Vec3 way_in{Vec3::Zero()};    //!< DwellDetector's way in when the stop began [m]
};

//! What one cycle of DwellDetector::update() saw.
struct DwellEvents {
  bool stopped = false;  //!< a stop has just lasted dwell_time (the robot stands)
  bool left = false;     //!< the robot has just left a stop by turn_distance ...
  bool visit = false;    //!< ... turning: the stop was a visit (else a pause passed through)
  Vec3 left_position{Vec3::Zero()};  //!< the stop just left: the mean measured position over it [m]
};

//! Dwell detection over the measured motion of one controller.
class DwellDetector {
 public:
  //! Throws ConfigError for an invalid `config`.
  explicit DwellDetector(const TargetLearningConfig& config);

  //! Forgets the stop in progress, the way in and a stop not yet left; the next stop may start at once
  //! (`armed`) or needs motion first.
  void reset(bool armed = true) noexcept;
  //! One cycle with the measured position [m] and the measured force's norm [N]; `ok`: the controller's
  //! status was Ok. A cycle that is not Ok ends a stop in progress, but keeps a stop not yet left.
  DwellEvents update(double dt, const Vec3& position_measured, double force_measured, bool ok) noexcept;

  //! The mean measured position over the last stop [m].
  [[nodiscard]] const Vec3& dwell_position() const noexcept { return dwell_position_; }
  [[nodiscard]] double speed() const noexcept { return speed_; }  //!< low-passed measured speed [m/s]
  [[nodiscard]] double dwell_elapsed() const noexcept { return elapsed_; }  //!< [s] of the stop in progress
  [[nodiscard]] bool dwelling() const noexcept { return !armed_ && speed_ < config_.move_speed && has_previous_; }
  //! A stop that has not been left by turn_distance yet.
  [[nodiscard]] bool leaving() const noexcept { return pending_.valid; }
  [[nodiscard]] const PendingStop& pending_stop() const noexcept { return pending_; }
  //! Goes on from `stop` (a detector of an earlier session) unless a stop of its own is pending.
  void resume(const PendingStop& stop) noexcept;

 private:
  void stop_in_progress_ends() noexcept;

  TargetLearningConfig config_;
  Vec3 previous_{Vec3::Zero()};
  bool has_previous_ = false;
  bool armed_ = true;
  double speed_ = 0.0;
  double elapsed_ = 0.0;
  Vec3 sum_{Vec3::Zero()};
  //! The way in: the path's displacement with each step's share fading by its length over turn_distance,
  //! so it points along about the last turn_distance travelled, whatever the rate.
  Vec3 way_in_{Vec3::Zero()};
  PendingStop pending_;
  Vec3 dwell_position_{Vec3::Zero()};
};

//! A learned place as the store reports it.
struct PlaceState {
  Vec3 position{Vec3::Zero()};  //!< base frame [m]
  unsigned visits = 0;
  double idle = 0.0;            //!< operating time since the last visit [s]
  //! In [0, 1): 1 - 2^-visits, scaled down linearly as the idle time approaches forget_time.
  double confidence = 0.0;
  bool promoted = false;        //!< a selectable candidate (visits >= promote_visits)
};

//! The learned places. Fixed capacity (kMaxCandidates); noexcept and allocation-free after construction.
class LearnedTargetStore {
 public:
  //! Throws ConfigError for an invalid `config`.
  explicit LearnedTargetStore(const TargetLearningConfig& config = {});

  //! Replaces the places; false (nothing changed) for more than kMaxCandidates, a non-finite or absurd
  //! position, no visits or a negative idle time.
  bool load(std::span<const LearnedPlace> places) noexcept;
  //! The places as they would be saved (`out` holds at most kMaxCandidates); returns the count written.
  std::size_t save(std::span<LearnedPlace> out) const noexcept;

  //! A dwell at `position`: a visit to the nearest place within merge_radius, else a new place (when the
  //! store is full, in place of the least visited, longest idle one). Returns the place's index.
  int record_dwell(const Vec3& position) noexcept;
  //! The operator says `position` is a target: a place promoted at once (a visit to a nearby one, which
  //! it then promotes). False for a non-finite or absurd position.
  bool teach(const Vec3& position) noexcept;
  //! Forgets every place, and the stop not yet left.
  void clear() noexcept;
  //! The stop not yet left, as the last controller's detector saw it.
  [[nodiscard]] const PendingStop& pending_stop() const noexcept { return pending_stop_; }
  void keep_pending_stop(const PendingStop& stop) noexcept { pending_stop_ = stop; }
  //! Operating time passes: idle times grow, places idle beyond forget_time are forgotten.
  void advance(double dt) noexcept;

  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] std::span<const PlaceState> places() const noexcept { return {places_.data(), count_}; }
  //! The promoted places' positions, in store order, into `out`; returns the count written.
  std::size_t candidates(std::span<Vec3> out) const noexcept;
  [[nodiscard]] std::size_t num_candidates() const noexcept;
  //! Changes whenever the candidates (their set or a position) change: readers refresh on a new value.
  [[nodiscard]] std::uint64_t revision() const noexcept { return revision_; }
  [[nodiscard]] const TargetLearningConfig& config() const noexcept { return config_; }

 private:
  void remove(std::size_t index) noexcept;
  std::size_t merge_into(std::size_t index) noexcept;  //!< returns the merged place's index
  void refresh(PlaceState& p) const noexcept;
  //! max(horizontal / merge_radius, vertical / merge_height): at most 1 is the same place.
  [[nodiscard]] double separation(const Vec3& a, const Vec3& b) const noexcept;
  [[nodiscard]] int nearest(const Vec3& position) const noexcept;

  TargetLearningConfig config_;
  std::array<PlaceState, kMaxCandidates> places_{};
  std::size_t count_ = 0;
  std::uint64_t revision_ = 0;
  PendingStop pending_stop_;
};

}  // namespace sharc
