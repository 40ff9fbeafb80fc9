#pragma once
//! A terminal progress bar on stderr for long runs. Silent when stderr is not a terminal (CI logs,
//! pipes) unless forced, so logs stay readable.

#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace sharc::io {

class ProgressBar {
 public:
  ProgressBar(std::string label, long total, bool enabled = ::isatty(2) != 0)
      : label_(std::move(label)), total_(total > 0 ? total : 1), enabled_(enabled),
        start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() { finish(); }

  //! Sets the progress to `done` of `total`; redraws at most ~10 times per second.
  void update(long done, const std::string& note = {}) {
    if (!enabled_ || finished_) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    const double frac = static_cast<double>(done) / static_cast<double>(total_);
    const int width = 30;
    const int filled = static_cast<int>(frac * width);
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r%s [%-*s] %3d%% %5.1fs %s", label_.c_str(), width,
                 std::string(static_cast<std::size_t>(filled), '#').c_str(), static_cast<int>(frac * 100), elapsed,
                 note.c_str());
    std::fflush(stderr);
  }
  void finish() {
    if (!enabled_ || finished_) return;
    update(total_);
    std::fputc('\n', stderr);
    finished_ = true;
  }

 private:
  std::string label_;
  long total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace sharc::io
