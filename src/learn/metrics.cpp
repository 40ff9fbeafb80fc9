#include "learn/metrics.hpp"

#include "io/json_number.hpp"
#include "learn/stream.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace sharc::learn {

Confusion::Confusion(std::vector<std::string> labels)
    : labels_(std::move(labels)), counts_(labels_.size() * labels_.size(), 0) {}

void Confusion::add(int true_class, int predicted_class, std::size_t count) {
  if (true_class < 0 || predicted_class < 0 || static_cast<std::size_t>(true_class) >= size() ||
      static_cast<std::size_t>(predicted_class) >= size())
    throw std::out_of_range("Confusion::add: class index out of range");
  counts_[static_cast<std::size_t>(true_class) * size() + static_cast<std::size_t>(predicted_class)] += count;
}

void Confusion::add(const Confusion& other) {
  if (other.labels_ != labels_) throw std::invalid_argument("Confusion::add: different label sets");
  for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
}

std::size_t Confusion::total() const noexcept {
  std::size_t t = 0;
  for (auto c : counts_) t += c;
  return t;
}

std::size_t Confusion::row_total(std::size_t i) const {
  std::size_t t = 0;
  for (std::size_t j = 0; j < size(); ++j) t += count(i, j);
  return t;
}

double Confusion::accuracy() const {
  const std::size_t n = total();
  if (n == 0) return 0.0;
  std::size_t diag = 0;
  for (std::size_t i = 0; i < size(); ++i) diag += count(i, i);
  return static_cast<double>(diag) / static_cast<double>(n);
}

double Confusion::recall(std::size_t k) const {
  const std::size_t n = row_total(k);
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(count(k, k)) / static_cast<double>(n);
}

double Confusion::balanced_accuracy() const {
  double sum = 0.0;
  std::size_t classes = 0;
  for (std::size_t k = 0; k < size(); ++k) {
    if (row_total(k) == 0) continue;
    sum += recall(k);
    ++classes;
  }
  return classes == 0 ? 0.0 : sum / static_cast<double>(classes);
}

double Confusion::row_percent(std::size_t i, std::size_t j) const {
  const std::size_t n = row_total(i);
  return n == 0 ? 0.0 : 100.0 * static_cast<double>(count(i, j)) / static_cast<double>(n);
}

std::string Confusion::format() const {
  std::string s;
  char buf[64];
  s += "true \\ predicted";
  for (std::size_t j = 0; j < size(); ++j) {
    std::snprintf(buf, sizeof buf, " %8zu", j);
    s += buf;
  }
  s += "   samples\n";
  for (std::size_t i = 0; i < size(); ++i) {
    std::snprintf(buf, sizeof buf, "%-16zu", i);
    s += buf;
    for (std::size_t j = 0; j < size(); ++j) {
      std::snprintf(buf, sizeof buf, " %7.2f%%", row_percent(i, j));
      s += buf;
    }
    std::snprintf(buf, sizeof buf, " %9zu\n", row_total(i));
    s += buf;
  }
  s += "classes:";
  for (std::size_t k = 0; k < size(); ++k) {
    std::snprintf(buf, sizeof buf, " %zu=", k);
    s += buf + labels_[k];
  }
  s += "\n";
  return s;
}

nlohmann::json Confusion::to_json() const {
  nlohmann::json j;
  j["labels"] = labels_;
  j["counts"] = nlohmann::json::array();
  j["percent"] = nlohmann::json::array();
  j["recall"] = nlohmann::json::object();
  for (std::size_t i = 0; i < size(); ++i) {
    nlohmann::json counts = nlohmann::json::array();
    nlohmann::json percent = nlohmann::json::array();
    for (std::size_t jj = 0; jj < size(); ++jj) {
      counts.push_back(count(i, jj));
      percent.push_back(row_percent(i, jj));
    }
    j["counts"].push_back(counts);
    j["percent"].push_back(percent);
    const double r = recall(i);
    j["recall"][labels_[i]] = io::json_number(r);
  }
  return j;
}

std::vector<int> predict(const MlpModel& model, const Eigen::MatrixXd& x) {
  if (reads_memory(model))
    throw std::invalid_argument("predict: the model reads the direction memory; stream it (evaluate_stream)");
  const MlpClassifier classifier(model);
  MlpWorkspace workspace = classifier.workspace();
  std::vector<int> out(static_cast<std::size_t>(x.rows()));
  std::vector<double> p(classifier.num_classes());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const double in[kNumFeatures] = {x(i, 0), x(i, 1), x(i, 2)};
    classifier.classify(in, p.data(), workspace);
    out[static_cast<std::size_t>(i)] = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
  }
  return out;
}

std::vector<int> predict_streamed(const MlpModel& model, const Dataset& data, const StreamOptions& options) {
  if (input_layout(model) == InputLayout::Rich)
    throw std::invalid_argument("predict_streamed: the model reads the rich inputs; stream it (evaluate_stream)");
  // Only the filter matters here, not which behaviour a class drives: classes the configuration does not
  // map are given Behaviour::None so any model can be streamed.
  IntentionConfig config = options.intention;
  for (const auto& name : model.class_names) {
    const bool mapped = std::any_of(config.behaviours.begin(), config.behaviours.end(),
                                    [&](const auto& kv) { return kv.first == name; });
    if (!mapped) config.behaviours.emplace_back(name, Behaviour::None);
  }
  const IntentionEstimator estimator(config, model);
  MlpWorkspace workspace = estimator.workspace();
  const std::size_t n_classes = model.num_classes();
  const StreamSteps steps = stream_steps(data, options);
  std::vector<int> out(data.size());
  ClassificationState state{};
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (steps.restart[i]) state = ClassificationState{};
    const auto r = static_cast<Eigen::Index>(i);
    // Dataset columns are in kFeatureNames order.
    estimator.classify(steps.dt[i], Features{.force_norm = data.x(r, 0), .angle = data.x(r, 1), .distance = data.x(r, 2)},
                       state, workspace);
    std::size_t best = 0;
    for (std::size_t c = 1; c < n_classes; ++c)
      if (state.posteriors[c] > state.posteriors[best]) best = c;
    out[i] = static_cast<int>(best);
  }
  return out;
}

Confusion confusion_of(const Dataset& data, const std::vector<int>& predicted) {
  Confusion c(data.class_names);
  for (std::size_t i = 0; i < data.size(); ++i) c.add(data.y[i], predicted[i]);
  return c;
}

}  // namespace sharc::learn
