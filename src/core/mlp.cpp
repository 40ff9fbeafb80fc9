#include "sharc/mlp.hpp"

#include "sharc/config_error.hpp"
#include "sharc/vector_math.hpp"
#include "simd.hpp"

#ifdef SHARC_SIMD_X86_KERNELS
#include <immintrin.h>
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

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
    if (l + 1 == layers.size() && layer.activation != Activation::Linear)
      throw ConfigError(name + ".activation", "is '" + std::string(to_string(layer.activation)) +
                                                  "'; the output layer gives logits (softmax follows): only 'linear'");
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
  if (!(std::isfinite(memory.impulse) && memory.impulse > 0.0))
    throw ConfigError("model.direction_memory.impulse", "must be > 0 [N s]");
  if (!(std::isfinite(memory.hold_time) && memory.hold_time >= 0.0))
    throw ConfigError("model.direction_memory.hold_time", "must be >= 0 [s] (0: none)");
}

namespace {

using namespace simd;

template <int W, Activation A>
[[gnu::always_inline]] inline Vd<W> activate(Vd<W> v) noexcept {
  if constexpr (A == Activation::Tanh) return tanh_fast<W>(v);
  if constexpr (A == Activation::Relu) return v < 0.0 ? splat<W>(0.0) : v;
  if constexpr (A == Activation::Sigmoid) return 1.0 / (1.0 + exp_bounded<W>(clamp<W>(-v, -708.0, 708.0)));
  return v;
}

// out = activation(W in + b) for one packed layer, W rows at a time. Four accumulators over the
// inputs so that a long row (the output layer reads 25 inputs) is four short dependency chains.
template <int W, Activation A>
[[gnu::always_inline]] inline void dense(const double* w, std::size_t rows_padded, std::size_t cols,
                                         const double* in, double* out) noexcept {
  for (std::size_t r0 = 0; r0 < rows_padded; r0 += W) {
    const double* column = w + rows_padded + r0;
    Vd<W> a0 = load<W>(w + r0), a1 = splat<W>(0.0), a2 = splat<W>(0.0), a3 = splat<W>(0.0);
    std::size_t c = 0;
    for (; c + 4 <= cols; c += 4, column += 4 * rows_padded) {
      a0 += load<W>(column) * in[c];
      a1 += load<W>(column + rows_padded) * in[c + 1];
      a2 += load<W>(column + 2 * rows_padded) * in[c + 2];
      a3 += load<W>(column + 3 * rows_padded) * in[c + 3];
    }
    for (; c < cols; ++c, column += rows_padded) a0 += load<W>(column) * in[c];
    store<W>(out + r0, activate<W, A>((a0 + a1) + (a2 + a3)));
  }
}

// The same for a layer of exactly three inputs, unrolled: the first layer of every model the controller
// accepts (force_norm, angle, distance).
template <int W, Activation A>
[[gnu::always_inline]] inline void dense3(const double* w, std::size_t rows_padded, double x0, double x1, double x2,
                                          double* out) noexcept {
  const double* c0 = w + rows_padded;
  const double* c1 = c0 + rows_padded;
  const double* c2 = c1 + rows_padded;
  for (std::size_t r = 0; r < rows_padded; r += W) {
    const Vd<W> z = load<W>(w + r) + load<W>(c0 + r) * x0 + load<W>(c1 + r) * x1 + load<W>(c2 + r) * x2;
    store<W>(out + r, activate<W, A>(z));
  }
}

constexpr double kNoShiftBound = 700.0;

// Softmax of the logits, shifted by their maximum (when needed) so exp() cannot overflow; differences below -708
// (a posterior below 1e-307) are clamped there. Reads whole vectors: the logits' padding is ignored.
// Infinite logits (a model file may hold weights of 1e300) are clamped to +-1e300 first, so inf - inf
// cannot turn the posteriors into NaN; a NaN logit still propagates.
template <int W>
[[gnu::always_inline]] inline void softmax(const double* logits, std::size_t n, double* posteriors) noexcept {
  n = std::min(n, kMaxClasses);  // validate() guarantees it; said here so the compiler sees the bound
  double l[kMaxClasses + kMaxWidth];
  for (std::size_t k = 0; k < n; k += W) store<W>(l + k, clamp<W>(load<W>(logits + k), -1e300, 1e300));
  // Logits within +-700 need no shift: e^l can neither overflow (8 e^700 < DBL_MAX) nor go subnormal,
  // and the maximum, a serial chain on the critical path, is not needed. Otherwise shift by it.
  bool fits = true;
  for (std::size_t k = 0; k < n; ++k) fits = fits && l[k] >= -kNoShiftBound && l[k] <= kNoShiftBound;
  double shift = 0.0;
  if (!fits) {
    shift = l[0];
    for (std::size_t k = 1; k < n; ++k) shift = l[k] > shift ? l[k] : shift;
  }
  double e[kMaxClasses + kMaxWidth];
  for (std::size_t k = 0; k < n; k += W)
    store<W>(e + k, exp_bounded<W>(clamp<W>(load<W>(l + k) - shift, -708.0, 708.0)));
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += e[k];
  const double inv_sum = 1.0 / sum;
  // Posteriors below 1e-300 are written as 0: e / sum can land among the subnormals, and arithmetic on
  // subnormals (here and in the posterior filter downstream) is microcoded, ~100x slower, which showed
  // up as bursts of 15 us update() calls.
  for (std::size_t k = 0; k < n; ++k) {
    const double p = e[k] * inv_sum;
    posteriors[k] = p < 1e-300 ? 0.0 : p;
  }
}

template <int W, Activation A>
[[gnu::always_inline]] inline void layer_forward(const MlpClassifier::PackedLayer& layer, const double* w,
                                                 const double* in, double* out) noexcept {
  if (layer.cols == 3) {
    dense3<W, A>(w, layer.rows_padded, in[0], in[1], in[2], out);
  } else {
    dense<W, A>(w, layer.rows_padded, layer.cols, in, out);
  }
}

// The whole forward pass and the softmax, for one vector width. `packed` starts with the input means
// and the reciprocals of the input standard deviations (a multiply is off the critical path where a
// divide is not; 1 ulp).
template <int W>
[[gnu::always_inline]] inline void forward(const MlpClassifier::PackedLayer* layers, std::size_t num_layers,
                                           const double* packed, const double* input, double* in, double* out,
                                           double* posteriors) noexcept {
  const std::size_t n_in = layers[0].cols;
  if (num_layers == 2 && n_in == 3 && layers[0].activation == Activation::Tanh) {
    // The paper's shape (features -> tanh -> logits), with nothing generic in the way: the standardised
    // inputs stay in registers, no per-layer dispatch.
    const double x0 = (input[0] - packed[0]) * packed[3];
    const double x1 = (input[1] - packed[1]) * packed[4];
    const double x2 = (input[2] - packed[2]) * packed[5];
    dense3<W, Activation::Tanh>(packed + layers[0].offset, layers[0].rows_padded, x0, x1, x2, in);
    dense<W, Activation::Linear>(packed + layers[1].offset, layers[1].rows_padded, layers[1].cols, in, out);
    softmax<W>(out, layers[1].rows, posteriors);
    return;
  }
  for (std::size_t i = 0; i < n_in; ++i) in[i] = (input[i] - packed[i]) * packed[n_in + i];
  for (std::size_t l = 0; l < num_layers; ++l) {
    const MlpClassifier::PackedLayer& layer = layers[l];
    const double* w = packed + layer.offset;
    switch (layer.activation) {
      case Activation::Tanh: layer_forward<W, Activation::Tanh>(layer, w, in, out); break;
      case Activation::Relu: layer_forward<W, Activation::Relu>(layer, w, in, out); break;
      case Activation::Sigmoid: layer_forward<W, Activation::Sigmoid>(layer, w, in, out); break;
      case Activation::Linear: layer_forward<W, Activation::Linear>(layer, w, in, out); break;
    }
    std::swap(in, out);
  }
  softmax<W>(in, layers[num_layers - 1].rows, posteriors);
}

// One tanh hidden layer of up to kMaxLaneInputs inputs (the paper's shape, or the paper's features with
// the direction memory) for up to B inputs at once, one input per vector lane (B <= W: a narrower vector
// for a short batch). Every operation is the one forward() does for one input, in the same order
// (dense3() for three inputs, dense()'s four partial sums otherwise), so each lane's posteriors equal
// classify()'s. C is the number of classes when known at compile time (0: read from the model): then the
// C x 4 partial sums of the output layer stay in registers, and four hidden units at a time, one per
// partial sum, give four independent tanh chains.
constexpr std::size_t kMaxLaneInputs = 8;

// `first`: when every lane holds the same first input (the force norm, common to all candidates), unit
// j's term of it, w0 + x0 w1, computed once instead of once per lane: the same operation on the same
// operands, so the same value.
template <int B, std::size_t NIn>
[[gnu::always_inline]] inline Vd<B> hidden_unit(const double* w0, std::size_t rp0, std::size_t n_in,
                                                 const Vd<B>* xv, const double* first, std::size_t j) noexcept {
  Vd<B> z;
  if (NIn == 3 && first != nullptr) {
    z = *first + xv[1] * w0[2 * rp0 + j] + xv[2] * w0[3 * rp0 + j];
  } else if (NIn == 3 || (NIn == 0 && n_in == 3)) {
    z = w0[j] + xv[0] * w0[rp0 + j] + xv[1] * w0[2 * rp0 + j] + xv[2] * w0[3 * rp0 + j];
  } else {
    Vd<B> a[4] = {splat<B>(w0[j]), splat<B>(0.0), splat<B>(0.0), splat<B>(0.0)};
    std::size_t c = 0;
    for (; c + 4 <= n_in; c += 4)
      for (std::size_t u = 0; u < 4; ++u) a[u] += splat<B>(w0[(c + u + 1) * rp0 + j]) * xv[c + u];
    for (; c < n_in; ++c) a[0] += splat<B>(w0[(c + 1) * rp0 + j]) * xv[c];
    z = (a[0] + a[1]) + (a[2] + a[3]);
  }
  return tanh_fast<B>(z);
}

template <int B, std::size_t C, std::size_t NIn, bool Shared = false>
[[gnu::always_inline]] inline void forward_lanes(const MlpClassifier::PackedLayer* layers, const double* packed,
                                                 const double* inputs, std::size_t n, double* posteriors,
                                                 std::size_t stride) noexcept {
  const MlpClassifier::PackedLayer& hidden = layers[0];
  const MlpClassifier::PackedLayer& output = layers[1];
  const std::size_t n_in = NIn > 0 ? NIn : std::min(hidden.cols, kMaxLaneInputs);
  // Standardised inputs, one vector per feature; unused lanes stay 0 and are never written back.
  double x[kMaxLaneInputs][B] = {};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < n_in; ++k) x[k][i] = (inputs[n_in * i + k] - packed[k]) * packed[n_in + k];
  Vd<B> xv[kMaxLaneInputs];
  for (std::size_t k = 0; k < n_in; ++k) xv[k] = load<B>(x[k]);
  const double* w0 = packed + hidden.offset;
  const double* w1 = packed + output.offset;
  const std::size_t rp0 = hidden.rows_padded, rp1 = output.rows_padded;
  const std::size_t classes = C > 0 ? C : std::min(output.rows, kMaxClasses);
  constexpr std::size_t kSlots = C > 0 ? C : kMaxClasses;
  // Four partial sums per class over the hidden units, as dense() keeps them.
  Vd<B> acc[kSlots][4];
  for (std::size_t k = 0; k < classes; ++k) {
    acc[k][0] = splat<B>(w1[k]);
    acc[k][1] = acc[k][2] = acc[k][3] = splat<B>(0.0);
  }
  const std::size_t blocked = hidden.rows / 4 * 4;  // dense() adds the remainder to its first sum
  // The hidden units a chunk at a time, then their terms of the output layer: the tanh chains need
  // the registers the exp's constants take, the C x 4 sums need as many again; apart, neither spills.
  constexpr std::size_t kChunk = 32;
  std::size_t j = 0;
  double first[kChunk];
  for (; j < blocked; j += kChunk) {
    const std::size_t chunk = std::min(kChunk, blocked - j);
    if constexpr (Shared)
      for (std::size_t u = 0; u < chunk; ++u) first[u] = w0[j + u] + x[0][0] * w0[rp0 + j + u];
    Vd<B> h[kChunk];
    for (std::size_t u = 0; u < chunk; ++u)
      h[u] = hidden_unit<B, NIn>(w0, rp0, n_in, xv, Shared ? first + u : nullptr, j + u);
    for (std::size_t u0 = 0; u0 < chunk; u0 += 4) {
      for (std::size_t u = 0; u < 4; ++u) {
        const double* column = w1 + (j + u0 + u + 1) * rp1;
        for (std::size_t k = 0; k < classes; ++k) acc[k][u] += h[u0 + u] * column[k];
      }
    }
  }
  j = blocked;
  for (; j < hidden.rows; ++j) {
    const Vd<B> h = hidden_unit<B, NIn>(w0, rp0, n_in, xv, nullptr, j);
    const double* column = w1 + (j + 1) * rp1;
    for (std::size_t k = 0; k < classes; ++k) acc[k][0] += h * column[k];
  }
  // Softmax per lane, as softmax() computes it.
  Vd<B> l[kSlots];
  for (std::size_t k = 0; k < classes; ++k)
    l[k] = clamp<B>((acc[k][0] + acc[k][1]) + (acc[k][2] + acc[k][3]), -1e300, 1e300);
  Vd<B> max_logit = l[0];
  for (std::size_t k = 1; k < classes; ++k) max_logit = l[k] > max_logit ? l[k] : max_logit;
  // softmax()'s shift, per lane: 0 when every logit of the lane is within +-kNoShiftBound.
  // (One comparison per select: GCC turns an AND of AVX-512 comparison masks under ?: into a scalar loop.)
  Vd<B> shift = splat<B>(0.0);
  for (std::size_t k = 0; k < classes; ++k) {
    shift = l[k] >= -kNoShiftBound ? shift : max_logit;  // NaN: shifted, as softmax() does
    shift = l[k] <= kNoShiftBound ? shift : max_logit;
  }
  Vd<B> sum = splat<B>(0.0);
  for (std::size_t k = 0; k < classes; ++k) {
    l[k] = exp_bounded<B>(clamp<B>(l[k] - shift, -708.0, 708.0));
    sum += l[k];
  }
  const Vd<B> inv_sum = 1.0 / sum;
  for (std::size_t k = 0; k < classes; ++k) {
    const Vd<B> q = l[k] * inv_sum;
    double p[B];
    store<B>(p, q < 1e-300 ? splat<B>(0.0) : q);
    for (std::size_t i = 0; i < n; ++i) posteriors[i * stride + k] = p[i];
  }
}

