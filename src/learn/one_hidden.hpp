#pragma once
//! The trainer's inner loop for the paper's network shape, one tanh hidden layer and a softmax output,
//! written on vectors with one training row per lane (the controller's SIMD helpers and kernels). The
//! general Eigen path (trainer.cpp) computes the same loss and gradient for any shape; this one is
//! several times faster because nothing is packed, padded or allocated per mini-batch.

#include "sharc/mlp.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace sharc::learn::detail {

//! True if `layers` is n_in -> tanh(H) -> C logits with C <= kMaxClasses.
[[nodiscard]] bool one_hidden_tanh(const std::vector<DenseLayer>& layers) noexcept;

//! Reusable buffers of one_hidden_loss_and_gradient (sized on first use).
struct OneHiddenScratch {
  std::vector<double> hidden;        // H x lanes activations of the current block
  std::vector<double> accumulators;  // per-lane gradient sums, reduced once per batch
};

//! Weighted softmax cross-entropy summed over the rows of `x` (feature-major: x[c * n + i] is feature c
//! of row i), and its gradient summed and multiplied by `scale`, written into `gradient` (weights and
//! biases of both layers; weight decay not included). `weights` may be empty (all 1). Requires
//! one_hidden_tanh(layers).
double one_hidden_loss_and_gradient(const std::vector<DenseLayer>& layers, const double* x, std::size_t n,
                                    std::span<const int> labels, std::span<const double> weights, double scale,
                                    std::vector<DenseLayer>& gradient, OneHiddenScratch& scratch);

}  // namespace sharc::learn::detail
