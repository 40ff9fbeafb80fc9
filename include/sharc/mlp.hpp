#pragma once
//! Multi-layer perceptron inference for the intention classifier (Sec. 4: 3-25-4 by default). Layer
//! sizes come from the model; all buffers are sized when the classifier is built, so `classify()`
//! never allocates. classify() runs on a packed copy of the weights (rows padded to blocks of four,
//! column-major, bias first) with a vectorisable exp/tanh accurate to a few ulp: it runs once per
//! candidate target every control cycle, so it dominates update().

#include "sharc/types.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sharc {

enum class Activation : std::uint8_t { Tanh, Relu, Sigmoid, Linear };

[[nodiscard]] std::string_view to_string(Activation a) noexcept;
//! Returns false if `name` is not one of "tanh", "relu", "sigmoid", "linear".
[[nodiscard]] bool activation_from_string(std::string_view name, Activation& out) noexcept;

struct DenseLayer {
  Eigen::MatrixXd weights;  //!< outputs x inputs
  Eigen::VectorXd bias;     //!< outputs
  Activation activation = Activation::Tanh;
};

//! A trained classifier as stored in a model file. The last layer's outputs are logits; posteriors are
//! their softmax. Inputs are standardised as (x - input_mean) / input_std before the first layer.
struct MlpModel {
  std::vector<DenseLayer> layers;
  Eigen::VectorXd input_mean;
  Eigen::VectorXd input_std;
  std::vector<std::string> class_names;
  std::vector<std::string> feature_names;  //!< optional; documents the expected input order

  [[nodiscard]] std::size_t num_inputs() const noexcept {
    return layers.empty() ? 0 : static_cast<std::size_t>(layers.front().weights.cols());
  }
  [[nodiscard]] std::size_t num_classes() const noexcept { return class_names.size(); }
  //! Throws ConfigError naming the inconsistent field (`model.layers[1].weights`, ...).
  void validate() const;
};

class MlpClassifier {
 public:
  explicit MlpClassifier(MlpModel model);

  //! Writes the class posteriors of `input` (num_inputs values) into `posteriors`
  //! (num_classes values). noexcept, allocation-free.
  void classify(const double* input, double* posteriors) noexcept;

  [[nodiscard]] const MlpModel& model() const noexcept { return model_; }
  [[nodiscard]] std::size_t num_inputs() const noexcept { return model_.num_inputs(); }
  [[nodiscard]] std::size_t num_classes() const noexcept { return model_.num_classes(); }

 private:
  //! Where one layer lives in `packed_`: bias (rows_padded values), then each input's column.
  struct PackedLayer {
    std::size_t offset = 0;
    std::size_t rows = 0;
    std::size_t rows_padded = 0;  //!< rows rounded up to a multiple of 4; padding weights are zero
    std::size_t cols = 0;
    Activation activation = Activation::Linear;
  };
  void pack();

  MlpModel model_;
  std::vector<double> packed_;
  std::vector<PackedLayer> layers_;
  std::vector<double> buffer_a_;  //!< layer activations, ping-ponged (widest padded layer)
  std::vector<double> buffer_b_;
};

}  // namespace sharc