// The lanes for the paper's shape (three inputs, four classes: Table 1) with both known at compile time,
// or for any other count.
template <int B>
[[gnu::always_inline]] inline void forward_lanes(const MlpClassifier::PackedLayer* layers, const double* packed,
                                                 const double* inputs, std::size_t n, double* posteriors,
                                                 std::size_t stride) noexcept {
  if (layers[1].rows == 4 && layers[0].cols == 3) {
    bool shared = true;  // bit for bit
    for (std::size_t i = 1; i < n; ++i) shared = shared && std::memcmp(inputs + 3 * i, inputs, sizeof(double)) == 0;
    if (shared) {
      forward_lanes<B, 4, 3, true>(layers, packed, inputs, n, posteriors, stride);
    } else {
      forward_lanes<B, 4, 3>(layers, packed, inputs, n, posteriors, stride);
    }
  } else if (layers[1].rows == 4) {
    forward_lanes<B, 4, 0>(layers, packed, inputs, n, posteriors, stride);
  } else {
    forward_lanes<B, 0, 0>(layers, packed, inputs, n, posteriors, stride);
  }
}

// classify_batch() for one kernel width: full vectors of inputs, then the rest on the narrowest vector
// that holds it (a lone input takes forward(), whose vectors run over the hidden units instead).
template <int W>
[[gnu::always_inline]] inline void forward_batch(const MlpClassifier::PackedLayer* layers, std::size_t num_layers,
                                                 const double* packed, const double* inputs, std::size_t count,
                                                 double* a, double* b, double* posteriors,
                                                 std::size_t stride) noexcept {
  const std::size_t n_in = layers[0].cols;
  const bool lanes = num_layers == 2 && n_in <= kMaxLaneInputs && layers[0].activation == Activation::Tanh;
  std::size_t i = 0;
  if (lanes) {
    for (; i + W <= count; i += W) forward_lanes<W>(layers, packed, inputs + n_in * i, W, posteriors + i * stride, stride);
    const std::size_t rest = count - i;
    if constexpr (W >= 8) {
      if (rest > 4) {
        forward_lanes<8>(layers, packed, inputs + n_in * i, rest, posteriors + i * stride, stride);
        i = count;
      }
    }
    if constexpr (W >= 4) {
      if (count - i > 2) {
        forward_lanes<4>(layers, packed, inputs + n_in * i, count - i, posteriors + i * stride, stride);
        i = count;
      }
    }
    if (count - i == 2) {
      forward_lanes<2>(layers, packed, inputs + n_in * i, 2, posteriors + i * stride, stride);
      i = count;
    }
  }
  for (; i < count; ++i) forward<W>(layers, num_layers, packed, inputs + n_in * i, a, b, posteriors + i * stride);
}

