#include "learn/stream.hpp"

#include "io/error.hpp"
#include "io/json_number.hpp"
#include "sharc/random.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sharc::learn {

void require_time_base(const Dataset& data, const StreamOptions& options) {
  if (!data.has_time() && !(options.default_dt > 0.0))
    throw std::invalid_argument(data.file +
                                " has no t column: give the row period with --dt [s] (the lab recordings: 0.01)");
}

StreamSteps stream_steps(const Dataset& data, const StreamOptions& options) {
  require_time_base(data, options);
  StreamSteps s;
  s.dt.resize(data.size());
  s.restart.resize(data.size());
  // Across a restart the step is unknown; default_dt, or the data's median step.
  double fallback = options.default_dt;
  if (!(fallback > 0.0)) {
    std::vector<double> steps;
    for (std::size_t i = 1; i < data.size(); ++i) {
      const double d = data.t[i] - data.t[i - 1];
      if (d > 0.0 && d <= options.max_gap) steps.push_back(d);
    }
    if (steps.empty()) {
      fallback = 0.01;
    } else {
      std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
      fallback = steps[steps.size() / 2];
    }
  }
  for (std::size_t i = 0; i < data.size(); ++i) {
    double dt = data.has_time() ? 0.0 : options.default_dt;
    bool restart = i == 0;
    if (i > 0 && data.has_time()) {
      dt = data.t[i] - data.t[i - 1];
      restart = restart || !(dt > 0.0 && dt <= options.max_gap);
    }
    if (i > 0 && data.has_user()) restart = restart || data.user[i] != data.user[i - 1];
    s.dt[i] = restart ? fallback : dt;
    s.restart[i] = restart ? 1 : 0;
  }
  return s;
}

bool reads_memory(const MlpModel& model) noexcept {
  bool memory = false;
  return known_model_inputs(model.feature_names, memory) && memory;
}

namespace {
// Dataset columns are in kFeatureNames order.
Features features_of(const Dataset& data, std::size_t i) {
  const auto r = static_cast<Eigen::Index>(i);
  return Features{.force_norm = data.x(r, 0), .angle = data.x(r, 1), .distance = data.x(r, 2)};
}
}  // namespace

InputLayout input_layout(const MlpModel& model) noexcept {
  InputLayout layout = InputLayout::Paper;
  (void)known_input_layout(model.feature_names, layout);
  return layout;
}

void require_inputs(const Dataset& data, InputLayout layout) {
  if (layout == InputLayout::Rich && !data.has_motion())
    throw io::InputError(data.file, 0, 0,
                         "has no motion columns (force_base_*, velocity_command_*, path_direction_*): the rich inputs "
                         "read them (sharc generate --features rich, or a recording)");
}

namespace {
// The rich inputs' force history over the rows of a dataset as the controller advanced it: every control
// cycle, zero force included. Rows are kept only while the operator acts (a recording drops the zero-force
// cycles of every class but accompany; the generator writes touching rows, decimated), so time missing
// between two rows of one stream is time the force was zero. The history restarts only where the stream
// does (first row, a new user, a step <= 0 or none), never at such a gap.
class RowForceHistory {
 public:
  RowForceHistory(const Dataset& data, const StreamOptions& options, const StreamSteps& steps)
      : data_(data), steps_(steps), period_(row_period(data, options, steps)) {}

  // Row i's per-cycle values, the history advanced up to it (the controller does this once per cycle,
  // Controller::decide).
  RichCycle advance(std::size_t i) {
    const auto r = static_cast<Eigen::Index>(i);
    const Vec3 force(data_.motion(r, 0), data_.motion(r, 1), data_.motion(r, 2));
    double dt = steps_.dt[i];
    if (restarts(i)) {
      history_ = ForceHistory{};
    } else if (data_.has_time()) {
      dt = data_.t[i] - data_.t[i - 1];
      if (dt > kGapPeriods * period_) {
        // The force fell to zero within a row period after the previous row and stayed zero (a constant
        // force's low-pass composes exactly, so one step covers the rest), then rose to this row's.
        const double missing = dt - period_;
        const double fall = std::min(period_, missing);
        advance_force_history(fall, Vec3::Zero(), history_);
        if (missing - fall > 1e-9 * period_) advance_force_history(missing - fall, Vec3::Zero(), history_);
        dt = period_;
      }
    }
    advance_force_history(dt, force, history_);
    return RichCycle{history_.force_rate, Vec3(data_.motion(r, 3), data_.motion(r, 4), data_.motion(r, 5)),
                     history_.push_age};
  }

