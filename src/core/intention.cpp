#include "sharc/intention.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

void IntentionConfig::validate() const {
  if (!(std::isfinite(posterior_time_constant) && posterior_time_constant >= 0.0))
    throw ConfigError("intention.posterior_time_constant", "must be >= 0 [s] (0 disables the filter)");
  for (std::size_t i = 0; i < class_behaviours.size(); ++i) {
    if (class_behaviours[i].first.empty())
      throw ConfigError("intention.behaviours", "a class name is empty");
    for (std::size_t j = 0; j < i; ++j)
      if (class_behaviours[j].first == class_behaviours[i].first)
        throw ConfigError("intention.behaviours." + class_behaviours[i].first, "is mapped twice");
  }
}

IntentionEstimator::IntentionEstimator(const IntentionConfig& config, std::optional<MlpModel> model)
    : config_(config) {
  config_.validate();
  if (!model) return;
  classifier_.emplace(std::move(*model));
  const auto& m = classifier_->model();
  if (m.num_inputs() != kNumFeatures)
    throw ConfigError("model.layers[0].weights", "the model reads " + std::to_string(m.num_inputs()) +
                                                     " inputs; the controller provides " +
                                                     std::to_string(kNumFeatures) +
                                                     " (force_norm, angle, distance)");
  for (std::size_t k = 0; k < m.class_names.size(); ++k) {
    bool found = false;
    for (const auto& [name, behaviour] : config_.class_behaviours) {
      if (name == m.class_names[k]) {
        behaviour_of_class_[k] = behaviour;
        found = true;
      }
    }
    if (!found)
      throw ConfigError("intention.behaviours", "the model's class '" + m.class_names[k] +
                                                    "' has no behaviour; add it to intention.behaviours");
  }
}

std::size_t IntentionEstimator::num_classes() const noexcept {
  return classifier_ ? classifier_->num_classes() : 0;
}

int IntentionEstimator::class_of(Behaviour b) const noexcept {
  for (std::size_t k = 0; k < num_classes(); ++k)
    if (behaviour_of_class_[k] == b) return static_cast<int>(k);
  return -1;
}

void IntentionEstimator::classify(double dt, const Features& features, ClassificationState& state) noexcept {
  Posteriors raw{};
  if (classifier_) {
    // Input order of every sharc model: force_norm, angle, distance (the dataset's column order).
    const double input[kNumFeatures] = {features.force_norm, features.angle, features.distance};
    classifier_->classify(input, raw.data());
  }
  update_state(dt, features, raw.data(), state);
}

void IntentionEstimator::raw_posteriors(std::span<const Features> features, std::span<double> inputs,
                                        std::span<double> raw) noexcept {
  const std::size_t count = std::min({features.size(), inputs.size() / kNumFeatures, raw.size() / kMaxClasses});
  if (!classifier_ || count == 0) return;
  for (std::size_t i = 0; i < count; ++i) {
    inputs[kNumFeatures * i] = features[i].force_norm;
    inputs[kNumFeatures * i + 1] = features[i].angle;
    inputs[kNumFeatures * i + 2] = features[i].distance;
  }
  classifier_->classify_batch(count, inputs.data(), raw.data(), kMaxClasses);
}

void IntentionEstimator::update_state(double dt, const Features& features, const double* raw,
                                      ClassificationState& state) noexcept {
  state.features = features;
  if (!classifier_) {
    state.behaviour = Behaviour::None;
    return;
  }
  const std::size_t n = classifier_->num_classes();
  // A model with extreme (finite) parameters can overflow to inf - inf = NaN: such a classification
  // carries no information, and must not poison the filter.
  for (std::size_t c = 0; c < n; ++c) {
    if (!std::isfinite(raw[c])) {
      if (!state.primed)
        for (std::size_t k = 0; k < n; ++k) state.posteriors[k] = 1.0 / static_cast<double>(n);
      state.behaviour = Behaviour::None;
      return;
    }
  }
  const double k = (!state.primed || config_.posterior_time_constant <= 0.0)
                       ? 1.0
                       : dt / (config_.posterior_time_constant + dt);
  std::size_t best = 0;
  for (std::size_t c = 0; c < n; ++c) {
    state.posteriors[c] += k * (raw[c] - state.posteriors[c]);
    // A posterior decaying toward 0 would spend ~1800 control cycles among the subnormals, where every operation
    // is microcoded (~100x slower): flush it once it is below any meaning.
    if (state.posteriors[c] < 1e-300) state.posteriors[c] = 0.0;
    if (state.posteriors[c] > state.posteriors[best]) best = c;
  }
  state.primed = true;
  state.behaviour = behaviour_of_class_[best];
}

}  // namespace sharc