using ForwardFn = void (*)(const MlpClassifier::PackedLayer*, std::size_t, const double*, const double*, double*,
                           double*, double*) noexcept;
using BatchFn = void (*)(const MlpClassifier::PackedLayer*, std::size_t, const double*, const double*, std::size_t,
                         double*, double*, double*, std::size_t) noexcept;
void batch_w2(const MlpClassifier::PackedLayer* l, std::size_t n, const double* w, const double* x, std::size_t count,
              double* a, double* b, double* p, std::size_t stride) noexcept {
  forward_batch<2>(l, n, w, x, count, a, b, p, stride);
}

void forward_w2(const MlpClassifier::PackedLayer* l, std::size_t n, const double* w, const double* x, double* a,
                double* b, double* p) noexcept {
  forward<2>(l, n, w, x, a, b, p);
}

// Whole-array exp / tanh for the trainer (sharc/vector_math.hpp). The tail shorter than a vector goes
// through a zero-padded copy.
template <int W, bool Tanh>
[[gnu::always_inline]] inline Vd<W> map_one(Vd<W> v) noexcept {
  if constexpr (Tanh) return tanh_fast<W>(v);
  return exp_bounded<W>(clamp<W>(v, -708.0, 708.0));
}
template <int W, bool Tanh>
[[gnu::always_inline]] inline void map_array(double* x, std::size_t n) noexcept {
  std::size_t i = 0;
  for (; i + W <= n; i += W) store<W>(x + i, map_one<W, Tanh>(load<W>(x + i)));
  if (i == n) return;
  double tail[W] = {};
  std::memcpy(tail, x + i, (n - i) * sizeof(double));
  store<W>(tail, map_one<W, Tanh>(load<W>(tail)));
  std::memcpy(x + i, tail, (n - i) * sizeof(double));
}