 private:
  // A step longer than this many row periods has rows missing.
  static constexpr double kGapPeriods = 1.5;

  bool restarts(std::size_t i) const {
    if (i == 0) return true;
    if (data_.has_user() && data_.user[i] != data_.user[i - 1]) return true;
    if (!data_.has_time()) return steps_.restart[i] != 0;
    return !(data_.t[i] - data_.t[i - 1] > 0.0);
  }
  // The nominal row period: the median step of the data (the steps stream_steps() keeps), else the
  // restart step.
  static double row_period(const Dataset& data, const StreamOptions& options, const StreamSteps& steps) {
    std::vector<double> d;
    if (data.has_time())
      for (std::size_t i = 1; i < data.size(); ++i) {
        const double step = data.t[i] - data.t[i - 1];
        if (step > 0.0 && step <= options.max_gap) d.push_back(step);
      }
    if (d.empty()) return steps.dt.empty() ? options.default_dt : steps.dt.front();
    std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
    return d[d.size() / 2];
  }

  const Dataset& data_;
  const StreamSteps& steps_;
  double period_;
  ForceHistory history_{};
};
Vec3 path_direction_of(const Dataset& data, std::size_t i) {
  const auto r = static_cast<Eigen::Index>(i);
  return Vec3(data.motion(r, 6), data.motion(r, 7), data.motion(r, 8));
}
}  // namespace

Eigen::MatrixXd model_inputs(const Dataset& data, bool memory, const DirectionMemoryConfig& config,
                             const StreamOptions& options) {
  return model_inputs(data, memory ? InputLayout::Memory : InputLayout::Paper, config, options);
}

Eigen::MatrixXd model_inputs(const Dataset& data, InputLayout layout, const DirectionMemoryConfig& config,
                             const StreamOptions& options) {
  if (layout == InputLayout::Paper) return data.x;
  require_inputs(data, layout);
  const std::size_t n_in = num_inputs(layout);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(data.size()), static_cast<Eigen::Index>(n_in));
  const StreamSteps steps = stream_steps(data, options);
  ClassificationState state;
  RowForceHistory history(data, options, steps);
  for (std::size_t i = 0; i < data.size(); ++i) {
    const Features f = features_of(data, i);
    // The direction memory keeps the streams' steps and restarts (a gap longer than max_gap restarts it);
    // only the force history fills the gaps (RowForceHistory).
    if (steps.restart[i]) state = ClassificationState{};
    advance_direction_memory(config, steps.dt[i], f, state);
    state.primed = true;
    const auto r = static_cast<Eigen::Index>(i);
    double in[kMaxModelInputs];
    write_model_input(f, in);
    in[kNumFeatures] = state.memory_cos;
    in[kNumFeatures + 1] = state.memory_sin;
    if (layout == InputLayout::Rich)
      write_rich_inputs(history.advance(i), path_direction_of(data, i), in + kNumMemoryInputs);
    for (std::size_t k = 0; k < n_in; ++k) x(r, static_cast<Eigen::Index>(k)) = in[k];
  }
  return x;
}

