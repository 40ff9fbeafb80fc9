#include "sharc/mlp.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sharc {

std::string_view to_string(Activation a) noexcept {
  switch (a) {
    case Activation::Tanh: return "tanh";
    case Activation::Relu: return "relu";
    case Activation::Sigmoid: return "sigmoid";
    case Activation::Linear: return "linear";
  }
  return "unknown";
}

bool activation_from_string(std::string_view name, Activation& out) noexcept {
  for (auto a : {Activation::Tanh, Activation::Relu, Activation::Sigmoid, Activation::Linear}) {
    if (to_string(a) == name) {
      out = a;
      return true;
    }
  }
  return false;
}

void MlpModel::validate() const {
  // Generous bounds: a classifier this small never needs more; larger sizes mean a corrupt file.
  constexpr Eigen::Index kMaxWidth = 4096;
  if (layers.empty()) throw ConfigError("model.layers", "at least one layer is required");
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const auto& layer = layers[l];
    const std::string name = "model.layers[" + std::to_string(l) + "]";
    if (layer.weights.rows() < 1 || layer.weights.cols() < 1 || layer.weights.rows() > kMaxWidth ||
        layer.weights.cols() > kMaxWidth)
      throw ConfigError(name + ".weights", "size must be in [1, 4096] x [1, 4096]");
    if (layer.bias.size() != layer.weights.rows())
      throw ConfigError(name + ".bias", "has " + std::to_string(layer.bias.size()) + " values, expected " +
                                            std::to_string(layer.weights.rows()));
    if (l > 0 && layer.weights.cols() != layers[l - 1].weights.rows())
      throw ConfigError(name + ".weights", "has " + std::to_string(layer.weights.cols()) +
                                               " inputs but the previous layer has " +
                                               std::to_string(layers[l - 1].weights.rows()) + " outputs");
    if (!layer.weights.allFinite()) throw ConfigError(name + ".weights", "contains a non-finite value");
    if (!layer.bias.allFinite()) throw ConfigError(name + ".bias", "contains a non-finite value");
  }
  const auto n_in = layers.front().weights.cols();
  if (input_mean.size() != n_in)
    throw ConfigError("model.input_mean", "has " + std::to_string(input_mean.size()) + " values, expected " +
                                              std::to_string(n_in));
  if (input_std.size() != n_in)
    throw ConfigError("model.input_std", "has " + std::to_string(input_std.size()) + " values, expected " +
                                             std::to_string(n_in));
  if (!input_mean.allFinite()) throw ConfigError("model.input_mean", "contains a non-finite value");
  for (Eigen::Index i = 0; i < n_in; ++i)
    if (!(std::isfinite(input_std[i]) && input_std[i] > 0.0))
      throw ConfigError("model.input_std[" + std::to_string(i) + "]", "must be finite and > 0");
  const auto n_out = static_cast<std::size_t>(layers.back().weights.rows());
  if (class_names.size() != n_out)
    throw ConfigError("model.class_names", "has " + std::to_string(class_names.size()) +
                                               " names but the output layer has " + std::to_string(n_out));
  if (n_out < 2 || n_out > kMaxClasses)
    throw ConfigError("model.class_names", "the number of classes must be in [2, " +
                                               std::to_string(kMaxClasses) + "]");
  for (std::size_t i = 0; i < class_names.size(); ++i) {
    if (class_names[i].empty()) throw ConfigError("model.class_names[" + std::to_string(i) + "]", "is empty");
    for (std::size_t j = 0; j < i; ++j)
      if (class_names[j] == class_names[i])
        throw ConfigError("model.class_names[" + std::to_string(i) + "]", "duplicates '" + class_names[i] + "'");
  }
  if (!feature_names.empty() && feature_names.size() != static_cast<std::size_t>(n_in))
    throw ConfigError("model.feature_names", "must name every input or be absent");
}

MlpClassifier::MlpClassifier(MlpModel model) : model_(std::move(model)) {
  model_.validate();
  pack();
}

