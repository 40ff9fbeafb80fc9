// The optimised MlpClassifier (packed weights, inline vectorisable exp/tanh) against a straightforward
// reference: Eigen matrix-vector products, std::tanh, std::exp, exactly the formulas of Sec. 4's MLP.
// Posteriors must agree within 1e-6 (observed: ~1e-15). Speed is measured in bench/, not here.
#include "rule_model.hpp"

#include <sharc/intention.hpp>
#include <sharc/mlp.hpp>

#include <sharc/random.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

using namespace sharc;

namespace {

void reference_classify(const MlpModel& m, const double* input, double* posteriors) {
  const Eigen::Index n_in = m.layers.front().weights.cols();
  Eigen::VectorXd a = (Eigen::Map<const Eigen::VectorXd>(input, n_in) - m.input_mean).cwiseQuotient(m.input_std);
  for (std::size_t l = 0; l < m.layers.size(); ++l) {
    const auto& layer = m.layers[l];
    Eigen::VectorXd z = layer.weights * a + layer.bias;
    if (l + 1 < m.layers.size()) {
      for (Eigen::Index i = 0; i < z.size(); ++i) {
        switch (layer.activation) {
          case Activation::Tanh: z[i] = std::tanh(z[i]); break;
          case Activation::Relu: z[i] = std::max(z[i], 0.0); break;
          case Activation::Sigmoid: z[i] = 1.0 / (1.0 + std::exp(-z[i])); break;
          case Activation::Linear: break;
        }
      }
    }
    a = z;
  }
  const double max_logit = a.maxCoeff();
  double sum = 0.0;
  for (Eigen::Index k = 0; k < a.size(); ++k) sum += std::exp(a[k] - max_logit);
  for (Eigen::Index k = 0; k < a.size(); ++k) posteriors[k] = std::exp(a[k] - max_logit) / sum;
}

MlpModel random_model(Rng& rng, const std::vector<int>& sizes, Activation hidden, double weight_scale) {
  const auto u = [&rng](Rng&) { return rng.uniform(-1.0, 1.0); };
  MlpModel m;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    DenseLayer layer;
    layer.weights.resize(sizes[l + 1], sizes[l]);
    layer.bias.resize(sizes[l + 1]);
    for (Eigen::Index r = 0; r < layer.weights.rows(); ++r) {
      for (Eigen::Index c = 0; c < layer.weights.cols(); ++c) layer.weights(r, c) = weight_scale * u(rng);
      layer.bias[r] = weight_scale * u(rng);
    }
    layer.activation = l + 2 == sizes.size() ? Activation::Linear : hidden;
    m.layers.push_back(layer);
  }
  const auto n_in = sizes.front();
  m.input_mean = Eigen::VectorXd::Zero(n_in);
  m.input_std = Eigen::VectorXd::Ones(n_in);
  for (int i = 0; i < n_in; ++i) {
    m.input_mean[i] = u(rng);
    m.input_std[i] = 0.1 + std::fabs(u(rng));
  }
  for (int k = 0; k < sizes.back(); ++k) m.class_names.push_back("c" + std::to_string(k));
  return m;
}

// Largest |fast - reference| over `trials` inputs drawn with spread `input_scale`.
double max_difference(const MlpModel& m, Rng& rng, int trials, double input_scale, int width = 0) {
  MlpClassifier fast(m, width);
  MlpWorkspace fast_ws = fast.workspace();
  const auto n = [input_scale](Rng& r) { return r.normal(0.0, input_scale); };
  std::vector<double> x(fast.num_inputs());
  Posteriors p_fast{}, p_ref{};
  double worst = 0.0;
  for (int t = 0; t < trials; ++t) {
    for (auto& v : x) v = n(rng);
    fast.classify(x.data(), p_fast.data(), fast_ws);
    reference_classify(m, x.data(), p_ref.data());
    for (std::size_t k = 0; k < fast.num_classes(); ++k) worst = std::max(worst, std::fabs(p_fast[k] - p_ref[k]));
  }
  return worst;
}

}  // namespace

