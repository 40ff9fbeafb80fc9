#pragma once
//! The recorder's part in sharc_node's control loop: each cycle's row for the recording writer
//! (io/recording_writer.hpp), labelled with the step and class the recorder (recorder.hpp, on the ROS
//! spinner thread) has set. The two sides share atomics only: the recorder publishes a command word
//! (step, label, whether the step that ends now is kept) and the writer pointer; the loop answers
//! with the command it has acted on, the targets reached and the cycles recorded. on_cycle() is
//! noexcept and allocation-free; ROS-free, so it is tested without a roscore.

#include "io/recording_writer.hpp"
#include "snapshot.hpp"

#include <atomic>
#include <cstdint>

namespace sharc::ros1 {

class RecordingTap {
 public:
  //! What the recorder asks: record step `step` (-1: nothing) labelled `label`; `discard_ended`: the
  //! step that ends with this command is dropped (stopped, not completed). `seq` orders commands.
  struct Command {
    int step = -1;
    int label = 0;
    bool discard_ended = false;
    std::uint32_t seq = 0;
  };

  // ---- the recorder's side -------------------------------------------------------------------------
  //! The writer must outlive its use: detach it (nullptr), wait for acked(), then destroy it.
  void set_writer(io::RecordingWriter* w) noexcept { writer_.store(w, std::memory_order_release); }
  void command(const Command& c) noexcept { command_.store(pack(c), std::memory_order_release); }
  //! The sequence number of the newest command the loop has acted on.
  [[nodiscard]] std::uint32_t acked() const noexcept { return acked_.load(std::memory_order_acquire); }
  [[nodiscard]] std::uint64_t targets_reached() const noexcept { return reached_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t cycles_recorded() const noexcept { return cycles_total_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t rows_dropped() const noexcept { return dropped_total_.load(std::memory_order_relaxed); }
  //! The newest measured position (for the markers; the components may be from adjacent cycles).
  [[nodiscard]] Vec3 position() const noexcept {
    return Vec3(position_[0].load(std::memory_order_relaxed), position_[1].load(std::memory_order_relaxed),
                position_[2].load(std::memory_order_relaxed));
  }

  // ---- the control loop ----------------------------------------------------------------------------
  //! After the cycle: `wrench_base` is the controller's operator_wrench_base().
  void on_cycle(const CycleSnapshot& snap, const Wrench& wrench_base) noexcept {
    for (std::size_t k = 0; k < 3; ++k)
      position_[k].store(snap.pose_measured_base.position[static_cast<Eigen::Index>(k)], std::memory_order_relaxed);
    if (snap.reached_target >= 0) reached_.fetch_add(1, std::memory_order_relaxed);
    const Command c = unpack(command_.load(std::memory_order_acquire));
    io::RecordingWriter* w = writer_.load(std::memory_order_acquire);
    if (step_ >= 0 && c.step != step_) {
      if (w != nullptr) w->end_step(step_, !c.discard_ended, cycles_, dropped_);
      step_ = -1;
    }
    if (w != last_writer_) started_ = false;  // a new recording: its own time origin
    last_writer_ = w;
    if (c.step >= 0 && w != nullptr) {
      if (step_ < 0) {
        step_ = c.step;
        cycles_ = dropped_ = 0;
        if (!started_) t0_ns_ = snap.stamp_monotonic_ns;
        started_ = true;
      }
      io::CycleRecord r;
      r.t = static_cast<double>(snap.stamp_monotonic_ns - t0_ns_) * 1e-9;
      r.cycle = snap.cycle;
      r.step = c.step;
      r.label = c.label;
      r.mode = snap.mode;
      r.behaviour = snap.behaviour;
      r.status = snap.status;
      r.wrench_sensor = snap.wrench_sensor;
      r.wrench_base = wrench_base;
      r.pose_measured_base = snap.pose_measured_base;
      r.pose_command_base = snap.pose_command;
      r.twist_command_base = snap.twist_command;
      const int sel = snap.selected_target;
      if (sel >= 0 && static_cast<std::size_t>(sel) < snap.num_candidates) {
        r.path_start_base = snap.candidate_copies[static_cast<std::size_t>(sel)].path_start_base;
        r.path_goal_base = snap.candidate_copies[static_cast<std::size_t>(sel)].position_base;
      } else {
        r.path_start_base = r.path_goal_base = snap.x_target;
      }
      r.features = snap.features;
      ++cycles_;
      cycles_total_.store(cycles_total_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);  // one writer
      if (!w->push_row_with([&](io::RecordingRow& row) { io::fill_row(r, row); })) {
        ++dropped_;
        dropped_total_.store(dropped_total_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      }
    }
    acked_.store(c.seq, std::memory_order_release);
  }

 private:
  static std::uint64_t pack(const Command& c) noexcept {
    return (static_cast<std::uint64_t>(c.seq) << 32) | (static_cast<std::uint64_t>(c.discard_ended ? 1 : 0) << 31) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.label) & 0x7fu) << 24) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.step + 1)) & 0xffffffu);
  }
  static Command unpack(std::uint64_t v) noexcept {
    Command c;
    c.seq = static_cast<std::uint32_t>(v >> 32);
    c.discard_ended = ((v >> 31) & 1u) != 0;
    c.label = static_cast<int>((v >> 24) & 0x7fu);
    c.step = static_cast<int>(v & 0xffffffu) - 1;
    return c;
  }

  std::atomic<std::uint64_t> command_{pack(Command{})};
  std::atomic<io::RecordingWriter*> writer_{nullptr};
  std::atomic<std::uint32_t> acked_{0};
  std::atomic<std::uint64_t> reached_{0}, cycles_total_{0}, dropped_total_{0};
  std::array<std::atomic<double>, 3> position_{};

  // The loop's own.
  int step_ = -1;
  std::uint64_t cycles_ = 0, dropped_ = 0;
  std::int64_t t0_ns_ = 0;
  bool started_ = false;
  io::RecordingWriter* last_writer_ = nullptr;
};

}  // namespace sharc::ros1
