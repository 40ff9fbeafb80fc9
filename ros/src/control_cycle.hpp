#pragma once
//! One cycle of sharc_node's control loop, without the clock and without ROS, so that it can be
//! tested deterministically (the clock is an argument) and shown to be allocation-free.
//!
//! Producers (the ROS callbacks, one thread) fill `pose_in`, `wrench_in`, `candidates_in` and the
//! request atomics; the loop thread calls step(), which is the only code touching the Controller.

#include "input_checks.hpp"
#include "snapshot.hpp"
#include "target_requests.hpp"
#include "triple_buffer.hpp"

#include "sharc/controller.hpp"

#include <algorithm>
#include <atomic>
#include <climits>
#include <limits>
#include <optional>
#include <span>

namespace sharc::ros1 {

//! The time of one cycle: the monotonic clock (ages, dt) and the wall clock (the command's stamp).
struct CycleTime {
  std::int64_t monotonic_ns = 0;
  std::int64_t wall_ns = 0;
};

//! The loop's answer to a tare request (std_srvs/Trigger waits for it).
enum class TareReply : std::uint8_t { Accepted = 0, RefusedForce, RefusedNotCommanding };

class ControlCycle {
 public:
  static constexpr int kNoRequest = INT_MIN;
  static constexpr double kNeverAge = 1e9;  //!< "age" of a sample that never arrived [s] (finite: the core checks)

  ControlCycle(const ControllerConfig& config, std::optional<MlpModel> model,
               StampPolicy stamps = StampPolicy::Arrival)
      : watchdog_s_(config.safety.stale_timeout), stamps_(stamps), controller_(config, std::move(model)) {
    snap_.shared_enabled = controller_.shared_enabled();
    snap_.live = controller_.live();
  }

  // ---- producer side -----------------------------------------------------------------------------
  TripleBuffer<PoseSample> pose_in;
  TripleBuffer<WrenchSample> wrench_in;
  TripleBuffer<CandidateList> candidates_in;
  std::atomic<int> shared_request{-1};          //!< 0 passive, 1 shared, -1 none
  std::atomic<int> select_request{kNoRequest};  //!< candidate index, -1 clears
  //! Tare: the requester stores a new sequence number; the loop answers in tare_reply* and then
  //! stores the same number in tare_reply_seq (release), which the requester waits for.
  std::atomic<std::uint32_t> tare_request{0};
  std::atomic<std::uint32_t> tare_reply_seq{0};
  std::atomic<TareReply> tare_reply{TareReply::Accepted};
  std::atomic<double> tare_reply_force_N{0.0};
  TargetRequests targets;  //!< teach, forget, save (the target services)

  //! Live parameters, from any thread but the loop's (Controller::stage_live: validated there, taken in
  //! at the top of the next cycle).
  template <class Change>
  std::string stage_live(Change&& change) {
    return controller_.stage_live(std::forward<Change>(change));
  }
  [[nodiscard]] LiveParameters live_accepted() const { return controller_.live_accepted(); }

  // ---- loop side ---------------------------------------------------------------------------------
  //! Runs one cycle. `now()` returns the CycleTime and is called *after* the newest samples are taken,
  //! so an arrival is never later than the time its age is measured at (reading the clock first would let a
  //! sample arriving in between have a negative age, which the core refuses). `loop` carries
  //! the clock's statistics into the snapshot.
  //!
  //! Start-up gate: the controller runs only once both a pose and a wrench have arrived, and nothing is
  //! commanded (snapshot.commanding) until it has returned a status other than InvalidInput, i.e. it
  //! has initialised at a valid measured pose; from then on every output is a command (a hold too).
  //! A sample the node refused (its `fault`) reaches the core as an invalid input: it holds, or does
  //! not start. The ages of the newest pose and wrench go to the core as one Input::sample_age, so past
  //! the watchdog timeout it holds (Status::StaleSensor). noexcept, allocation-free.
  template <typename Now>
  const CycleSnapshot& step(Now&& now, const LoopStats& loop) noexcept {
    CycleSnapshot& snap = snap_;
    snap.loop = loop;
    ++snap.cycle;
    apply_requests();
    pose_in.update();
    wrench_in.update();
    const CycleTime t = now();
    snap.stamp_wall_ns = t.wall_ns;
    snap.stamp_monotonic_ns = t.monotonic_ns;
    const PoseSample& pose = pose_in.front();
    const WrenchSample& wrench = wrench_in.front();
    snap.pose_measured_base = pose.pose_base;
    snap.wrench_sensor = wrench.wrench_sensor;
    snap.pose_age_s = age_s(pose.info, t.monotonic_ns);
    snap.wrench_age_s = age_s(wrench.info, t.monotonic_ns);
    snap.watchdog = snap.pose_age_s > watchdog_s_ || snap.wrench_age_s > watchdog_s_;
    snap.pose_fault = pose.info.fault;
    snap.wrench_fault = wrench.info.fault;
    const bool refused = !empty(pose.info.fault) || !empty(wrench.info.fault);
    if (pose.info.valid && wrench.info.valid) {
      // The first cycle still gets a finite dt; the core rejects dt above safety.max_dt (a stalled
      // loop) as invalid input and holds.
      input_.dt = last_ns_ > 0 ? ns_to_s(t.monotonic_ns - last_ns_) : controller_.config().period;
      input_.pose_measured = pose.pose_base;
      input_.wrench_sensor = wrench.wrench_sensor;
      // One age for both streams: a stale pose is as unsafe to act on as a stale wrench. A refused
      // sample is not a time the core can trust: NaN makes it an invalid input (hold, or no start).
      input_.sample_age = refused ? std::numeric_limits<double>::quiet_NaN()
                                  : std::max(snap.pose_age_s, snap.wrench_age_s);
      const Status status = controller_.update(input_, output_);
      if (status != Status::InvalidInput) started_ = true;
      copy_output(output_, snap);
      copy_learned(controller_, snap);
      snap.live = controller_.live();
      snap.controller_ran = true;
      last_ns_ = t.monotonic_ns;
    }
    snap.commanding = started_;
    snap.waiting_for = started_                                 ? WaitingFor::Nothing
                       : pose.info.valid && wrench.info.valid   ? WaitingFor::ValidInput
                       : pose.info.valid                        ? WaitingFor::Wrench
                       : wrench.info.valid                      ? WaitingFor::Pose
                                                                : WaitingFor::PoseAndWrench;
    snap.shared_enabled = controller_.shared_enabled();
    return snap;
  }

