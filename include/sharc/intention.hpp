#pragma once
//! Operator intention estimation (Sec. 4): features -> MLP posteriors -> optional causal filter ->
//! behaviour. Which class name means which controller behaviour is configuration, so a model trained on
//! another label set (e.g. the lab recordings' `opposite_deviation`) drives the same controller.

#include "sharc/features.hpp"
#include "sharc/mlp.hpp"
#include "sharc/parameters.hpp"
#include "sharc/status.hpp"

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace sharc {

//! Class name (as in the model) -> controller behaviour.
using BehaviourMap = std::vector<std::pair<std::string, Behaviour>>;

// name, type, default, unit, bounds, description
#define SHARC_INTENTION_PARAMETERS(P)                                                                       \
  P(posterior_time_constant, double, 0.05, "s", at_least(0.0),                                            \
    "time constant T of the causal filter on the class posteriors, p_f += dt / (T + dt) (p - p_f); 0 = off") \
  P(decision_margin, double, 0.0, "", from_below(0.0, 1.0),                                                 \
    "hysteresis of the decided class: another class replaces it only once its filtered posterior exceeds the decided one's by more than this; 0 = the argmax") \
  P(no_contact_time, double, 0.1, "s", at_least(0.0),                                                      \
    "not touching: once the preprocessed force has been zero (inside the deadband) this long, the behaviour is Accompany; 0 = off") \
  P(behaviours, BehaviourMap,                                                                              \
    (BehaviourMap{{"accompany", Behaviour::Accompany},                                                     \
                  {"opposite", Behaviour::Opposite},                                                       \
                  {"coinciding", Behaviour::Coinciding},                                                   \
                  {"coinciding_deviation", Behaviour::CoincidingDeviation},                                \
                  {"opposite_deviation", Behaviour::Opposite}}),                                           \
    "", finite(), "class name in the model -> controller behaviour (Table 1; opposite_deviation: the lab recordings' extra class)") \
  P(simd_width, int, 0, "", in(0.0, 8.0),                                                                   \
    "vector width of the classifier and feature kernels: 0 = the widest this CPU runs; 2, 4 or 8 caps it")

struct IntentionConfig {
  SHARC_PARAMETERS(SHARC_INTENTION_PARAMETERS)

  void validate() const;
};

//! Filtered classification state of one planned or virtual path.
struct ClassificationState {
  Features features{};
  Posteriors posteriors{};  //!< filtered; the first num_classes entries are valid
  Behaviour behaviour = Behaviour::None;
  int decided = -1;          //!< the decided class (IntentionConfig::decision_margin); -1 before the first
  bool primed = false;       //!< false until the first classification (filter and memory start from it)
  //! Direction memory (DirectionMemoryConfig): impulse-weighted mean of cos and sin of the angle.
  double memory_cos = 0.0;
  double memory_sin = 1.0;
  bool memory_started = false;  //!< a force has been seen since the path's first classification
  double no_force_time = 0.0;  //!< how long the force has been zero [s]
};

//! One step of a path's direction memory (DirectionMemoryConfig) with this cycle's features; while
//! `state.primed` is false (a new path or decision) it starts from them. noexcept, allocation-free.
void advance_direction_memory(const DirectionMemoryConfig& config, double dt, const Features& features,
                              ClassificationState& state) noexcept;

//! The classifier and what its classes mean to the controller. Const after construction: the state a
//! classification updates is the caller's ClassificationState, the scratch its MlpWorkspace.
class IntentionEstimator {
 public:
  //! Without a model every classification yields Behaviour::None. Throws ConfigError when the model's
  //! feature_names are none of kFeatureNames, kMemoryInputNames, kRichInputNames (a model trained on
  //! another input order would be fed swapped inputs) or a class has no behaviour.
  IntentionEstimator(const IntentionConfig& config, std::optional<MlpModel> model);

  //! Scratch for classify() and raw_posteriors(), sized for this model (empty without one).
  [[nodiscard]] MlpWorkspace workspace() const;

  //! Classifies `features` and updates the filtered `state`. noexcept, allocation-free. A rich model
  //! (kRichInputNames) also reads `rich` and the path's direction (start -> goal).
  void classify(double dt, const Features& features, ClassificationState& state, MlpWorkspace& workspace,
                const RichCycle& rich = {}, const Vec3& path_direction = Vec3::Zero()) const noexcept;
  //! classify() in three steps, for many paths per cycle: prepare_inputs() per path (advances its
  //! direction memory, writes the model's num_inputs() values), the unfiltered posteriors of all of
  //! them in one batched forward pass (raw_posteriors(): MlpClassifier::classify_batch, `inputs` holding
  //! `count` rows of num_inputs() values, `raw` receiving kMaxClasses values per path), then
  //! update_state() per path. Together they give what classify() gives, to rounding (1e-15). Each once
  //! per cycle and path, in this order. No model: no-ops.
  void prepare_inputs(double dt, const Features& features, ClassificationState& state, double* inputs,
                      const RichCycle& rich = {}, const Vec3& path_direction = Vec3::Zero()) const noexcept;
  void raw_posteriors(std::size_t count, const double* inputs, double* raw, MlpWorkspace& workspace) const noexcept;
  //! The posterior filter, the no-contact gate and the class -> behaviour step, given raw (unfiltered)
  //! posteriors (num_classes() values).
  void update_state(double dt, const Features& features, const double* raw, ClassificationState& state) const noexcept;
  //! prepare_inputs() and update_state() for `count` paths, the i-th being *states[i] with features[i],
  //! inputs row i (num_inputs() values), raw row i (kMaxClasses values): one call each per cycle. The
  //! i-th path runs `path_start` -> ends[i] (read by a rich model only; null: no direction).
  void prepare_inputs(double dt, std::size_t count, const Features* features, ClassificationState* const* states,
                      double* inputs, const RichCycle& rich = {}, const Vec3* path_start = nullptr,
                      const Vec3* ends = nullptr) const noexcept;
  void update_states(double dt, std::size_t count, const Features* features, const double* raw,
                     ClassificationState* const* states) const noexcept;
  //! Inputs the model reads per classification (num_inputs(layout())).
  [[nodiscard]] std::size_t num_inputs() const noexcept { return sharc::num_inputs(layout_); }
  //! The direction memory is read (Memory and Rich layouts).
  [[nodiscard]] bool uses_memory() const noexcept { return uses_memory_; }
  [[nodiscard]] InputLayout layout() const noexcept { return layout_; }

  [[nodiscard]] bool has_model() const noexcept { return classifier_.has_value(); }
  [[nodiscard]] std::size_t num_classes() const noexcept;
  //! Behaviour of class index `k`.
  [[nodiscard]] Behaviour behaviour_of(std::size_t k) const noexcept { return behaviour_of_class_[k]; }
  //! Index of the first class mapped to `b`, or -1.
  [[nodiscard]] int class_of(Behaviour b) const noexcept;
  [[nodiscard]] const MlpClassifier* classifier() const noexcept {
    return classifier_ ? &*classifier_ : nullptr;
  }
  [[nodiscard]] const IntentionConfig& config() const noexcept { return config_; }
  //! Live change of the posterior filter's time constant, the decision margin and the no-contact time
  //! (validated by the caller).
  void set_thresholds(double posterior_time_constant, double decision_margin, double no_contact_time) noexcept {
    config_.posterior_time_constant = posterior_time_constant;
    config_.decision_margin = decision_margin;
    config_.no_contact_time = no_contact_time;
  }

 private:
  IntentionConfig config_;
  std::optional<MlpClassifier> classifier_;
  std::array<Behaviour, kMaxClasses> behaviour_of_class_{};
  bool uses_memory_ = false;
  InputLayout layout_ = InputLayout::Paper;
  DirectionMemoryConfig memory_{};
};

}  // namespace sharc
