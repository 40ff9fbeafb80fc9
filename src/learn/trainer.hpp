#pragma once
//! Backpropagation training of the intention classifier (Sec. 4: a 3-25-4 MLP "trained using the back
//! propagation function"). Softmax cross-entropy on the linear output layer, mini-batch Adam, inputs
//! standardised with the training rows' mean and standard deviation, early stopping on a validation
//! split of contiguous blocks (learn/folds.hpp). Deterministic for a given seed.

#include "learn/dataset.hpp"
#include "learn/metrics.hpp"
#include "sharc/features.hpp"
#include "sharc/mlp.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace sharc::learn {

//! The recognisers `sharc train --arch` knows. Paper: the paper's 3-25-C MLP on the three features
//! (Sec. 4). Memory: the same MLP on the three features and the direction memory (5-25-C,
//! DirectionMemoryConfig), the best measured on the lab recordings' class-block CV (docs/LEARNING.md).
enum class Arch : std::uint8_t { Paper, Memory };

struct TrainOptions {
  std::vector<int> hidden{25};           //!< hidden layer widths (the paper: one layer of 25)
  //! Read the direction memory too (kMemoryInputNames, sharc/features.hpp): its inputs are computed by
  //! streaming the rows in order with `stream` (learn/stream.hpp), as the controller computes them.
  bool direction_memory = false;
  //! With the direction memory: read the rich inputs too (kRichInputNames; `sharc train --features
  //! rich`), computed from the rows' motion columns as the controller computes them online.
  bool rich_inputs = false;
  DirectionMemoryConfig memory{};
  StreamOptions stream{};
  Activation activation = Activation::Tanh;
  int max_epochs = 200;
  int batch_size = 64;
  double learning_rate = 3e-3;           //!< Adam step size
  double weight_decay = 1e-5;            //!< L2 penalty on the weights (not the biases)
  double validation_fraction = 0.15;     //!< tail of each class held out for early stopping; 0: none
  int patience = 20;                     //!< epochs without a better validation loss before stopping
  bool balance_classes = false;          //!< weight each class's loss by n / (classes n_c)
  std::uint64_t seed = 1;
};

struct EpochReport {
  int epoch = 0;
  double train_loss = 0.0;
  double validation_loss = 0.0;      //!< NaN without a validation split
  double validation_accuracy = 0.0;  //!< NaN without a validation split
};

struct TrainResult {
  MlpModel model;
  int epochs_run = 0;
  int best_epoch = 0;  //!< epoch whose weights were kept (1-based)
  double validation_loss = 0.0;
  double validation_accuracy = 0.0;
  double train_accuracy = 0.0;
  std::size_t train_rows = 0;
  std::size_t validation_rows = 0;
  std::vector<EpochReport> history;
};

//! The inputs and widths of `arch` (the rest of `options` unchanged).
void apply_arch(Arch arch, TrainOptions& options);

//! Throws std::invalid_argument for options out of range or data with fewer than two classes.
[[nodiscard]] TrainResult train_mlp(const Dataset& data, const TrainOptions& options,
                                    const std::function<void(const EpochReport&)>& on_epoch = {});

//! Glorot-uniform initialised layers n_in -> hidden... -> n_out (last layer linear).
[[nodiscard]] std::vector<DenseLayer> init_layers(int n_in, const std::vector<int>& hidden, int n_out,
                                                  Activation activation, std::uint64_t seed);

//! Mean weighted softmax cross-entropy of `layers` on the columns of `inputs` (already standardised,
//! n_in x batch) plus 0.5 weight_decay sum ||W||^2, and its gradient with respect to every weight and
//! bias (written into `gradient`, resized to match). `weights` may be empty (all 1).
double loss_and_gradient(const std::vector<DenseLayer>& layers, const Eigen::MatrixXd& inputs,
                         const std::vector<int>& labels, const std::vector<double>& weights,
                         double weight_decay, std::vector<DenseLayer>& gradient);

//! Loss only (no gradient), same definition.
[[nodiscard]] double loss(const std::vector<DenseLayer>& layers, const Eigen::MatrixXd& inputs,
                          const std::vector<int>& labels, const std::vector<double>& weights, double weight_decay);

}  // namespace sharc::learn
