#include "sharc/intention.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

void IntentionConfig::validate() const {
  validate_parameters(*this, "intention");
  if (simd_width != 0 && simd_width != 2 && simd_width != 4 && simd_width != 8)
    throw ConfigError("intention.simd_width", "must be 0 (the widest), 2, 4 or 8");
  for (std::size_t i = 0; i < behaviours.size(); ++i) {
    if (behaviours[i].first.empty()) throw ConfigError("intention.behaviours", "a class name is empty");
    for (std::size_t j = 0; j < i; ++j)
      if (behaviours[j].first == behaviours[i].first)
        throw ConfigError("intention.behaviours." + behaviours[i].first, "is mapped twice");
  }
}

IntentionEstimator::IntentionEstimator(const IntentionConfig& config, std::optional<MlpModel> model)
    : config_(config) {
  config_.validate();
  if (!model) return;
  classifier_.emplace(std::move(*model), config_.simd_width);
  const auto& m = classifier_->model();
  // The inputs by name: the paper's three, those and the direction memory, or the rich inputs (sharc/features.hpp).
  if (!known_input_layout(m.feature_names, layout_)) {
    std::string got;
    for (const auto& name : m.feature_names) got += (got.empty() ? "" : ", ") + name;
    throw ConfigError("model.feature_names", "are [" + got + "]; the controller's inputs are [" + feature_list() +
                                                 "], [" + feature_list(true) + "] or [" +
                                                 feature_list(InputLayout::Rich) +
                                                 "] in this order (retrain, or reorder the model's inputs)");
  }
  uses_memory_ = layout_ != InputLayout::Paper;
  if (m.num_inputs() != num_inputs())
    throw ConfigError("model.layers[0].weights", "the model reads " + std::to_string(m.num_inputs()) +
                                                     " inputs but names " + std::to_string(m.feature_names.size()));
  memory_ = m.memory;
  for (std::size_t k = 0; k < m.class_names.size(); ++k) {
    bool found = false;
    for (const auto& [name, behaviour] : config_.behaviours) {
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

MlpWorkspace IntentionEstimator::workspace() const { return classifier_ ? classifier_->workspace() : MlpWorkspace{}; }

std::size_t IntentionEstimator::num_classes() const noexcept {
  return classifier_ ? classifier_->num_classes() : 0;
}

int IntentionEstimator::class_of(Behaviour b) const noexcept {
  for (std::size_t k = 0; k < num_classes(); ++k)
    if (behaviour_of_class_[k] == b) return static_cast<int>(k);
  return -1;
}

void IntentionEstimator::classify(double dt, const Features& features, ClassificationState& state,
                                  MlpWorkspace& workspace, const RichCycle& rich,
                                  const Vec3& path_direction) const noexcept {
  Posteriors raw{};
  if (classifier_) {
    double input[kMaxModelInputs];
    prepare_inputs(dt, features, state, input, rich, path_direction);
    classifier_->classify(input, raw.data(), workspace);
  }
  update_state(dt, features, raw.data(), state);
}

void advance_direction_memory(const DirectionMemoryConfig& config, double dt, const Features& features,
                              ClassificationState& state) noexcept {
  // cos and sin of an angle in [0, pi]: sin >= 0.
  const double c = std::cos(features.angle);
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double f = features.force_norm;
  // The memory starts with the first push of a path: before any force (the first cycles of a decision,
  // inside the deadband) there is no direction to remember, only the current one.
  if (!state.primed || !state.memory_started) {
    if (std::isfinite(c)) {
      state.memory_cos = c;
      state.memory_sin = s;
    }
    state.memory_started = f > 0.0 && std::isfinite(f) && std::isfinite(c);
    return;
  }
  const double rate = f / config.impulse + (f > 0.0 && config.hold_time > 0.0 ? 1.0 / config.hold_time : 0.0);
  const double k = -std::expm1(-dt * rate);
  // A non-finite force, angle or step must not poison the memory: such a step leaves it as it was.
  if (!(std::isfinite(k) && std::isfinite(c))) return;
  state.memory_cos += k * (c - state.memory_cos);
  state.memory_sin += k * (s - state.memory_sin);
}

void IntentionEstimator::prepare_inputs(double dt, const Features& features, ClassificationState& state,
                                        double* inputs, const RichCycle& rich,
                                        const Vec3& path_direction) const noexcept {
  if (!classifier_) return;
  write_model_input(features, inputs);
  if (!uses_memory_) return;
  advance_direction_memory(memory_, dt, features, state);
  inputs[kNumFeatures] = state.memory_cos;
  inputs[kNumFeatures + 1] = state.memory_sin;
  if (layout_ == InputLayout::Rich) write_rich_inputs(rich, path_direction, inputs + kNumMemoryInputs);
}

void IntentionEstimator::prepare_inputs(double dt, std::size_t count, const Features* features,
                                        ClassificationState* const* states, double* inputs, const RichCycle& rich,
                                        const Vec3* path_start, const Vec3* ends) const noexcept {
  if (!classifier_) return;
  const std::size_t n_in = num_inputs();
  if (!uses_memory_) {
    for (std::size_t i = 0; i < count; ++i) write_model_input(features[i], inputs + n_in * i);
    return;
  }
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3 direction = path_start != nullptr && ends != nullptr ? Vec3(ends[i] - *path_start) : Vec3::Zero();
    prepare_inputs(dt, features[i], *states[i], inputs + n_in * i, rich, direction);
  }
}

void IntentionEstimator::raw_posteriors(std::size_t count, const double* inputs, double* raw,
                                        MlpWorkspace& workspace) const noexcept {
  if (!classifier_ || count == 0) return;
  classifier_->classify_batch(count, inputs, raw, kMaxClasses, workspace);
}

void IntentionEstimator::update_state(double dt, const Features& features, const double* raw,
                                      ClassificationState& state) const noexcept {
  ClassificationState* const states[1] = {&state};
  update_states(dt, 1, &features, raw, states);
}

namespace {

// The posterior filter, the hysteresis, the class -> behaviour step and the no-contact gate of
// update_states() for `count` paths; N is the number of classes when known at compile time (0: `n`),
// so that the paper's four are unrolled.
template <std::size_t N>
void filter_states(const IntentionConfig& config, const Behaviour* behaviour_of_class, std::size_t n_classes,
                   double dt, std::size_t count, const Features* features, const double* raw,
                   ClassificationState* const* states) noexcept {
  const std::size_t n = N > 0 ? N : n_classes;
  // The filter's gain for a path that has a previous posterior; a fresh one takes the new at once.
  const double k_filter = config.posterior_time_constant <= 0.0 ? 1.0 : dt / (config.posterior_time_constant + dt);
  for (std::size_t i = 0; i < count; ++i) {
    ClassificationState& state = *states[i];
    const double* p = raw + kMaxClasses * i;
    state.features = features[i];
    state.no_force_time = features[i].force_norm > 0.0 ? 0.0 : state.no_force_time + dt;
    // A model with extreme (finite) parameters can overflow to inf - inf = NaN: such a classification
    // carries no information, and must not poison the filter.
    bool finite = true;
    for (std::size_t c = 0; c < n; ++c) finite = finite && std::isfinite(p[c]);
    if (!finite) {
      if (!state.primed)
        for (std::size_t c = 0; c < n; ++c) state.posteriors[c] = 1.0 / static_cast<double>(n);
      state.behaviour = Behaviour::None;
      continue;
    }
    const bool fresh = !state.primed;  // a new path or decision: nothing to hold on to
    const double k = fresh ? 1.0 : k_filter;
    std::size_t best = 0;
    for (std::size_t c = 0; c < n; ++c) {
      state.posteriors[c] += k * (p[c] - state.posteriors[c]);
      // A posterior decaying toward 0 would spend ~1800 control cycles among the subnormals, where every
      // operation is microcoded (~100x slower): flush it once it is below any meaning.
      if (state.posteriors[c] < 1e-300) state.posteriors[c] = 0.0;
      if (state.posteriors[c] > state.posteriors[best]) best = c;
    }
    state.primed = true;
    // Hysteresis against chatter (docs/LEARNING.md 6f): near-equal posteriors, as at low force where the
    // angle is noise, do not flip the decision back and forth; a clear change still does at once.
    const auto decided = static_cast<std::size_t>(state.decided);
    if (fresh || config.decision_margin <= 0.0 || state.decided < 0 || decided >= n ||
        state.posteriors[best] > state.posteriors[decided] + config.decision_margin)
      state.decided = static_cast<int>(best);
    state.behaviour = behaviour_of_class[static_cast<std::size_t>(state.decided)];
    // Not touching (docs/LEARNING.md): a force inside the deadband for no_contact_time carries no intention.
    if (config.no_contact_time > 0.0 && state.no_force_time + 1e-12 >= config.no_contact_time)
      state.behaviour = Behaviour::Accompany;
  }
}

}  // namespace

void IntentionEstimator::update_states(double dt, std::size_t count, const Features* features, const double* raw,
                                       ClassificationState* const* states) const noexcept {
  if (!classifier_) {
    for (std::size_t i = 0; i < count; ++i) {
      ClassificationState& state = *states[i];
      state.features = features[i];
      state.no_force_time = features[i].force_norm > 0.0 ? 0.0 : state.no_force_time + dt;
      state.behaviour = Behaviour::None;
    }
    return;
  }
  const std::size_t n = classifier_->num_classes();
  if (n == 4) {
    filter_states<4>(config_, behaviour_of_class_.data(), n, dt, count, features, raw, states);
  } else {
    filter_states<0>(config_, behaviour_of_class_.data(), n, dt, count, features, raw, states);
  }
}

}  // namespace sharc