TEST(MlpFast, PaperSizedTanhNetworkMatchesReference) {
  Rng rng(1);
  for (double scale : {0.3, 1.0, 3.0, 10.0}) {  // from the linear range of tanh to deep saturation
    const MlpModel m = random_model(rng, {3, 25, 4}, Activation::Tanh, scale);
    for (double input : {0.1, 1.0, 10.0, 1000.0}) {
      const double d = max_difference(m, rng, 2000, input);
      EXPECT_LE(d, 1e-6) << "weights x" << scale << ", inputs x" << input;
      EXPECT_LE(d, 1e-12) << "much looser than expected of a few-ulp tanh: weights x" << scale;
    }
  }
}

TEST(MlpFast, EveryActivationAndOddSizesMatchReference) {
  Rng rng(2);
  const std::vector<std::vector<int>> shapes{{3, 4}, {3, 1, 2}, {3, 5, 3}, {3, 25, 4}, {3, 17, 9, 8}, {5, 64, 64, 6}};
  for (Activation a : {Activation::Tanh, Activation::Relu, Activation::Sigmoid, Activation::Linear}) {
    for (const auto& shape : shapes) {
      const MlpModel m = random_model(rng, shape, a, 1.5);
      EXPECT_LE(max_difference(m, rng, 500, 2.0), 1e-6) << to_string(a) << " " << shape.size() << " layers";
    }
  }
}

TEST(MlpFast, LinearRuleModelMatchesReference) {
  const MlpModel m = test::rule_model();
  MlpClassifier fast(m);
  MlpWorkspace fast_ws = fast.workspace();
  Posteriors p_fast{}, p_ref{};
  for (double f = 0.0; f <= 30.0; f += 0.37)
    for (double a = 0.0; a <= 3.15; a += 0.05)
      for (double d = 0.0; d <= 0.2; d += 0.013) {
        const double x[3] = {f, a, d};
        fast.classify(x, p_fast.data(), fast_ws);
        reference_classify(m, x, p_ref.data());
        for (std::size_t k = 0; k < 4; ++k) ASSERT_NEAR(p_fast[k], p_ref[k], 1e-6) << f << " " << a << " " << d;
      }
}

TEST(MlpFast, PosteriorsStayADistributionForExtremeLogits) {
  Rng rng(3);
  MlpModel m = random_model(rng, {3, 25, 4}, Activation::Tanh, 1.0);
  m.layers.back().weights *= 1e5;  // logits differ by up to ~1e6: all mass on one class
  MlpClassifier fast(m);
  MlpWorkspace fast_ws = fast.workspace();
  const double x[3] = {0.3, -2.0, 5.0};
  Posteriors p{}, ref{};
  fast.classify(x, p.data(), fast_ws);
  reference_classify(m, x, ref.data());
  double sum = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_TRUE(std::isfinite(p[k]));
    EXPECT_GE(p[k], 0.0);
    EXPECT_NEAR(p[k], ref[k], 1e-6);
    sum += p[k];
  }
  EXPECT_NEAR(sum, 1.0, 1e-15);
}

TEST(MlpFast, NonFiniteInputGivesNonFinitePosteriorsLikeTheReference) {
  Rng rng(4);
  MlpClassifier fast(random_model(rng, {3, 25, 4}, Activation::Tanh, 1.0));
  MlpWorkspace fast_ws = fast.workspace();
  const double x[3] = {std::nan(""), 0.0, 0.0};
  Posteriors p{};
  fast.classify(x, p.data(), fast_ws);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_TRUE(std::isnan(p[k]));
}