#ifdef SHARC_SIMD_X86_KERNELS
[[gnu::target("avx2,fma")]] void forward_w4(const MlpClassifier::PackedLayer* l, std::size_t n, const double* w,
                                            const double* x, double* a, double* b, double* p) noexcept {
  forward<4>(l, n, w, x, a, b, p);
}
[[gnu::target("avx2,fma")]] void batch_w4(const MlpClassifier::PackedLayer* l, std::size_t n, const double* w,
                                          const double* x, std::size_t count, double* a, double* b, double* p,
                                          std::size_t stride) noexcept {
  forward_batch<4>(l, n, w, x, count, a, b, p, stride);
}
[[gnu::target("avx512f,avx512dq,avx512vl,fma")]] void batch_w8(const MlpClassifier::PackedLayer* l, std::size_t n, const double* w,
                                                  const double* x, std::size_t count, double* a, double* b,
                                                  double* p, std::size_t stride) noexcept {
  forward_batch<8>(l, n, w, x, count, a, b, p, stride);
}
// exp of W values in place, without map_array()'s clamp to +-708: the caller has checked the range,
// and the clamp's two operations on this chain cost 8 % of a classification (46 -> 49.7 ns).
template <int W>
[[gnu::always_inline]] inline void exp_unclamped(double* x) noexcept {
  store<W>(x, exp_bounded<W>(load<W>(x)));
}

