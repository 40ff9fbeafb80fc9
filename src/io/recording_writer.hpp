#pragma once
//! Writes a recording (io/recording.hpp) from a control loop without blocking it: the loop hands each
//! cycle's row to a wait-free queue (io/spsc_queue.hpp); a writer thread formats the rows into the
//! step's .part file and, when the loop ends the step, flushes, fsyncs and renames it into place and
//! rewrites recording.yaml (atomically). The loop side (begin, push_row, end_step) is noexcept and
//! allocation-free; when the queue is full a row is dropped and counted, never waited for.

#include "io/recording.hpp"
#include "io/spsc_queue.hpp"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace sharc::io {

class RecordingWriter {
 public:
  //! Creates `dir` (it must not hold a recording already), writes recording.yaml and starts the
  //! writer thread. `capacity`: rows the queue holds (at 1 kHz, 8192 is 8 s of a stalled disk).
  //! Throws InputError naming the directory.
  //! `threaded` false: no thread; drain() writes what is queued (deterministic tests).
  RecordingWriter(std::filesystem::path dir, RecordingInfo info, std::size_t capacity = 8192, bool threaded = true);
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  //! Drains the queue and stops the thread; a step not ended is discarded (its .part removed).
  ~RecordingWriter();

  // ---- the loop (one thread) ----------------------------------------------------------------------
  //! A row of the current step (row[step]); the step begins with its first row. False: dropped (full).
  bool push_row(const RecordingRow& row) noexcept;
  //! The same, the row built in the queue's slot by `fill(RecordingRow&)` (no copy). False: dropped.
  template <class Fill>
  bool push_row_with(Fill&& fill) noexcept {
    if (queue_.free_slots() < 2) return false;  // one slot stays free for end_step()
    const bool pushed = queue_.push_with([&](Item& item) {
      item.kind = Item::Kind::Row;
      fill(item.row);
      item.step = static_cast<int>(item.row[RecordingColumn::step]);
    });
    if (pushed) pushed_.store(pushed_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);  // one producer
    return pushed;
  }
  //! Ends the step of the last rows: `keep` commits it (renamed into place), else it is discarded.
  //! `cycles`: the cycles the loop ran in the step; `dropped`: rows push_row() refused in it. Always
  //! queued: rows leave room for it.
  void end_step(int step, bool keep, std::uint64_t cycles, std::uint64_t dropped) noexcept;

  // ---- any thread ---------------------------------------------------------------------------------
  [[nodiscard]] std::uint64_t rows_written() const noexcept { return rows_written_.load(); }
  [[nodiscard]] std::uint64_t steps_committed() const noexcept { return steps_committed_.load(); }
  //! Empty, or the first write error (the writer then drops what follows).
  [[nodiscard]] std::string error() const;
  //! The completed steps as listed in recording.yaml.
  [[nodiscard]] std::vector<StepSummary> steps() const;
  [[nodiscard]] const std::filesystem::path& dir() const noexcept { return dir_; }
  //! Waits (off the loop) until everything queued so far is written, or `timeout_s` passes.
  bool flush(double timeout_s);
  //! Without a thread: writes everything queued, on the caller's thread.
  void drain();

 private:
  struct Item {
    enum class Kind : std::uint8_t { Row, Commit, Discard } kind = Kind::Row;
    int step = 0;
    std::uint64_t cycles = 0, dropped = 0;
    RecordingRow row{};
  };

  void run();
  void process(const Item& item);
  void write_row(const RecordingRow& row);
  void close_step(const Item& end);
  void discard_open();
  void fail(const std::string& message);

  std::filesystem::path dir_;
  RecordingInfo info_;
  SpscQueue<Item> queue_;
  std::atomic<std::uint64_t> pushed_{0}, processed_{0};

  // Writer thread state.
  std::FILE* file_ = nullptr;
  int open_step_ = -1;
  std::uint64_t open_rows_ = 0, first_cycle_ = 0, last_cycle_ = 0;
  std::string line_;
  std::string first_label_;  //!< the open step's class (its first row's label)

  mutable std::mutex mutex_;  // error_ and steps_ (writer thread <-> readers; never the loop)
  std::string error_;
  std::vector<StepSummary> steps_;
  std::atomic<std::uint64_t> rows_written_{0}, steps_committed_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace sharc::io