TEST(MlpFast, CopiedClassifierGivesTheSameAnswers) {
  Rng rng(5);
  MlpClassifier a(random_model(rng, {3, 25, 4}, Activation::Tanh, 1.0));
  MlpWorkspace a_ws = a.workspace();
  MlpClassifier b = a;  // the packed copy must not point into `a`
  const double x[3] = {4.0, 0.5, 0.02};
  Posteriors pa{}, pb{};
  a.classify(x, pa.data(), a_ws);
  { MlpClassifier moved = std::move(a); }
  MlpWorkspace b_ws = b.workspace();
  b.classify(x, pb.data(), b_ws);
  EXPECT_EQ(pa, pb);
}

TEST(MlpFast, EveryVectorWidthMatchesReference) {
  // The constructor's width caps the kernel: 2 (SSE2/NEON), 4 (AVX2), 8 (AVX-512); a CPU without the
  // wider ones silently runs the widest it has, which is then checked twice.
  Rng rng(6);
  const MlpModel paper = random_model(rng, {3, 25, 4}, Activation::Tanh, 2.0);
  const MlpModel deep = random_model(rng, {3, 17, 9, 8}, Activation::Sigmoid, 1.5);
  for (int width : {2, 4, 8}) {
    EXPECT_LE(max_difference(paper, rng, 2000, 3.0, width), 1e-12) << "width " << width;
    EXPECT_LE(max_difference(deep, rng, 500, 3.0, width), 1e-12) << "width " << width;
  }
}

TEST(MlpFast, InfiniteLogitsStillGiveADistribution) {
  // Finite but extreme weights overflow the logits to +-inf; the posteriors must stay finite (the
  // reference formula gives inf - inf = NaN here).
  MlpModel m = test::rule_model();
  m.layers[0].weights(0, 0) = 1e300;
  m.layers[0].weights(1, 0) = -1e300;
  m.input_std = Eigen::Vector3d::Constant(1e-10);
  MlpClassifier fast(m);
  MlpWorkspace fast_ws = fast.workspace();
  const double x[3] = {10.0, 0.5, 0.01};
  Posteriors p{};
  fast.classify(x, p.data(), fast_ws);
  double sum = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_TRUE(std::isfinite(p[k])) << k;
    sum += p[k];
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(p[0], 1.0, 1e-12);  // accompany's logit is +inf
}

TEST(MlpFast, PosteriorsAndTheirFilterNeverGoSubnormal) {
  // Subnormal arithmetic is microcoded (~100x slower) and showed up as bursts of slow update() calls.
  // Logits {0, 0, 10 - 2000 x, -50}: at x = 1 class 2 is ~2000 below two tied classes, so e^-gap / sum
  // would be subnormal; and once the input moves there, the filtered posterior of class 2 decays
  // geometrically from ~1 toward 0, through the subnormals after ~36 000 steps.
  MlpModel m = test::rule_model();
  m.layers[0].weights.setZero();
  m.layers[0].weights(2, 0) = -2000.0;
  m.layers[0].bias << 0.0, 0.0, 10.0, -50.0;
  MlpClassifier c(m);
  MlpWorkspace c_ws = c.workspace();
  Posteriors raw{};
  for (double x0 : {0.0, 0.3, 0.354, 0.36, 1.0}) {
    const double x[3] = {x0, 0.0, 0.0};
    c.classify(x, raw.data(), c_ws);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NE(std::fpclassify(raw[k]), FP_SUBNORMAL) << x0 << " class " << k;
  }
  IntentionEstimator estimator(IntentionConfig{}, m);
  MlpWorkspace estimator_ws = estimator.workspace();
  ClassificationState state;
  estimator.classify(0.001, Features{0.0, 0.0, 0.0}, state, estimator_ws);  // class 2 certain
  ASSERT_GT(state.posteriors[2], 0.99);
  for (int i = 0; i < 100000; ++i) {  // 100 s with class 2 hopeless
    estimator.classify(0.001, Features{1.0, 0.0, 0.0}, state, estimator_ws);
    for (std::size_t k = 0; k < 4; ++k)
      ASSERT_NE(std::fpclassify(state.posteriors[k]), FP_SUBNORMAL) << "step " << i << " class " << k;
  }
  EXPECT_EQ(state.posteriors[2], 0.0);
}