// The paper's shape on AVX-512, written for the shortest dependency chain (one forward pass is a chain,
// not a throughput problem): the output layer in eight short FMA chains instead of four long ones, the
// logits and the softmax kept in one register (masked to the classes, a horizontal sum, a masked
// store) instead of passing through memory twice. Returns false, having written nothing, when a logit
// is outside +-kNoShiftBound or NaN: forward() then does the shifted softmax.
[[gnu::target("avx512f,avx512dq,avx512vl,fma"), gnu::always_inline]] inline bool paper_forward_avx512(
    const MlpClassifier::PackedLayer* layers, const double* packed, const double* input, double* hidden,
    double* posteriors) noexcept {
  const MlpClassifier::PackedLayer& first = layers[0];
  const MlpClassifier::PackedLayer& out = layers[1];
  const double x0 = (input[0] - packed[0]) * packed[3];
  const double x1 = (input[1] - packed[1]) * packed[4];
  const double x2 = (input[2] - packed[2]) * packed[5];
  dense3<8, Activation::Tanh>(packed + first.offset, first.rows_padded, x0, x1, x2, hidden);
  const double* w = packed + out.offset;  // bias, then one column of 8 per hidden unit
  __m512d acc[8];
  acc[0] = _mm512_loadu_pd(w);
  for (int u = 1; u < 8; ++u) acc[u] = _mm512_setzero_pd();
  const std::size_t cols = out.cols;
  std::size_t c = 0;
  for (; c + 8 <= cols; c += 8)
    for (std::size_t u = 0; u < 8; ++u)
      acc[u] = _mm512_fmadd_pd(_mm512_loadu_pd(w + 8 * (c + u + 1)), _mm512_set1_pd(hidden[c + u]), acc[u]);
  for (std::size_t u = 0; c + u < cols; ++u)
    acc[u] = _mm512_fmadd_pd(_mm512_loadu_pd(w + 8 * (c + u + 1)), _mm512_set1_pd(hidden[c + u]), acc[u]);
  __m512d z = _mm512_add_pd(_mm512_add_pd(_mm512_add_pd(acc[0], acc[1]), _mm512_add_pd(acc[2], acc[3])),
                            _mm512_add_pd(_mm512_add_pd(acc[4], acc[5]), _mm512_add_pd(acc[6], acc[7])));
  const auto classes = static_cast<unsigned>(out.rows);
  const __mmask8 valid = static_cast<__mmask8>((1u << classes) - 1u);
  const __mmask8 in_range = _mm512_cmp_pd_mask(z, _mm512_set1_pd(-kNoShiftBound), _CMP_GE_OQ) &
                            _mm512_cmp_pd_mask(z, _mm512_set1_pd(kNoShiftBound), _CMP_LE_OQ);
  if ((in_range & valid) != valid) return false;
  // exp through memory: a vector passed by value from this AVX-512 function to the generic helper
  // would change the calling convention, which Clang refuses (GCC only warns); a pointer does not.
  double lanes[8];
  _mm512_storeu_pd(lanes, z);
  exp_unclamped<8>(lanes);
  const Vd<8> e = reinterpret_cast<Vd<8>>(_mm512_maskz_loadu_pd(valid, lanes));
  // The sum over the lanes by a butterfly, which leaves it in every lane.
  Vd<8> sum = e + __builtin_shufflevector(e, e, 4, 5, 6, 7, 0, 1, 2, 3);
  sum += __builtin_shufflevector(sum, sum, 2, 3, 0, 1, 6, 7, 4, 5);
  sum += __builtin_shufflevector(sum, sum, 1, 0, 3, 2, 5, 4, 7, 6);
  const __m512d p = reinterpret_cast<__m512d>(e * (1.0 / sum));
  // As softmax(): no subnormal posteriors.
  const __mmask8 normal = _mm512_cmp_pd_mask(p, _mm512_set1_pd(1e-300), _CMP_GE_OQ);
  _mm512_mask_storeu_pd(posteriors, valid, _mm512_maskz_mov_pd(normal, p));
  return true;
}