Dataset splice(const Dataset& data, const SpliceOptions& o, const StreamOptions& options) {
  if (!(std::isfinite(o.min_s) && std::isfinite(o.max_s) && o.min_s > 0.0 && o.max_s >= o.min_s))
    throw std::invalid_argument("splice: chunk durations must satisfy 0 < MIN <= MAX [s]");
  const StreamSteps steps = stream_steps(data, options);
  // Runs: consecutive rows of one class in one stream.
  std::vector<std::vector<std::size_t>> runs;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (i == 0 || steps.restart[i] || data.y[i] != data.y[i - 1]) runs.emplace_back();
    runs.back().push_back(i);
  }
  // Chunks of each class's runs, in file order of the classes' runs.
  Rng rng(o.seed);
  std::vector<std::vector<std::size_t>> chunks;
  for (const auto& run : runs) {
    std::size_t at = 0;
    const std::size_t first_chunk = chunks.size();
    while (at < run.size()) {
      const double duration = rng.uniform(o.min_s, o.max_s);
      double elapsed = 0.0;
      std::vector<std::size_t> chunk{run[at++]};
      while (at < run.size() && elapsed + steps.dt[run[at]] <= duration + 1e-9) {
        elapsed += steps.dt[run[at]];
        chunk.push_back(run[at++]);
      }
      // Duration of a chunk: its rows' steps (the first row's step belongs to the junction).
      const double span = elapsed + steps.dt[chunk.front()];
      if (span < o.min_s - 1e-9 && chunks.size() > first_chunk)
        chunks.back().insert(chunks.back().end(), chunk.begin(), chunk.end());
      else
        chunks.push_back(std::move(chunk));
    }
  }
  shuffle(chunks.begin(), chunks.end(), rng);
  std::vector<std::size_t> order;
  order.reserve(data.size());
  for (const auto& c : chunks) order.insert(order.end(), c.begin(), c.end());
  Dataset out = subset(data, order);
  out.user.clear();
  out.t.resize(order.size());
  double t = 0.0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    // Inside a chunk the row's own step; across a junction the step from its own predecessor in the file
    // (or the restart step), i.e. one ordinary step.
    if (k > 0) t += steps.dt[order[k]];
    out.t[k] = t;
  }
  return out;
}

StreamReport::StreamReport(const std::vector<std::string>& labels)
    : per_sample(labels),
      streamed(labels),
      bin_count(kEceBins, 0.0),
      bin_confidence(kEceBins, 0.0),
      bin_correct(kEceBins, 0.0) {}

void StreamReport::add(const StreamReport& o) {
  per_sample.add(o.per_sample);
  streamed.add(o.streamed);
  latencies.insert(latencies.end(), o.latencies.begin(), o.latencies.end());
  missed += o.missed;
  for (int b = 0; b < kEceBins; ++b) {
    bin_count[static_cast<std::size_t>(b)] += o.bin_count[static_cast<std::size_t>(b)];
    bin_confidence[static_cast<std::size_t>(b)] += o.bin_confidence[static_cast<std::size_t>(b)];
    bin_correct[static_cast<std::size_t>(b)] += o.bin_correct[static_cast<std::size_t>(b)];
  }
  for (std::size_t b = 0; b < since_change_rows.size(); ++b) {
    since_change_rows[b] += o.since_change_rows[b];
    since_change_right[b] += o.since_change_right[b];
  }
  mode_switches += o.mode_switches;
  true_mode_switches += o.true_mode_switches;
  seconds += o.seconds;
}

double StreamReport::since_change_accuracy(std::size_t b) const {
  return since_change_rows.at(b) > 0.0 ? since_change_right[b] / since_change_rows[b]
                                       : std::numeric_limits<double>::quiet_NaN();
}

double StreamReport::ece() const {
  double n = 0.0, e = 0.0;
  for (int b = 0; b < kEceBins; ++b) {
    n += bin_count[static_cast<std::size_t>(b)];
    e += std::abs(bin_correct[static_cast<std::size_t>(b)] - bin_confidence[static_cast<std::size_t>(b)]);
  }
  return n > 0.0 ? e / n : std::numeric_limits<double>::quiet_NaN();
}

double StreamReport::latency_quantile(double q) const {
  if (latencies.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v = latencies;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double frac = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - frac) + v[i + 1] * frac : v[i];
}

double StreamReport::mode_switches_per_minute() const {
  return seconds > 0.0 ? 60.0 * static_cast<double>(mode_switches) / seconds : 0.0;
}

double StreamReport::true_mode_switches_per_minute() const {
  return seconds > 0.0 ? 60.0 * static_cast<double>(true_mode_switches) / seconds : 0.0;
}

