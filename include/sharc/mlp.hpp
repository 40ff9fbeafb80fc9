#pragma once
//! Multi-layer perceptron inference for the intention classifier (Sec. 4: 3-25-4 by default). Layer
//! sizes come from the model; all buffers are sized when the classifier is built, so `classify()`
//! never allocates. classify() runs on a packed copy of the weights (column-major, rows padded to the
//! vector width, bias first) with a vectorised exp/tanh accurate to a few ulp, on the widest vectors
//! the CPU has (SSE2/NEON, AVX2, AVX-512): it runs once per candidate target every control cycle, so
//! it dominates update().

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

namespace detail {
//! Where one layer lives in MlpClassifier's packed weights: bias (rows_padded values), then each
//! input's column of rows_padded weights; padding rows are zero.
struct MlpPackedLayer {
  std::size_t offset = 0;
  std::size_t rows = 0;
  std::size_t rows_padded = 0;  //!< rows rounded up to the kernel's vector width
  std::size_t cols = 0;
  Activation activation = Activation::Linear;
};
}  // namespace detail

class MlpClassifier {
 public:
  explicit MlpClassifier(MlpModel model);

  //! Writes the class posteriors of `input` (num_inputs values) into `posteriors`
  //! (num_classes values). noexcept, allocation-free.
  void classify(const double* input, double* posteriors) noexcept;
  //! classify() for `count` inputs at once: `inputs` holds count rows of num_inputs values, row i's
  //! posteriors go to posteriors[i * posteriors_stride ...]. Each row's result equals classify()'s to
  //! rounding (1e-15: the AVX-512 one-input path sums in another order);
  //! for the paper's shape the inputs ride the vector lanes (8 candidates: one pass), several times
  //! cheaper per input than one call each. noexcept, allocation-free.
  void classify_batch(std::size_t count, const double* inputs, double* posteriors,
                      std::size_t posteriors_stride) noexcept;

  [[nodiscard]] const MlpModel& model() const noexcept { return model_; }
  [[nodiscard]] std::size_t num_inputs() const noexcept { return model_.num_inputs(); }
  [[nodiscard]] std::size_t num_classes() const noexcept { return model_.num_classes(); }

 private:
  void pack();

  MlpModel model_;
  int simd_width_ = 2;  //!< doubles per vector of the kernel chosen for this CPU (2, 4 or 8)
  std::vector<double> packed_;
  std::vector<detail::MlpPackedLayer> layers_;
  std::vector<double> buffer_a_;  //!< layer activations, ping-ponged (widest padded layer)
  std::vector<double> buffer_b_;
};

}  // namespace sharc
