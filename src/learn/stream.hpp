#pragma once
//! A dataset as the controller sees it: rows in order, in time. The time step of each row (the `t`
//! column, or the row period given with --dt), where a new stream starts, the model inputs that need
//! history (the direction memory), spliced streams whose class changes every few seconds, and the
//! streamed evaluation: per sample, through the posterior filter, calibration (ECE), decision latency,
//! mode switches.

#include "learn/dataset.hpp"
#include "learn/metrics.hpp"
#include "sharc/intention.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace sharc::learn {

//! Throws std::invalid_argument when `data` has no t column and options.default_dt is not > 0.
void require_time_base(const Dataset& data, const StreamOptions& options);

//! Per row: the time step since the previous row [s] (default_dt at a restart), and whether a new
//! stream starts there.
struct StreamSteps {
  std::vector<double> dt;
  std::vector<char> restart;
};
[[nodiscard]] StreamSteps stream_steps(const Dataset& data, const StreamOptions& options);

//! True if `model` reads the direction memory (its feature_names are kMemoryInputNames).
[[nodiscard]] bool reads_memory(const MlpModel& model) noexcept;

//! Every row's model inputs (n x kNumMemoryInputs with the memory, else the features themselves),
//! computed in order as the controller computes them (IntentionEstimator::prepare_inputs), the memory
//! restarting with each stream.
[[nodiscard]] Eigen::MatrixXd model_inputs(const Dataset& data, bool memory, const DirectionMemoryConfig& config,
                                           const StreamOptions& options);
//! The same for any layout: n x num_inputs(layout). The rich inputs come from the rows' motion columns
//! through the controller's own advance_force_history() and write_rich_inputs(). The controller advances
//! that history every cycle, zero force included, and the rows hold only the cycles with a force: a step
//! longer than 1.5 row periods (the data's median step) is advanced as zero force for the missing time,
//! then the row's force over one period; the history restarts only at the first row, a new user or a
//! step <= 0 (the memory keeps the streams' restarts). io::InputError when the data has no motion columns.
[[nodiscard]] Eigen::MatrixXd model_inputs(const Dataset& data, InputLayout layout, const DirectionMemoryConfig& config,
                                           const StreamOptions& options);
//! The layout of `model`'s inputs (model files are checked at load, so it is one of the three).
[[nodiscard]] InputLayout input_layout(const MlpModel& model) noexcept;
//! Throws io::InputError naming `data`'s file when `layout` is Rich and `data` has no motion columns.
void require_inputs(const Dataset& data, InputLayout layout);

//! The spliced stream: each class's rows, in runs of one stream (no restart inside), are cut into
//! chunks of a duration drawn uniformly in [min_s, max_s] (a remainder shorter than min_s joins the
//! chunk before it), and all chunks are shuffled, so the class changes every min_s-max_s as it does in
//! a task. Seeded (xoshiro256**: the same stream on every machine). The result has a continuous t
//! column (the rows' own steps, default_dt across a junction, 0 at the first row) and no user column.
struct SpliceOptions {
  double min_s = 1.0;
  double max_s = 3.0;
  std::uint64_t seed = 1;
};
[[nodiscard]] Dataset splice(const Dataset& data, const SpliceOptions& splice, const StreamOptions& options);

//! Figures of one stream (or of several, pooled with add()).
struct StreamReport {
  explicit StreamReport(const std::vector<std::string>& labels);

  Confusion per_sample;  //!< argmax of the unfiltered posteriors
  Confusion streamed;    //!< argmax of the filtered posteriors: what the controller acts on
  //! Decision latency of every class change: time from the first row of the new class to the first
  //! row whose streamed decision is that class [s]; a change never recognised before the next one
  //! counts with the time until then (a lower bound) and in `missed`.
  std::vector<double> latencies;
  std::size_t missed = 0;
  //! Calibration of the filtered posteriors: confidence (largest posterior) and correctness summed
  //! per bin of 1/kEceBins.
  static constexpr int kEceBins = 15;
  std::vector<double> bin_count, bin_confidence, bin_correct;
  //! Streamed decisions by the time since the last class change (or the stream's start), in the bins
  //! [0, 0.5), [0.5, 1), [1, 2), [2, inf) s: rows and rows right. It tells detecting a change (the first
  //! bin) from recognising a class that has lasted (the last ones).
  static constexpr std::array<double, 3> kSinceChangeEdges{0.5, 1.0, 2.0};
  std::array<double, kSinceChangeEdges.size() + 1> since_change_rows{}, since_change_right{};
  std::size_t mode_switches = 0;       //!< changes of the mode the streamed behaviour selects
  std::size_t true_mode_switches = 0;  //!< the same for the true classes
  double seconds = 0.0;                //!< stream duration

  void add(const StreamReport& other);
  //! Expected calibration error: sum over bins of |correct - confidence| / samples.
  [[nodiscard]] double ece() const;
  //! Quantile q of the latencies (linear interpolation); NaN without class changes.
  [[nodiscard]] double latency_quantile(double q) const;
  [[nodiscard]] double mode_switches_per_minute() const;
  [[nodiscard]] double true_mode_switches_per_minute() const;
  //! Streamed accuracy in bin `b` of since_change_rows; NaN when the bin is empty.
  [[nodiscard]] double since_change_accuracy(std::size_t b) const;
  //! accuracy, balanced_accuracy, streamed_accuracy, streamed_balanced_accuracy, ece,
  //! decision_latency_p50/p90, class_changes, decisions_missed, mode_switches_per_minute,
  //! true_mode_switches_per_minute, streamed_accuracy_since_change, seconds, confusions and recalls.
  [[nodiscard]] nlohmann::json to_json() const;
};

//! Streams `data` in order through IntentionEstimator (the controller's own code: inputs, batched
//! classifier, posterior filter, no-contact gate).
[[nodiscard]] StreamReport evaluate_stream(const MlpModel& model, const Dataset& data, const StreamOptions& options);

//! The controller's mode for a behaviour while a target is executed (Algorithm 1): Opposite -> Passive,
//! CoincidingDeviation -> Guiding, anything else -> Active; None -> Idle.
[[nodiscard]] Mode mode_of(Behaviour behaviour) noexcept;

}  // namespace sharc::learn
