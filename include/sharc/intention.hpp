#pragma once
//! Operator intention estimation (Sec. 4): features -> MLP posteriors -> optional causal filter ->
//! behaviour. Which class name means which controller behaviour is configuration, so a model trained on
//! another label set (e.g. the lab recordings' `opposite_deviation`) drives the same controller.

#include "sharc/features.hpp"
#include "sharc/mlp.hpp"
#include "sharc/status.hpp"

#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace sharc {

struct IntentionConfig {
  //! Time constant of the first-order filter on the class posteriors [s]; 0 disables it. Causal:
  //! p_f += dt / (T + dt) (p - p_f), which keeps p_f a probability distribution.
  double posterior_time_constant = 0.05;
  //! Class name (as in the model) -> behaviour. Default: the paper's four classes (Table 1) and the
  //! lab recordings' extra class.
  std::vector<std::pair<std::string, Behaviour>> class_behaviours{
      {"accompany", Behaviour::Accompany},
      {"opposite", Behaviour::Opposite},
      {"coinciding", Behaviour::Coinciding},
      {"coinciding_deviation", Behaviour::CoincidingDeviation},
      {"opposite_deviation", Behaviour::Opposite},
  };

  void validate() const;
};

//! Filtered classification state of one planned or virtual path.
struct ClassificationState {
  Features features{};
  Posteriors posteriors{};  //!< filtered; the first num_classes entries are valid
  Behaviour behaviour = Behaviour::None;
  bool primed = false;       //!< false until the first classification (filter initialised from it)
};

class IntentionEstimator {
 public:
  //! Without a model every classification yields Behaviour::None.
  IntentionEstimator(const IntentionConfig& config, std::optional<MlpModel> model);

  //! Classifies `features` and updates the filtered `state`. noexcept, allocation-free.
  void classify(double dt, const Features& features, ClassificationState& state) noexcept;
  //! classify() in two steps, for many paths per cycle: the unfiltered posteriors of all of them in one
  //! batched forward pass (MlpClassifier::classify_batch; `inputs` is scratch of 3 values per path,
  //! `raw` receives kMaxClasses values per path), then update_state() per path. Together they give what
  //! classify() gives, to rounding (1e-15). No model: no-op.
  void raw_posteriors(std::span<const Features> features, std::span<double> inputs, std::span<double> raw) noexcept;
  //! The posterior filter and the class -> behaviour step, given raw (unfiltered) posteriors
  //! (num_classes() values).
  void update_state(double dt, const Features& features, const double* raw, ClassificationState& state) noexcept;

  [[nodiscard]] bool has_model() const noexcept { return classifier_.has_value(); }
  [[nodiscard]] std::size_t num_classes() const noexcept;
  //! Behaviour of class index `k`.
  [[nodiscard]] Behaviour behaviour_of(std::size_t k) const noexcept { return behaviour_of_class_[k]; }
  //! Index of the first class mapped to `b`, or -1.
  [[nodiscard]] int class_of(Behaviour b) const noexcept;
  [[nodiscard]] const MlpClassifier* classifier() const noexcept {
    return classifier_ ? &*classifier_ : nullptr;
  }

 private:
  IntentionConfig config_;
  std::optional<MlpClassifier> classifier_;
  std::array<Behaviour, kMaxClasses> behaviour_of_class_{};
};

}  // namespace sharc
