#pragma once
//! What the learning sub-commands (evaluate, cv) share: the --splice option, the --dt rule, the printed
//! stream figures.

#include "io/error.hpp"
#include "learn/dataset.hpp"
#include "learn/stream.hpp"
#include "learn/trainer.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace sharc::cli {

//! Everything time-based (posterior filter, direction memory, latency, splicing) runs on the t column
//! or the row period given with --dt: data with neither is refused rather than streamed at a guess.
inline void require_time_base(const learn::Dataset& d, double dt) {
  if (!d.has_time() && !(dt > 0.0))
    throw io::InputError(d.file, 0, 0, "has no t column: give the row period with --dt [s] (the lab recordings: 0.01)");
}

inline void print_recall(const learn::Confusion& c) {
  std::printf("recall:");
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.row_total(k) == 0) std::printf(" %s -", c.labels()[k].c_str());
    else std::printf(" %s %.2f%%", c.labels()[k].c_str(), 100.0 * c.recall(k));
  }
  std::printf("\n");
}

//! Parses "1-3" (seconds) into min and max; InputError naming the option otherwise.
inline learn::SpliceOptions parse_splice(const std::string& text, std::uint64_t seed) {
  learn::SpliceOptions s;
  s.seed = seed;
  char* end = nullptr;
  s.min_s = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '-') throw io::InputError("--splice", 0, 0, "'" + text + "': expected MIN-MAX [s], e.g. 1-3");
  const char* second = end + 1;
  s.max_s = std::strtod(second, &end);
  if (end == second || *end != '\0' || !(std::isfinite(s.min_s) && std::isfinite(s.max_s) && s.min_s > 0.0 &&
                                         s.max_s >= s.min_s && s.max_s <= 3600.0))
    throw io::InputError("--splice", 0, 0, "'" + text + "': expected 0 < MIN <= MAX <= 3600 [s], e.g. 1-3");
  return s;
}

inline void print_stream_report(const char* title, const learn::StreamReport& r, bool per_sample) {
  if (per_sample) {
    std::printf("per sample: accuracy %.2f%%, balanced accuracy %.2f%%\n", 100.0 * r.per_sample.accuracy(),
                100.0 * r.per_sample.balanced_accuracy());
    std::printf("%s", r.per_sample.format().c_str());
    print_recall(r.per_sample);
    std::printf("\n");
  }
  std::printf("%s: accuracy %.2f%%, balanced accuracy %.2f%%\n", title, 100.0 * r.streamed.accuracy(),
              100.0 * r.streamed.balanced_accuracy());
  std::printf("%s", r.streamed.format().c_str());
  print_recall(r.streamed);
  std::printf("ECE %.3f; decision latency p50 %.2f s, p90 %.2f s (%zu class changes, %zu not recognised before "
              "the next); mode switches %.1f per minute (true classes: %.1f) over %.1f s\n",
              r.ece(), r.latency_quantile(0.5), r.latency_quantile(0.9), r.latencies.size(), r.missed,
              r.mode_switches_per_minute(), r.true_mode_switches_per_minute(), r.seconds);
  std::printf("streamed accuracy by time since the class changed:");
  for (std::size_t b = 0; b < r.since_change_rows.size(); ++b) {
    const double from = b == 0 ? 0.0 : learn::StreamReport::kSinceChangeEdges[b - 1];
    if (b < learn::StreamReport::kSinceChangeEdges.size())
      std::printf("%s %.1f-%.1f s %.1f%%", b == 0 ? "" : ",", from, learn::StreamReport::kSinceChangeEdges[b],
                  100.0 * r.since_change_accuracy(b));
    else
      std::printf(", >= %.1f s %.1f%%", from, 100.0 * r.since_change_accuracy(b));
    std::printf(" (%.0f rows)", r.since_change_rows[b]);
  }
  std::printf("\n");
}

//! "paper" or "memory" (learn::Arch); InputError naming --arch otherwise.
inline learn::Arch parse_arch(const std::string& text) {
  if (text == "paper") return learn::Arch::Paper;
  if (text == "memory") return learn::Arch::Memory;
  throw io::InputError("--arch", 0, 0, "'" + text + "': expected paper (3-25-C on the three features) or memory "
                                       "(the three features and the direction memory, the default)");
}

//! --features: "paper" (the paper's three, with the direction memory for --arch memory) or "rich" (true:
//! kRichInputNames, the memory recogniser's inputs and the online motion cues); InputError otherwise.
inline bool parse_features(const std::string& text) {
  if (text == "paper") return false;
  if (text == "rich") return true;
  throw io::InputError("--features", 0, 0, "'" + text + "': expected paper (the paper's three features, the default) "
                                           "or rich (and the force rate, commanded velocity and push age)");
}
//! The rich inputs extend the memory recogniser's: --arch paper --features rich is refused.
inline void apply_features(bool rich, learn::TrainOptions& train) {
  if (rich && !train.direction_memory)
    throw io::InputError("--features", 0, 0, "rich reads the direction memory too: use it with --arch memory");
  train.rich_inputs = rich;
}

//! Parses "25" or "32,16" into hidden layer widths; InputError naming the option otherwise.
inline std::vector<int> parse_hidden(const std::string& text) {
  std::vector<int> widths;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 1 || v > 4096)
      throw io::InputError("--hidden", 0, 0, "'" + text + "': expected comma-separated widths in [1, 4096]");
    widths.push_back(static_cast<int>(v));
    at = comma + 1;
  }
  if (widths.empty() || widths.size() > 8) throw io::InputError("--hidden", 0, 0, "expected 1 to 8 hidden layer widths");
  return widths;
}

}  // namespace sharc::cli