void MlpClassifier::pack() {
  constexpr std::size_t kBlock = 4;
  std::size_t size = 0;
  std::size_t width = static_cast<std::size_t>(model_.layers.front().weights.cols());
  layers_.clear();
  for (std::size_t l = 0; l < model_.layers.size(); ++l) {
    const auto& layer = model_.layers[l];
    PackedLayer p;
    p.offset = size;
    p.rows = static_cast<std::size_t>(layer.weights.rows());
    p.rows_padded = (p.rows + kBlock - 1) / kBlock * kBlock;
    p.cols = static_cast<std::size_t>(layer.weights.cols());
    // The last layer's outputs are logits whatever the file says: softmax is applied to them.
    p.activation = l + 1 == model_.layers.size() ? Activation::Linear : layer.activation;
    size += p.rows_padded * (p.cols + 1);
    width = std::max(width, p.rows_padded);
    layers_.push_back(p);
  }
  packed_.assign(size, 0.0);
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const auto& layer = model_.layers[l];
    const PackedLayer& p = layers_[l];
    double* w = packed_.data() + p.offset;
    for (std::size_t r = 0; r < p.rows; ++r) {
      w[r] = layer.bias[static_cast<Eigen::Index>(r)];
      for (std::size_t c = 0; c < p.cols; ++c)
        w[(c + 1) * p.rows_padded + r] = layer.weights(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
    }
  }
  buffer_a_.assign(width, 0.0);
  buffer_b_.assign(width, 0.0);
}

