#include "sharc/mlp.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <cmath>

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
  Eigen::Index width = model_.layers.front().weights.cols();
  for (const auto& layer : model_.layers) width = std::max(width, layer.weights.rows());
  buffer_a_.setZero(width);
  buffer_b_.setZero(width);
}

namespace {
template <typename V>
void apply_activation(Activation a, V&& v) noexcept {
  switch (a) {
    case Activation::Tanh: v = v.array().tanh(); break;
    case Activation::Relu: v = v.array().max(0.0); break;
    case Activation::Sigmoid: v = (1.0 + (-v.array()).exp()).inverse(); break;
    case Activation::Linear: break;
  }
}
}  // namespace

void MlpClassifier::classify(const double* input, double* posteriors) noexcept {
  const Eigen::Index n_in = model_.layers.front().weights.cols();
  Eigen::VectorXd* in = &buffer_a_;
  Eigen::VectorXd* out = &buffer_b_;
  in->head(n_in) = (Eigen::Map<const Eigen::VectorXd>(input, n_in) - model_.input_mean)
                       .cwiseQuotient(model_.input_std);
  const std::size_t last = model_.layers.size() - 1;
  for (std::size_t l = 0; l < model_.layers.size(); ++l) {
    const auto& layer = model_.layers[l];
    const Eigen::Index rows = layer.weights.rows();
    const Eigen::Index cols = layer.weights.cols();
    out->head(rows).noalias() = layer.weights * in->head(cols);
    out->head(rows) += layer.bias;
    if (l != last) apply_activation(layer.activation, out->head(rows));
    std::swap(in, out);
  }
  // Softmax of the logits, shifted by their maximum so exp() cannot overflow.
  const Eigen::Index n_out = model_.layers.back().weights.rows();
  auto logits = in->head(n_out);
  const double max_logit = logits.maxCoeff();
  double sum = 0.0;
  for (Eigen::Index k = 0; k < n_out; ++k) {
    posteriors[k] = std::exp(logits[k] - max_logit);
    sum += posteriors[k];
  }
  for (Eigen::Index k = 0; k < n_out; ++k) posteriors[k] /= sum;
}

}  // namespace sharc