[[gnu::target("avx512f,avx512dq,avx512vl,fma")]] void forward_w8(const MlpClassifier::PackedLayer* l, std::size_t n,
                                                    const double* w, const double* x, double* a, double* b,
                                                    double* p) noexcept {
  if (n == 2 && l[0].cols == 3 && l[0].activation == Activation::Tanh && l[1].rows_padded == 8 &&
      paper_forward_avx512(l, w, x, a, p))
    return;
  forward<8>(l, n, w, x, a, b, p);
}
#endif

using MapFn = void (*)(double*, std::size_t) noexcept;
void tanh_w2(double* x, std::size_t n) noexcept { map_array<2, true>(x, n); }
void exp_w2(double* x, std::size_t n) noexcept { map_array<2, false>(x, n); }
#ifdef SHARC_SIMD_X86_KERNELS
[[gnu::target("avx2,fma")]] void tanh_w4(double* x, std::size_t n) noexcept { map_array<4, true>(x, n); }
[[gnu::target("avx2,fma")]] void exp_w4(double* x, std::size_t n) noexcept { map_array<4, false>(x, n); }
[[gnu::target("avx512f,avx512dq,avx512vl,fma")]] void tanh_w8(double* x, std::size_t n) noexcept { map_array<8, true>(x, n); }
[[gnu::target("avx512f,avx512dq,avx512vl,fma")]] void exp_w8(double* x, std::size_t n) noexcept { map_array<8, false>(x, n); }
#endif