nlohmann::json StreamReport::to_json() const {
  const auto pj = per_sample.to_json();
  const auto sj = streamed.to_json();
  nlohmann::json j;
  j["samples"] = per_sample.total();
  j["seconds"] = seconds;
  j["accuracy"] = per_sample.accuracy();
  j["balanced_accuracy"] = per_sample.balanced_accuracy();
  j["streamed_accuracy"] = streamed.accuracy();
  j["streamed_balanced_accuracy"] = streamed.balanced_accuracy();
  j["ece"] = io::json_number(ece());
  j["decision_latency_p50"] = io::json_number(latency_quantile(0.5));
  j["decision_latency_p90"] = io::json_number(latency_quantile(0.9));
  j["class_changes"] = latencies.size();
  j["decisions_missed"] = missed;
  j["mode_switches_per_minute"] = mode_switches_per_minute();
  j["true_mode_switches_per_minute"] = true_mode_switches_per_minute();
  nlohmann::json since = nlohmann::json::array();
  for (std::size_t b = 0; b < since_change_rows.size(); ++b) {
    since.push_back({{"from_s", b == 0 ? 0.0 : kSinceChangeEdges[b - 1]},
                     {"to_s", b < kSinceChangeEdges.size() ? io::json_number(kSinceChangeEdges[b]) : nlohmann::json(nullptr)},
                     {"samples", since_change_rows[b]},
                     {"streamed_accuracy", io::json_number(since_change_accuracy(b))}});
  }
  j["streamed_accuracy_since_change"] = since;
  j["confusion"] = pj["counts"];
  j["confusion_percent"] = pj["percent"];
  j["recall"] = pj["recall"];
  j["streamed_confusion"] = sj["counts"];
  j["streamed_recall"] = sj["recall"];
  return j;
}

Mode mode_of(Behaviour behaviour) noexcept {
  switch (behaviour) {
    case Behaviour::None: return Mode::Idle;
    case Behaviour::Opposite: return Mode::Passive;
    case Behaviour::CoincidingDeviation: return Mode::Guiding;
    default: return Mode::Active;
  }
}

namespace {

// The bin of StreamReport::since_change_rows for a row `seconds` after the last change. A row on a bin's
// edge belongs to the later bin, whatever the rounding of the summed steps.
std::size_t since_change_bin(double seconds) {
  std::size_t b = 0;
  while (b < StreamReport::kSinceChangeEdges.size() && seconds >= StreamReport::kSinceChangeEdges[b] - 1e-9) ++b;
  return b;
}

// Only the filter matters when streaming, not which behaviour a class drives: classes the configuration
// does not map are given Behaviour::None so any model can be streamed.
IntentionConfig streaming_config(IntentionConfig config, const MlpModel& model) {
  for (const auto& name : model.class_names) {
    const bool mapped = std::any_of(config.behaviours.begin(), config.behaviours.end(),
                                    [&](const auto& kv) { return kv.first == name; });
    if (!mapped) config.behaviours.emplace_back(name, Behaviour::None);
  }
  return config;
}

// The per-sample decision (argmax of the raw posteriors) and the streamed one: the controller's, the
// argmax of the filtered posteriors or the class the hysteresis holds.
struct Decisions {
  std::size_t sample = 0, streamed = 0;
};

Decisions decide(const Posteriors& raw, const ClassificationState& state, std::size_t n_classes) {
  Decisions d;
  for (std::size_t c = 1; c < n_classes; ++c) {
    if (raw[c] > raw[d.sample]) d.sample = c;
    if (state.posteriors[c] > state.posteriors[d.streamed]) d.streamed = c;
  }
  if (state.decided >= 0) d.streamed = static_cast<std::size_t>(state.decided);
  return d;
}

// The reliability diagram's bins of the expected calibration error.
void add_calibration(double confidence, bool right, StreamReport& report) {
  const int bin = std::clamp(static_cast<int>(confidence * StreamReport::kEceBins), 0, StreamReport::kEceBins - 1);
  report.bin_count[static_cast<std::size_t>(bin)] += 1.0;
  report.bin_confidence[static_cast<std::size_t>(bin)] += confidence;
  report.bin_correct[static_cast<std::size_t>(bin)] += right ? 1.0 : 0.0;
}

// Decision latency: from a change of the true class to the first row whose streamed decision is right.
// A further change before that row counts the pending one as missed, with the time up to it as latency.
struct ChangeLatency {
  double change_time = 0.0;
  bool waiting = false;

