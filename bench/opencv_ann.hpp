#pragma once
// OpenCV's ANN_MLP as the reference: the same 3-25-4 network, trained on the same rows.
#ifdef SHARC_BENCH_HAVE_OPENCV
#include "bench_common.hpp"

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <stdexcept>

namespace sharc::bench::opencv {

// Rows of `d` as CV_32F (ANN_MLP's input type).
inline cv::Mat samples(const Dataset& d) {
  cv::Mat m(static_cast<int>(d.size()), 3, CV_32F);
  for (std::size_t i = 0; i < d.size(); ++i)
    for (int c = 0; c < 3; ++c) m.at<float>(static_cast<int>(i), c) = static_cast<float>(d.row(i)[c]);
  return m;
}

// One-hot targets at +-1: inside the range of OpenCV's default symmetric sigmoid (+-1.7159).
inline cv::Mat responses(const Dataset& d) {
  cv::Mat m(static_cast<int>(d.size()), 4, CV_32F, cv::Scalar(-1.0f));
  for (std::size_t i = 0; i < d.size(); ++i) m.at<float>(static_cast<int>(i), d.y[i]) = 1.0f;
  return m;
}

// OpenCV's own default stopping rule: 1000 iterations, or a relative change of the training error
// below 0.01.
struct TrainSettings {
  int max_iterations = 1000;
  double epsilon = 0.01;
};

// OpenCV's recommended setup: RPROP, symmetric sigmoid with its default alpha = 2/3, beta = 1.7159,
// OpenCV's own input/output scaling.
inline cv::Ptr<cv::ml::ANN_MLP> train(const Dataset& d, const TrainSettings& s, int hidden = 25) {
  auto ann = cv::ml::ANN_MLP::create();
  const cv::Mat layer_sizes = (cv::Mat_<int>(1, 3) << 3, hidden, 4);
  ann->setLayerSizes(layer_sizes);
  ann->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 0.0, 0.0);
  ann->setTrainMethod(cv::ml::ANN_MLP::RPROP);
  ann->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, s.max_iterations, s.epsilon));
  cv::theRNG().state = 0x12345678;  // ANN_MLP initialises its weights from OpenCV's global RNG
  if (!ann->train(cv::ml::TrainData::create(samples(d), cv::ml::ROW_SAMPLE, responses(d))))
    throw std::runtime_error("OpenCV ANN_MLP training failed");
  return ann;
}

inline double accuracy(const cv::Ptr<cv::ml::ANN_MLP>& ann, const Dataset& d) {
  cv::Mat out;
  ann->predict(samples(d), out);
  std::size_t correct = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    cv::Point best;
    cv::minMaxLoc(out.row(static_cast<int>(i)), nullptr, nullptr, nullptr, &best);
    if (best.x == d.y[i]) ++correct;
  }
  return static_cast<double>(correct) / static_cast<double>(d.size());
}

// The same network as an MlpModel. OpenCV computes, per layer, y = beta tanh(alpha/2 (x W + b)) with
// W stored inputs x outputs and b as its last row, after scaling each input as x * s + t. So:
// mean = -t / s, std = 1 / s; hidden weights and bias times alpha/2; the output layer reads beta * h
// and gives the logits before OpenCV's output sigmoid, which is monotonic, so the argmax agrees.
inline MlpModel to_model(const cv::Ptr<cv::ml::ANN_MLP>& ann) {
  constexpr double alpha = 2.0 / 3.0, beta = 1.7159;  // OpenCV's defaults for SIGMOID_SYM
  const cv::Mat scale = ann->getWeights(0);
  const cv::Mat w1 = ann->getWeights(1);
  const cv::Mat w2 = ann->getWeights(2);
  const int n_in = w1.rows - 1, n_hidden = w1.cols, n_out = w2.cols;
  MlpModel m;
  m.input_mean.resize(n_in);
  m.input_std.resize(n_in);
  for (int i = 0; i < n_in; ++i) {
    const double s = scale.at<double>(2 * i), t = scale.at<double>(2 * i + 1);
    m.input_std[i] = 1.0 / s;
    m.input_mean[i] = -t / s;
  }
  DenseLayer hidden;
  hidden.weights.resize(n_hidden, n_in);
  hidden.bias.resize(n_hidden);
  for (int j = 0; j < n_hidden; ++j) {
    for (int i = 0; i < n_in; ++i) hidden.weights(j, i) = 0.5 * alpha * w1.at<double>(i, j);
    hidden.bias[j] = 0.5 * alpha * w1.at<double>(n_in, j);
  }
  hidden.activation = Activation::Tanh;
  DenseLayer out;
  out.weights.resize(n_out, n_hidden);
  out.bias.resize(n_out);
  for (int k = 0; k < n_out; ++k) {
    for (int j = 0; j < n_hidden; ++j) out.weights(k, j) = beta * w2.at<double>(j, k);
    out.bias[k] = w2.at<double>(n_hidden, k);
  }
  out.activation = Activation::Linear;
  m.layers = {hidden, out};
  m.class_names = class_names();
  m.feature_names = {"force_norm", "angle", "distance"};
  return m;
}

}  // namespace sharc::bench::opencv
#endif
