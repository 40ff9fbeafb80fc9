#pragma once
//! A progress bar for long command-line runs, drawn on stderr only when stderr is a terminal and only
//! once the run has taken longer than a moment, so logs and short runs stay clean.

#include <chrono>
#include <cstddef>
#include <string>

namespace sharc::learn {

class ProgressBar {
 public:
  //! `total` steps; `label` is printed before the bar. `enabled` false never draws.
  ProgressBar(std::string label, std::size_t total, bool enabled = true);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar();

  //! Sets the number of steps done and an optional short status (e.g. "val acc 97.1%").
  void update(std::size_t done, const std::string& status = {});
  //! Clears the bar's line (called by the destructor).
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace sharc::learn