// `requested` 0: the widest this CPU runs; otherwise capped by it.
MapFn choose_map(bool tanh, int requested) noexcept {
  [[maybe_unused]] const int width = choose_width(requested);
#ifdef SHARC_SIMD_X86_KERNELS
  if (width == 8) return tanh ? tanh_w8 : exp_w8;
  if (width == 4) return tanh ? tanh_w4 : exp_w4;
#endif
  return tanh ? tanh_w2 : exp_w2;
}

}  // namespace

void tanh_in_place(double* x, std::size_t n, int simd_width) noexcept {
  static const MapFn widest = choose_map(true, 0);
  (simd_width == 0 ? widest : choose_map(true, simd_width))(x, n);
}
void exp_in_place(double* x, std::size_t n, int simd_width) noexcept {
  static const MapFn widest = choose_map(false, 0);
  (simd_width == 0 ? widest : choose_map(false, simd_width))(x, n);
}

MlpClassifier::MlpClassifier(MlpModel model, int simd_width) : model_(std::move(model)) {
  model_.validate();
  if (simd_width != 0 && simd_width != 2 && simd_width != 4 && simd_width != 8)
    throw ConfigError("simd_width", "must be 0 (the widest), 2, 4 or 8");
  simd_width_ = choose_width(simd_width);
  pack();
}

