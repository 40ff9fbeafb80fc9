#pragma once
//! What crosses the thread boundaries of sharc_node, as fixed-size values (so a copy never allocates):
//! the ROS callbacks' samples going into the control loop, and the loop's per-cycle output going to
//! the publishing thread.

#include "input_checks.hpp"

#include "sharc/controller.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace sharc::ros1 {

//! Candidate targets the node can hold: the core's capacity.
using sharc::kMaxCandidates;

//! A measured pose or wrench as received: its arrival time on the monotonic clock, its header stamp
//! relative to the node's wall clock, and the node's verdict on it (input_checks.hpp).
struct SampleInfo {
  std::int64_t received_ns = 0;  //!< monotonic_ns() at arrival
  std::int64_t lag_ns = 0;       //!< wall clock at arrival - header.stamp (0: stamp unset)
  bool valid = false;            //!< false until the first message
  FaultText fault{};             //!< non-empty: refused (frame, stamp, value, reach); the core holds
};
struct PoseSample {
  Pose pose_base{};
  SampleInfo info{};
};
struct WrenchSample {
  Wrench wrench_sensor{};
  SampleInfo info{};
};

//! A run-time replacement of the candidate targets (base frame [m]).
struct CandidateList {
  std::array<Vec3, kMaxCandidates> positions_base{};
  std::size_t count = 0;
};

//! One candidate as the loop saw it this cycle (for the markers and the status).
struct CandidateSnapshot {
  Vec3 position_base{Vec3::Zero()};
  Vec3 path_start_base{Vec3::Zero()};  //!< virtual path: decision start -> candidate
  Posteriors posteriors{};
  Features features{};
  Behaviour behaviour = Behaviour::None;
  double belief = 0.0;                 //!< P(the operator heads for it)
  bool selectable = false;
  bool selected = false;
  bool learned = false;                //!< a learned place (targets.source learned or both), not a given one
};

//! Timing of the control loop since start.
struct LoopStats {
  std::uint64_t missed_deadlines = 0;
  std::int64_t lateness_ns = 0;      //!< wake-up latency of this cycle
  std::int64_t max_lateness_ns = 0;
  std::int64_t dt_ns = 0;            //!< measured time since the previous cycle
};

//! What the loop is waiting for before it commands (nothing once it does).
enum class WaitingFor : std::uint8_t {
  Nothing = 0,
  PoseAndWrench,  //!< neither has arrived
  Pose,           //!< the first pose
  Wrench,         //!< the first wrench
  ValidInput,     //!< both arrived, but the controller refused them (InvalidInput): not initialised
};
[[nodiscard]] constexpr std::string_view to_string(WaitingFor w) noexcept {
  switch (w) {
    case WaitingFor::Nothing: return "";
    case WaitingFor::PoseAndWrench: return "a pose and a wrench";
    case WaitingFor::Pose: return "the first pose";
    case WaitingFor::Wrench: return "the first wrench";
    case WaitingFor::ValidInput: return "a valid pose and wrench";
  }
  return "";
}

//! Run-time requests the loop can refuse, and why.
enum class RequestKind : std::uint8_t { None = 0, SelectTarget, Candidates, Tare };
enum class Refusal : std::uint8_t {
  None = 0,
  NoSuchCandidate,   //!< select_target: index >= number of candidates
  ControllerRefused, //!< set_candidates: refused by the core (capacity, a coordinate beyond 1 km)
  ForceAboveRelease, //!< tare: the measured force is above safety.release_force
  NotCommanding,     //!< tare: the controller has not started
};
[[nodiscard]] constexpr std::string_view to_string(RequestKind k) noexcept {
  switch (k) {
    case RequestKind::None: return "none";
    case RequestKind::SelectTarget: return "select_target";
    case RequestKind::Candidates: return "candidates";
    case RequestKind::Tare: return "tare";
  }
  return "unknown";
}
struct RefusedRequest {
  RequestKind kind = RequestKind::None;
  Refusal reason = Refusal::None;
  int value = 0;                 //!< the index asked for, or the number of candidates sent
  std::size_t candidates = 0;    //!< candidates the controller had
  double force_N = 0.0;          //!< measured force at a refused tare
};

//! Everything the publishing thread needs from one control cycle: the controller's Output (every field
//! of its table, so that ~status can show each one) and the node's own state. The Output's span of
//! candidates points into the controller, which the loop goes on updating: it is left empty here, and
//! the candidates are copied into `candidate_copies`.
struct CycleSnapshot : Output {
  std::uint64_t cycle = 0;
  std::int64_t stamp_wall_ns = 0;    //!< wall-clock time of the cycle (the command's header stamp)
  std::int64_t stamp_monotonic_ns = 0;  //!< the same instant on the monotonic clock (the controller's dt)
  Pose pose_measured_base{};         //!< the newest measured pose the cycle read
  Wrench wrench_sensor{};            //!< the newest raw wrench the cycle read, sensor frame
  bool controller_ran = false;       //!< the controller has run at least once (status is its status)
  bool commanding = false;           //!< the controller started from a valid state: commands are sent
  WaitingFor waiting_for = WaitingFor::PoseAndWrench;
  bool watchdog = false;             //!< wrench (or pose) older than the watchdog timeout: holding
  bool shared_enabled = true;
  double wrench_age_s = 0.0;         //!< age of the newest wrench [s] (large if none yet); never negative
  double pose_age_s = 0.0;           //!< age of the newest pose [s]; never negative
  std::uint64_t negative_ages = 0;   //!< ages computed below zero and clamped (arrival stamps: a race)
  FaultText pose_fault{};            //!< why the newest pose was refused (empty: it was not)
  FaultText wrench_fault{};
  int last_reached_target = -1;      //!< sticky: the last candidate reached, -1 before any
  std::uint64_t rejected_requests = 0;  //!< requests the loop refused (selections, candidate sets, tares)
  std::uint64_t candidate_sets_accepted = 0;
  RefusedRequest last_refused{};
  std::array<CandidateSnapshot, kMaxCandidates> candidate_copies{};
  std::size_t num_candidates = 0;
  LoopStats loop{};
  LiveParameters live{};             //!< the live parameters this cycle used (M, D as far as they came)
  std::array<PlaceState, kMaxCandidates> learned_places{};  //!< the learned places (target_requests.hpp)
  std::size_t num_learned = 0;
};

//! Copies the controller's output into `snap` (the per-cycle part; the caller sets the rest).
inline void copy_output(const Output& out, CycleSnapshot& snap) noexcept {
  static_cast<Output&>(snap) = out;
  snap.candidates = {};
  if (out.reached_target >= 0) snap.last_reached_target = out.reached_target;
  snap.num_candidates = out.candidates.size() < kMaxCandidates ? out.candidates.size() : kMaxCandidates;
  for (std::size_t i = 0; i < snap.num_candidates; ++i) {
    const CandidateState& c = out.candidates[i];
    CandidateSnapshot& s = snap.candidate_copies[i];
    s.position_base = c.position;
    s.path_start_base = c.virtual_path.start;
    s.posteriors = c.classification.posteriors;
    s.features = c.classification.features;
    s.behaviour = c.classification.behaviour;
    s.belief = c.belief;
    s.selectable = c.selectable;
    s.selected = c.selected;
  }
}

}  // namespace sharc::ros1