namespace {
// classify_batch() on `count` random inputs against classify() on each, for the current SIMD width;
// returns the largest difference. The batch runs the operations of the generic one-input path in the
// same order; the AVX-512 one-input path sums the output layer and the softmax in another order (a
// shorter chain), so the two agree to rounding, not bit for bit.
double batch_difference(const MlpModel& m, Rng& rng, std::size_t count, double input_scale, int width) {
  MlpClassifier classifier(m, width);
  MlpWorkspace classifier_ws = classifier.workspace();
  const auto n = [input_scale](Rng& r) { return r.normal(0.0, input_scale); };
  const std::size_t n_in = classifier.num_inputs();
  std::vector<double> inputs(count * n_in);
  for (auto& v : inputs) v = n(rng);
  // Stride wider than the classes, guarded at both ends: nothing outside the rows may be written.
  const std::size_t stride = kMaxClasses + 2;
  std::vector<double> batch(count * stride + 2, -7.0);
  classifier.classify_batch(count, inputs.data(), batch.data() + 1, stride, classifier_ws);
  double worst = 0.0;
  Posteriors single{};
  for (std::size_t i = 0; i < count; ++i) {
    classifier.classify(inputs.data() + i * n_in, single.data(), classifier_ws);
    for (std::size_t k = 0; k < classifier.num_classes(); ++k)
      worst = std::max(worst, std::fabs(batch[1 + i * stride + k] - single[k]));
    for (std::size_t k = classifier.num_classes(); k < stride; ++k)
      EXPECT_EQ(batch[1 + i * stride + k], -7.0) << "row " << i << " wrote beyond its classes";
  }
  EXPECT_EQ(batch.front(), -7.0);
  EXPECT_EQ(batch.back(), -7.0);
  return worst;
}
}  // namespace

TEST(MlpFast, BatchEqualsOneCallPerInputForEveryCountAndWidth) {
  // Counts around every block size (1 alone, 2, 3-4, 5-8 lanes, then full vectors and a rest).
  Rng rng(11);
  const MlpModel paper = random_model(rng, {3, 25, 4}, Activation::Tanh, 2.0);
  const MlpModel five = random_model(rng, {3, 30, 5}, Activation::Tanh, 1.0);
  const MlpModel deep = random_model(rng, {3, 17, 9, 8}, Activation::Sigmoid, 1.5);
  // Two layers but not one tanh hidden layer: the shape check must send it down the generic path.
  const MlpModel relu = random_model(rng, {3, 25, 4}, Activation::Relu, 1.0);
  // One tanh hidden layer on more inputs (the direction memory's five, up to the lanes' eight): the lane
  // kernel with dense()'s order of sums; nine inputs take the generic path.
  const MlpModel four_inputs = random_model(rng, {4, 25, 4}, Activation::Tanh, 1.0);
  // (their own random stream, so the draws of the models above are the same as without them)
  Rng more(12);
  const MlpModel five_inputs = random_model(more, {5, 25, 4}, Activation::Tanh, 1.0);
  const MlpModel eight_inputs = random_model(more, {8, 19, 6}, Activation::Tanh, 1.0);
  const MlpModel nine_inputs = random_model(more, {9, 25, 4}, Activation::Tanh, 1.0);
  for (int width : {2, 4, 8}) {
    for (std::size_t count : {1u, 2u, 3u, 4u, 5u, 7u, 8u, 9u, 12u, 16u, 17u, 31u}) {
      EXPECT_LE(batch_difference(relu, rng, count, 3.0, width), 1e-15) << "width " << width << ", count " << count;
      EXPECT_LE(batch_difference(four_inputs, rng, count, 3.0, width), 1e-15) << "width " << width << ", count " << count;
      EXPECT_LE(batch_difference(five_inputs, more, count, 3.0, width), 1e-15) << "width " << width << ", count " << count;
      EXPECT_LE(batch_difference(eight_inputs, more, count, 3.0, width), 1e-15) << "width " << width << ", count " << count;
      EXPECT_LE(batch_difference(nine_inputs, more, count, 3.0, width), 1e-15) << "width " << width << ", count " << count;
      EXPECT_LE(batch_difference(paper, rng, count, 3.0, width), 1e-15) << "width " << width << ", count " << count;
      EXPECT_LE(batch_difference(five, rng, count, 30.0, width), 1e-15) << "width " << width << ", count " << count;
      EXPECT_EQ(batch_difference(deep, rng, count, 3.0, width), 0.0) << "width " << width << ", count " << count;
    }
  }
}