void MlpClassifier::pack() {
  const auto lanes = static_cast<std::size_t>(simd_width_);
  const auto n_in = static_cast<std::size_t>(model_.layers.front().weights.cols());
  std::size_t size = 2 * n_in;  // input means and 1 / standard deviations first
  std::size_t width = n_in;
  layers_.clear();
  for (std::size_t l = 0; l < model_.layers.size(); ++l) {
    const auto& layer = model_.layers[l];
    PackedLayer p;
    p.offset = size;
    p.rows = static_cast<std::size_t>(layer.weights.rows());
    p.rows_padded = (p.rows + lanes - 1) / lanes * lanes;
    p.cols = static_cast<std::size_t>(layer.weights.cols());
    p.activation = layer.activation;  // validate(): the output layer is linear (its outputs are logits)
    size += p.rows_padded * (p.cols + 1);
    width = std::max(width, p.rows_padded);
    layers_.push_back(p);
  }
  packed_.assign(size, 0.0);
  for (std::size_t i = 0; i < n_in; ++i) {
    packed_[i] = model_.input_mean[static_cast<Eigen::Index>(i)];
    packed_[n_in + i] = 1.0 / model_.input_std[static_cast<Eigen::Index>(i)];
  }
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
  // The softmax reads whole vectors of logits: room for one beyond the widest layer.
  buffer_size_ = width + kMaxWidth;
}

MlpWorkspace MlpClassifier::workspace() const {
  MlpWorkspace ws;
  ws.a_.assign(buffer_size_, 0.0);
  ws.b_.assign(buffer_size_, 0.0);
  return ws;
}

bool MlpClassifier::fits(const MlpWorkspace& ws) const noexcept {
  return ws.a_.size() >= buffer_size_ && ws.b_.size() >= buffer_size_;
}

void MlpClassifier::classify(const double* input, double* posteriors, MlpWorkspace& ws) const noexcept {
  if (!fits(ws)) {
    for (std::size_t k = 0; k < num_classes(); ++k) posteriors[k] = 1.0 / static_cast<double>(num_classes());
    return;
  }
  ForwardFn f = forward_w2;
#ifdef SHARC_SIMD_X86_KERNELS
  if (simd_width_ == 8) f = forward_w8;
  if (simd_width_ == 4) f = forward_w4;
#endif
  f(layers_.data(), layers_.size(), packed_.data(), input, ws.a_.data(), ws.b_.data(), posteriors);
}

void MlpClassifier::classify_batch(std::size_t count, const double* inputs, double* posteriors,
                                   std::size_t posteriors_stride, MlpWorkspace& ws) const noexcept {
  if (!fits(ws)) {
    for (std::size_t i = 0; i < count; ++i)
      for (std::size_t k = 0; k < num_classes(); ++k)
        posteriors[i * posteriors_stride + k] = 1.0 / static_cast<double>(num_classes());
    return;
  }
  BatchFn f = batch_w2;
#ifdef SHARC_SIMD_X86_KERNELS
  if (simd_width_ == 8) f = batch_w8;
  if (simd_width_ == 4) f = batch_w4;
#endif
  f(layers_.data(), layers_.size(), packed_.data(), inputs, count, ws.a_.data(), ws.b_.data(), posteriors,
    posteriors_stride);
}

}  // namespace sharc