namespace {

constexpr std::size_t kBlock = 4;

// Two doubles in one SSE2 / NEON register (GCC and Clang vector extensions; plain C++ would leave
// the activation scalar, and std::exp / std::tanh are opaque library calls the compiler cannot
// vectorise). Elementwise arithmetic; scalar operands are broadcast.
using V2d = double __attribute__((vector_size(16)));
using V2u = std::uint64_t __attribute__((vector_size(16)));

inline V2d load2(const double* p) noexcept {
  V2d v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store2(double* p, V2d v) noexcept { std::memcpy(p, &v, sizeof v); }

// Clamps to [lo, hi]; a NaN passes through (and so propagates as it did with std::tanh). SSE2's
// max/min return their second operand when either is NaN, which is exactly this.
inline V2d clamp(V2d x, double lo, double hi) noexcept {
#if defined(__SSE2__)
  return _mm_min_pd(_mm_set1_pd(hi), _mm_max_pd(_mm_set1_pd(lo), x));
#else
  x = x < lo ? V2d{lo, lo} : x;
  return x > hi ? V2d{hi, hi} : x;
#endif
}

// exp(x) for x in [-708, 708] (callers clamp). x = n ln2 + r with |r| <= ln2/2, ln2 in two parts so
// that n ln2 is exact (Cody-Waite); exp(r) by its Taylor series to degree 12 (truncation below 2e-16
// relative); 2^n written straight into the exponent bits. Error: a few ulp.
inline V2d exp_bounded(V2d x) noexcept {
  constexpr double kLog2e = 0x1.71547652b82fep0;
  constexpr double kLn2Hi = 0x1.62e42fefa3800p-1;  // trailing zero bits: n * kLn2Hi is exact
  constexpr double kLn2Lo = 0x1.ef35793c76730p-45;
  constexpr double kRound = 0x1.8p52;  // adding it rounds to an integer kept in the low mantissa bits
  const V2d shifted = x * kLog2e + kRound;
  const V2d n = shifted - kRound;
  const V2d r = (x - n * kLn2Hi) - n * kLn2Lo;
  V2d p = r * (1.0 / 479001600.0) + 1.0 / 39916800.0;  // 1/12!, 1/11!, ...
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // The low 12 bits of `shifted` hold n (two's complement); n + 1023 is the biased exponent of 2^n.
  const V2u biased = (std::bit_cast<V2u>(shifted) + 1023u) << 52;
  return p * std::bit_cast<V2d>(biased);
}

// tanh(x) = (e^2x - 1) / (e^2x + 1). |tanh(x)| rounds to 1 beyond |x| = 19.1, so clamping at 20 changes
// nothing; near 0 the absolute error stays at a few 1e-17.
inline V2d tanh_fast(V2d x) noexcept {
  const V2d e = exp_bounded(2.0 * clamp(x, -20.0, 20.0));
  return (e - 1.0) / (e + 1.0);
}

template <Activation A>
inline V2d activate(V2d v) noexcept {
  if constexpr (A == Activation::Tanh) return tanh_fast(v);
  if constexpr (A == Activation::Relu) return v < 0.0 ? V2d{0.0, 0.0} : v;
  if constexpr (A == Activation::Sigmoid) return 1.0 / (1.0 + exp_bounded(clamp(-v, -708.0, 708.0)));
  return v;
}

// out = activation(W in + b) for one packed layer, four rows at a time. Even and odd inputs go to
// separate accumulators so a long row (the output layer reads 25 inputs) is two dependency chains,
// not one.
template <Activation A>
void dense(const double* w, std::size_t rows_padded, std::size_t cols, const double* in, double* out) noexcept {
  for (std::size_t r0 = 0; r0 < rows_padded; r0 += kBlock) {
    V2d lo = load2(w + r0), hi = load2(w + r0 + 2);
    V2d lo_odd = {0.0, 0.0}, hi_odd = {0.0, 0.0};
    const double* column = w + rows_padded + r0;
    std::size_t c = 0;
    for (; c + 1 < cols; c += 2, column += 2 * rows_padded) {
      lo += load2(column) * in[c];
      hi += load2(column + 2) * in[c];
      lo_odd += load2(column + rows_padded) * in[c + 1];
      hi_odd += load2(column + rows_padded + 2) * in[c + 1];
    }
    if (c < cols) {
      lo += load2(column) * in[c];
      hi += load2(column + 2) * in[c];
    }
    store2(out + r0, activate<A>(lo + lo_odd));
    store2(out + r0 + 2, activate<A>(hi + hi_odd));
  }
}

// The same for a layer of exactly three inputs, unrolled: the first layer of every model the controller
// accepts (force_norm, angle, distance).
template <Activation A>
void dense3(const double* w, std::size_t rows_padded, const double* in, double* out) noexcept {
  const double x0 = in[0], x1 = in[1], x2 = in[2];
  const double* c0 = w + rows_padded;
  const double* c1 = c0 + rows_padded;
  const double* c2 = c1 + rows_padded;
  for (std::size_t r = 0; r < rows_padded; r += 2) {
    const V2d z = load2(w + r) + load2(c0 + r) * x0 + load2(c1 + r) * x1 + load2(c2 + r) * x2;
    store2(out + r, activate<A>(z));
  }
}

// Softmax of n logits (n <= kMaxClasses), shifted by their maximum so exp() cannot overflow;
// differences below -708 (a posterior below 1e-307) are clamped there.
void softmax(const double* logits, std::size_t n, double* posteriors) noexcept {
  double max_logit = logits[0];
  for (std::size_t k = 1; k < n; ++k) max_logit = logits[k] > max_logit ? logits[k] : max_logit;
  double e[kMaxClasses + 1] = {};
  for (std::size_t k = 0; k < n; k += 2) {
    const V2d d = V2d{logits[k], k + 1 < n ? logits[k + 1] : max_logit} - max_logit;
    store2(e + k, exp_bounded(clamp(d, -708.0, 0.0)));
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += e[k];
  for (std::size_t k = 0; k < n; ++k) posteriors[k] = e[k] / sum;
}

}  // namespace

void MlpClassifier::classify(const double* input, double* posteriors) noexcept {
  double* in = buffer_a_.data();
  double* out = buffer_b_.data();
  const std::size_t n_in = layers_.front().cols;
  const double* mean = model_.input_mean.data();
  const double* stddev = model_.input_std.data();
  for (std::size_t i = 0; i < n_in; ++i) in[i] = (input[i] - mean[i]) / stddev[i];
  for (const PackedLayer& layer : layers_) {
    const double* w = packed_.data() + layer.offset;
    const std::size_t rp = layer.rows_padded;
    if (layer.cols == 3) {
      switch (layer.activation) {
        case Activation::Tanh: dense3<Activation::Tanh>(w, rp, in, out); break;
        case Activation::Relu: dense3<Activation::Relu>(w, rp, in, out); break;
        case Activation::Sigmoid: dense3<Activation::Sigmoid>(w, rp, in, out); break;
        case Activation::Linear: dense3<Activation::Linear>(w, rp, in, out); break;
      }
    } else {
      switch (layer.activation) {
        case Activation::Tanh: dense<Activation::Tanh>(w, rp, layer.cols, in, out); break;
        case Activation::Relu: dense<Activation::Relu>(w, rp, layer.cols, in, out); break;
        case Activation::Sigmoid: dense<Activation::Sigmoid>(w, rp, layer.cols, in, out); break;
        case Activation::Linear: dense<Activation::Linear>(w, rp, layer.cols, in, out); break;
      }
    }
    std::swap(in, out);
  }
  softmax(in, layers_.back().rows, posteriors);
}

}  // namespace sharc
