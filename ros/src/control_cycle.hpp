#pragma once
//! One cycle of sharc_node's control loop, without the clock and without ROS, so that it can be
//! tested deterministically (time is an argument) and shown to be allocation-free.
//!
//! Producers (the ROS callbacks, one thread) fill `pose_in`, `wrench_in`, `candidates_in` and the
//! request atomics; the loop thread calls step(), which is the only code touching the Controller.

#include "snapshot.hpp"
#include "triple_buffer.hpp"

#include "sharc/controller.hpp"

#include <algorithm>
#include <atomic>
#include <climits>
#include <optional>
#include <span>

namespace sharc::ros1 {

class ControlCycle {
 public:
  static constexpr int kNoRequest = INT_MIN;
  static constexpr double kNeverAge = 1e9;  //!< "age" of a sample that never arrived [s] (finite: the core checks)

  ControlCycle(const ControllerConfig& config, std::optional<MlpModel> model)
      : watchdog_s_(config.safety.stale_timeout), controller_(config, std::move(model)) {
    snap_.shared_enabled = controller_.shared_enabled();
  }

  // ---- producer side -----------------------------------------------------------------------------
  TripleBuffer<PoseSample> pose_in;
  TripleBuffer<WrenchSample> wrench_in;
  TripleBuffer<CandidateList> candidates_in;
  std::atomic<int> shared_request{-1};        //!< 0 passive, 1 shared, -1 none
  std::atomic<bool> tare_request{false};
  std::atomic<int> select_request{kNoRequest};  //!< candidate index, -1 clears

  // ---- loop side ---------------------------------------------------------------------------------
  //! Runs one cycle at monotonic time `now_ns` (wall-clock `wall_ns` for the stamp); `loop` carries the
  //! clock's statistics into the snapshot. Without a pose yet the controller is not run (nothing to
  //! command). The age of the newest wrench and pose goes to the core as Input::sample_age, so past
  //! the watchdog timeout the core holds (Status::StaleSensor). noexcept, allocation-free.
  const CycleSnapshot& step(std::int64_t now_ns, std::int64_t wall_ns, const LoopStats& loop) noexcept {
    CycleSnapshot& snap = snap_;
    snap.loop = loop;
    ++snap.cycle;
    snap.stamp_wall_ns = wall_ns;
    apply_requests();
    pose_in.update();
    wrench_in.update();
    const PoseSample& pose = pose_in.front();
    const WrenchSample& wrench = wrench_in.front();
    snap.pose_age_s = pose.valid ? ns_to_s(now_ns - pose.received_ns) : kNeverAge;
    snap.wrench_age_s = wrench.valid ? ns_to_s(now_ns - wrench.received_ns) : kNeverAge;
    snap.watchdog = snap.pose_age_s > watchdog_s_ || snap.wrench_age_s > watchdog_s_;
    snap.have_state = pose.valid;
    if (pose.valid) {
      // The first cycle after start (or after a gap the clock skipped) still gets a finite dt; the
      // core rejects dt above safety.max_dt as invalid input and holds.
      input_.dt = last_ns_ > 0 ? ns_to_s(now_ns - last_ns_) : controller_.config().period;
      input_.pose_measured = pose.pose_base;
      input_.wrench_sensor = wrench.valid ? wrench.wrench_sensor : Wrench{};
      // One age for both streams: a stale pose is as unsafe to act on as a stale wrench.
      input_.sample_age = std::max(snap.pose_age_s, snap.wrench_age_s);
      controller_.update(input_, output_);
      copy_output(output_, snap);
      last_ns_ = now_ns;
    }
    snap.shared_enabled = controller_.shared_enabled();
    return snap;
  }

  [[nodiscard]] double watchdog_timeout() const noexcept { return watchdog_s_; }
  [[nodiscard]] const Controller& controller() const noexcept { return controller_; }

 private:
  static double ns_to_s(std::int64_t ns) noexcept { return static_cast<double>(ns) * 1e-9; }

  void apply_requests() noexcept {
    if (const int s = shared_request.exchange(-1); s >= 0) controller_.set_shared_enabled(s == 1);
    if (tare_request.exchange(false)) controller_.request_tare();
    if (const int sel = select_request.exchange(kNoRequest); sel != kNoRequest) {
      if (sel < 0) {
        controller_.clear_target();
      } else if (!controller_.select_target(sel)) {
        ++snap_.rejected_requests;
      }
    }
    if (candidates_in.update()) {
      const CandidateList& c = candidates_in.front();
      if (!controller_.set_candidates(std::span<const Vec3>(c.positions_base.data(), c.count)))
        ++snap_.rejected_requests;
    }
  }

  double watchdog_s_;
  Controller controller_;
  Input input_{};
  Output output_{};
  CycleSnapshot snap_{};  // persistent: sticky fields (last reached target) survive cycles
  std::int64_t last_ns_ = 0;
};

}  // namespace sharc::ros1