TEST(MlpFast, BatchOfExtremeAndNonFiniteInputsMatchesOneCallEach) {
  // Saturated units, hopeless classes (posteriors flushed to 0) and a NaN in one lane, which must not
  // leak into its neighbours.
  Rng rng(12);
  MlpClassifier classifier(random_model(rng, {3, 25, 4}, Activation::Tanh, 40.0));
  MlpWorkspace classifier_ws = classifier.workspace();
  std::vector<double> inputs = {1e6, -1e6, 0.0, 0.0, 0.0, 0.0, std::nan(""), 1.0, 2.0, -3e3, 5.0, 1e-300,
                                7.0, 7.0, 7.0, -1.0, 2.0, -3.0};
  const std::size_t count = inputs.size() / 3;
  std::vector<double> batch(count * kMaxClasses);
  classifier.classify_batch(count, inputs.data(), batch.data(), kMaxClasses, classifier_ws);
  for (std::size_t i = 0; i < count; ++i) {
    Posteriors single{};
    classifier.classify(inputs.data() + 3 * i, single.data(), classifier_ws);
    for (std::size_t k = 0; k < 4; ++k) {
      const double b = batch[i * kMaxClasses + k];
      if (i == 2) {
        EXPECT_TRUE(std::isnan(b));
      } else {
        EXPECT_NEAR(b, single[k], 1e-15) << "row " << i << " class " << k;
        EXPECT_TRUE(b == 0.0 || b >= 1e-300);
      }
    }
  }
}

TEST(MlpFast, BatchSharingTheFirstInputEqualsThePerLaneOrderBitForBit) {
  // The controller's batches share the first input (the force norm): the lanes then take each hidden
  // unit's term of it once. A batch whose last row differs in that input takes the per-lane order;
  // every other row must come out bit for bit the same as in the shared batch. Saturating weights and
  // extreme inputs included.
  Rng rng(13);
  for (double weight_scale : {1.0, 2.0, 40.0}) {
    const MlpModel m = random_model(rng, {3, 25, 4}, Activation::Tanh, weight_scale);
    for (int width : {2, 4, 8}) {
      MlpClassifier classifier(m, width);
      MlpWorkspace ws = classifier.workspace();
      for (std::size_t count : {2u, 3u, 5u, 8u, 9u, 16u, 17u}) {
        for (double force : {0.0, 0.7, -2.5, 35.0, 1e6}) {
          std::vector<double> shared(3 * count), mixed;
          for (std::size_t i = 0; i < count; ++i) {
            shared[3 * i] = force;
            shared[3 * i + 1] = rng.normal(0.0, 3.0);
            shared[3 * i + 2] = rng.normal(0.0, 3.0);
          }
          mixed = shared;
          mixed[3 * (count - 1)] = force + 1.0;
          std::vector<double> a(count * kMaxClasses), b(count * kMaxClasses);
          classifier.classify_batch(count, shared.data(), a.data(), kMaxClasses, ws);
          classifier.classify_batch(count, mixed.data(), b.data(), kMaxClasses, ws);
          for (std::size_t i = 0; i + 1 < count; ++i) {
            for (std::size_t k = 0; k < 4; ++k)
              EXPECT_EQ(a[i * kMaxClasses + k], b[i * kMaxClasses + k])
                  << "width " << width << ", count " << count << ", force " << force << ", row " << i;
          }
        }
      }
    }
  }
}