  void add(double t, bool class_changed, bool right, StreamReport& report) {
    if (class_changed) {
      if (waiting) {
        report.latencies.push_back(t - change_time);
        ++report.missed;
      }
      change_time = t;
      waiting = true;
    }
    if (waiting && right) {
      report.latencies.push_back(t - change_time);
      waiting = false;
    }
  }
  // A change not recognised by the end of the stream (which lasts one step past its last row).
  void finish(double t_end, StreamReport& report) const {
    if (!waiting) return;
    report.latencies.push_back(t_end - change_time);
    ++report.missed;
  }
};

// Switches of the mode the controller would run with the streamed behaviour on an executed path, and
// with the true one; a restart is no switch.
struct ModeSwitches {
  Mode previous = Mode::Idle, previous_true = Mode::Idle;

  void add(bool continues, Mode mode, Mode true_mode, StreamReport& report) {
    if (continues) {
      report.mode_switches += mode != previous ? 1 : 0;
      report.true_mode_switches += true_mode != previous_true ? 1 : 0;
    }
    previous = mode;
    previous_true = true_mode;
  }
};

}  // namespace

StreamReport evaluate_stream(const MlpModel& model, const Dataset& data, const StreamOptions& options) {
  const IntentionEstimator estimator(streaming_config(options.intention, model), model);
  MlpWorkspace workspace = estimator.workspace();
  if (data.class_names != model.class_names)
    throw std::invalid_argument("evaluate_stream: the data's classes must be the model's (read it with them)");
  const std::size_t n_classes = model.num_classes();
  const StreamSteps steps = stream_steps(data, options);
  const InputLayout layout = input_layout(model);
  require_inputs(data, layout);
  RowForceHistory history(data, options, steps);
  StreamReport report(data.class_names);
  ClassificationState state{};
  double input[kMaxModelInputs];
  Posteriors raw{};
  double t = 0.0, since_origin = 0.0;  // since_origin: the last change or restart
  ChangeLatency latency;
  ModeSwitches switches;
  for (std::size_t i = 0; i < data.size(); ++i) {
    // As model_inputs(): the filter and the memory restart with steps.restart, the force history only
    // where the stream really restarts.
    if (steps.restart[i]) state = ClassificationState{};
    const double dt = steps.dt[i];
    if (i > 0) t += dt;
    const Features f = features_of(data, i);
    // The controller's three steps for one path (TargetPredictor::update does them for all candidates).
    if (layout == InputLayout::Rich)
      estimator.prepare_inputs(dt, f, state, input, history.advance(i), path_direction_of(data, i));
    else
      estimator.prepare_inputs(dt, f, state, input);
    estimator.raw_posteriors(1, input, raw.data(), workspace);
    estimator.update_state(dt, f, raw.data(), state);
    const Decisions d = decide(raw, state, n_classes);
    const int y = data.y[i];
    const bool right = static_cast<int>(d.streamed) == y;
    const bool class_changed = i > 0 && y != data.y[i - 1];
    report.per_sample.add(y, static_cast<int>(d.sample));
    report.streamed.add(y, static_cast<int>(d.streamed));
    add_calibration(state.posteriors[d.streamed], right, report);
    if (steps.restart[i] || class_changed) since_origin = t;
    const std::size_t since_bin = since_change_bin(t - since_origin);
    report.since_change_rows[since_bin] += 1.0;
    report.since_change_right[since_bin] += right ? 1.0 : 0.0;
    latency.add(t, class_changed, right, report);
    switches.add(i > 0 && !steps.restart[i], mode_of(state.behaviour),
                 mode_of(estimator.behaviour_of(static_cast<std::size_t>(y))), report);
  }
  latency.finish(t + (data.size() > 0 ? steps.dt.back() : 0.0), report);
  // Duration: every row stands for one step.
  for (double dt : steps.dt) report.seconds += dt;
  return report;
}

}  // namespace sharc::learn