  [[nodiscard]] double watchdog_timeout() const noexcept { return watchdog_s_; }
  [[nodiscard]] const Controller& controller() const noexcept { return controller_; }

 private:
  static double ns_to_s(std::int64_t ns) noexcept { return static_cast<double>(ns) * 1e-9; }

  // Age of a sample now: since its arrival, or (sensor stamps) since its stamp. Never negative: a
  // negative value is clamped and counted (with arrival times it cannot happen, see step()).
  double age_s(const SampleInfo& s, std::int64_t now_ns) noexcept {
    if (!s.valid) return kNeverAge;
    std::int64_t age_ns = now_ns - s.received_ns;
    if (stamps_ == StampPolicy::Sensor) age_ns += s.lag_ns;
    if (age_ns < 0) {
      ++snap_.negative_ages;
      age_ns = 0;
    }
    return ns_to_s(age_ns);
  }

  void refuse(RequestKind kind, Refusal reason, int value, double force_N = 0.0) noexcept {
    ++snap_.rejected_requests;
    snap_.last_refused = RefusedRequest{kind, reason, value, controller_.candidates().size(), force_N};
  }

  void apply_requests() noexcept {
    if (const int s = shared_request.exchange(-1); s >= 0) controller_.set_shared_enabled(s == 1);
    if (const std::uint32_t seq = tare_request.load(std::memory_order_acquire); seq != tare_handled_) {
      tare_handled_ = seq;
      const double force_N = output_.force_measured_base.norm();
      TareReply reply = TareReply::Accepted;
      if (!started_) {
        reply = TareReply::RefusedNotCommanding;
        refuse(RequestKind::Tare, Refusal::NotCommanding, 0);
      } else if (!controller_.request_tare()) {
        reply = TareReply::RefusedForce;
        refuse(RequestKind::Tare, Refusal::ForceAboveRelease, 0, force_N);
      }
      tare_reply.store(reply, std::memory_order_relaxed);
      tare_reply_force_N.store(force_N, std::memory_order_relaxed);
      tare_reply_seq.store(seq, std::memory_order_release);
    }
    if (const int sel = select_request.exchange(kNoRequest); sel != kNoRequest) {
      if (sel < 0) {
        controller_.clear_target();
      } else if (!controller_.select_target(sel)) {
        refuse(RequestKind::SelectTarget, Refusal::NoSuchCandidate, sel);
      }
    }
    targets.apply(controller_, started_, input_.pose_measured.position);
    if (candidates_in.update()) {
      const CandidateList& c = candidates_in.front();
      if (controller_.set_candidates(std::span<const Vec3>(c.positions_base.data(), c.count))) {
        ++snap_.candidate_sets_accepted;
      } else {
        refuse(RequestKind::Candidates, Refusal::ControllerRefused, static_cast<int>(c.count));
      }
    }
  }

  double watchdog_s_;
  StampPolicy stamps_;
  Controller controller_;
  Input input_{};
  Output output_{};
  CycleSnapshot snap_{};  // persistent: sticky fields (last reached target, counters) survive cycles
  std::int64_t last_ns_ = 0;
  bool started_ = false;
  std::uint32_t tare_handled_ = 0;
};

}  // namespace sharc::ros1
