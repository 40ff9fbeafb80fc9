#include "learn/one_hidden.hpp"

#include "core/simd.hpp"

#include <algorithm>
#include <cmath>

namespace sharc::learn::detail {

namespace {

using namespace simd;

// Where each per-lane gradient sum lives in the accumulators, in vectors of W.
struct Layout {
  std::size_t n_in, hidden, classes;
  std::size_t w0() const { return 0; }                   // hidden x n_in, [j * n_in + c]
  std::size_t b0() const { return hidden * n_in; }       // hidden
  std::size_t w1() const { return b0() + hidden; }       // classes x hidden, [k * hidden + j]
  std::size_t b1() const { return w1() + classes * hidden; }  // classes
  std::size_t size() const { return b1() + classes; }
};

// One block of W rows (`valid` of them real; the others carry weight 0 and add nothing): forward pass,
// softmax, loss, and the per-lane gradient sums. Returns the block's summed weighted loss.
template <int W>
[[gnu::always_inline]] inline double block(const DenseLayer& l0, const DenseLayer& l1, const Layout& s,
                                           const double* x, std::size_t n, std::size_t row, std::size_t valid,
                                           const int* labels, const double* weights, double scale, double* hidden,
                                           double* acc) noexcept {
  constexpr std::size_t kMaxInputs = 16;
  Vd<W> in[kMaxInputs];
  double lane[W];
  for (std::size_t c = 0; c < s.n_in; ++c) {
    for (std::size_t i = 0; i < W; ++i) lane[i] = i < valid ? x[c * n + row + i] : 0.0;
    in[c] = load<W>(lane);
  }
  double label_lanes[W], weight_lanes[W];
  for (std::size_t i = 0; i < W; ++i) {
    label_lanes[i] = i < valid ? static_cast<double>(labels[row + i]) : -1.0;
    weight_lanes[i] = i < valid ? (weights ? weights[row + i] : 1.0) : 0.0;
  }
  const Vd<W> label = load<W>(label_lanes);
  const Vd<W> weight = load<W>(weight_lanes);

  const double* w0 = l0.weights.data();  // column-major: (j, c) at c * hidden + j
  const double* w1 = l1.weights.data();  // (k, j) at j * classes + k
  Vd<W> logit[kMaxClasses];
  for (std::size_t k = 0; k < s.classes; ++k) logit[k] = splat<W>(l1.bias[static_cast<Eigen::Index>(k)]);
  for (std::size_t j = 0; j < s.hidden; ++j) {
    Vd<W> z = splat<W>(l0.bias[static_cast<Eigen::Index>(j)]);
    for (std::size_t c = 0; c < s.n_in; ++c) z += w0[c * s.hidden + j] * in[c];
    const Vd<W> h = tanh_fast<W>(z);
    store<W>(hidden + j * W, h);
    for (std::size_t k = 0; k < s.classes; ++k) logit[k] += w1[j * s.classes + k] * h;
  }

  // Softmax shifted by the lane's maximum; loss = log(sum) - (logit_y - max), as trainer.cpp.
  Vd<W> max_logit = logit[0];
  for (std::size_t k = 1; k < s.classes; ++k) max_logit = logit[k] > max_logit ? logit[k] : max_logit;
  Vd<W> e[kMaxClasses];
  Vd<W> sum = splat<W>(0.0), chosen = splat<W>(0.0);
  for (std::size_t k = 0; k < s.classes; ++k) {
    const Vd<W> shifted = logit[k] - max_logit;
    e[k] = exp_bounded<W>(clamp<W>(shifted, -708.0, 0.0));
    sum += e[k];
    chosen = label == static_cast<double>(k) ? shifted : chosen;
  }
  double sums[W], chosen_lanes[W];
  store<W>(sums, sum);
  store<W>(chosen_lanes, chosen);
  double loss = 0.0;
  for (std::size_t i = 0; i < valid; ++i) loss += weight_lanes[i] * (std::log(sums[i]) - chosen_lanes[i]);

  // dE/dlogit_k = (p_k - [y = k]) w scale.
  const Vd<W> inv_sum = 1.0 / sum;
  Vd<W> delta[kMaxClasses];
  for (std::size_t k = 0; k < s.classes; ++k) {
    const Vd<W> target = label == static_cast<double>(k) ? splat<W>(1.0) : splat<W>(0.0);
    delta[k] = (e[k] * inv_sum - target) * weight * scale;
    double* b1 = acc + (s.b1() + k) * W;
    store<W>(b1, load<W>(b1) + delta[k]);
  }
  for (std::size_t j = 0; j < s.hidden; ++j) {
    const Vd<W> h = load<W>(hidden + j * W);
    Vd<W> back = splat<W>(0.0);
    for (std::size_t k = 0; k < s.classes; ++k) {
      double* g = acc + (s.w1() + k * s.hidden + j) * W;
      store<W>(g, load<W>(g) + delta[k] * h);
      back += w1[j * s.classes + k] * delta[k];
    }
    const Vd<W> d = back * (1.0 - h * h);
    double* b0 = acc + (s.b0() + j) * W;
    store<W>(b0, load<W>(b0) + d);
    for (std::size_t c = 0; c < s.n_in; ++c) {
      double* g = acc + (s.w0() + j * s.n_in + c) * W;
      store<W>(g, load<W>(g) + d * in[c]);
    }
  }
  return loss;
}

template <int W>
[[gnu::always_inline]] inline double batch(const DenseLayer& l0, const DenseLayer& l1, const Layout& s,
                                           const double* x, std::size_t n, const int* labels, const double* weights,
                                           double scale, double* hidden, double* acc) noexcept {
  double loss = 0.0;
  for (std::size_t row = 0; row < n; row += W)
    loss += block<W>(l0, l1, s, x, n, row, std::min<std::size_t>(W, n - row), labels, weights, scale, hidden, acc);
  return loss;
}

using BatchFn = double (*)(const DenseLayer&, const DenseLayer&, const Layout&, const double*, std::size_t,
                           const int*, const double*, double, double*, double*) noexcept;
double batch_w2(const DenseLayer& a, const DenseLayer& b, const Layout& s, const double* x, std::size_t n,
                const int* y, const double* w, double scale, double* h, double* acc) noexcept {
  return batch<2>(a, b, s, x, n, y, w, scale, h, acc);
}
#ifdef SHARC_SIMD_X86_KERNELS
[[gnu::target("avx2,fma")]] double batch_w4(const DenseLayer& a, const DenseLayer& b, const Layout& s, const double* x,
                                            std::size_t n, const int* y, const double* w, double scale, double* h,
                                            double* acc) noexcept {
  return batch<4>(a, b, s, x, n, y, w, scale, h, acc);
}
[[gnu::target("avx512f,avx512dq,avx512vl,fma")]] double batch_w8(const DenseLayer& a, const DenseLayer& b, const Layout& s,
                                                    const double* x, std::size_t n, const int* y, const double* w,
                                                    double scale, double* h, double* acc) noexcept {
  return batch<8>(a, b, s, x, n, y, w, scale, h, acc);
}
#endif

}  // namespace

bool one_hidden_tanh(const std::vector<DenseLayer>& layers) noexcept {
  return layers.size() == 2 && layers[0].activation == Activation::Tanh && layers[0].weights.cols() <= 16 &&
         layers[1].weights.rows() <= static_cast<Eigen::Index>(kMaxClasses);
}

double one_hidden_loss_and_gradient(const std::vector<DenseLayer>& layers, const double* x, std::size_t n,
                                    std::span<const int> labels, std::span<const double> weights, double scale,
                                    std::vector<DenseLayer>& gradient, OneHiddenScratch& scratch) {
  const DenseLayer& l0 = layers[0];
  const DenseLayer& l1 = layers[1];
  const Layout s{static_cast<std::size_t>(l0.weights.cols()), static_cast<std::size_t>(l0.weights.rows()),
                 static_cast<std::size_t>(l1.weights.rows())};
  const int width = choose_width();  // read on each call, so tests can cap it with SHARC_MLP_SIMD
  const auto lanes = static_cast<std::size_t>(width);
  scratch.hidden.resize(s.hidden * lanes);
  scratch.accumulators.assign(s.size() * lanes, 0.0);
  BatchFn f = batch_w2;
#ifdef SHARC_SIMD_X86_KERNELS
  if (width == 8) f = batch_w8;
  if (width == 4) f = batch_w4;
#endif
  const double loss = f(l0, l1, s, x, n, labels.data(), weights.empty() ? nullptr : weights.data(), scale,
                        scratch.hidden.data(), scratch.accumulators.data());
  // Sum the lanes, in lane order.
  const auto total = [&](std::size_t slot) {
    double v = 0.0;
    for (std::size_t i = 0; i < lanes; ++i) v += scratch.accumulators[slot * lanes + i];
    return v;
  };
  gradient.resize(2);
  gradient[0].activation = l0.activation;
  gradient[1].activation = l1.activation;
  gradient[0].weights.resize(l0.weights.rows(), l0.weights.cols());
  gradient[0].bias.resize(l0.bias.size());
  gradient[1].weights.resize(l1.weights.rows(), l1.weights.cols());
  gradient[1].bias.resize(l1.bias.size());
  for (std::size_t j = 0; j < s.hidden; ++j) {
    const auto r = static_cast<Eigen::Index>(j);
    for (std::size_t c = 0; c < s.n_in; ++c) gradient[0].weights(r, static_cast<Eigen::Index>(c)) = total(s.w0() + j * s.n_in + c);
    gradient[0].bias[r] = total(s.b0() + j);
  }
  for (std::size_t k = 0; k < s.classes; ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    for (std::size_t j = 0; j < s.hidden; ++j) gradient[1].weights(r, static_cast<Eigen::Index>(j)) = total(s.w1() + k * s.hidden + j);
    gradient[1].bias[r] = total(s.b1() + k);
  }
  return loss;
}

}  // namespace sharc::learn::detail
