#include "learn/trainer.hpp"

#include "learn/folds.hpp"
#include "learn/metrics.hpp"
#include "learn/stream.hpp"
#include "sharc/random.hpp"
#include "sharc/vector_math.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

namespace sharc::learn {

namespace {

// The 2-wide kernels: every x86-64 CPU runs them with the same rounding (the wider ones contract to FMA
// and split the tails differently), so a seed gives the same weights on any machine.
constexpr int kKernelWidth = 2;

void activate(Activation a, Eigen::MatrixXd& m) {
  switch (a) {
    // The controller's own vectorised tanh: std::tanh per element would take a third of the training time.
    case Activation::Tanh: sharc::tanh_in_place(m.data(), static_cast<std::size_t>(m.size()), kKernelWidth); break;
    case Activation::Relu: m = m.array().max(0.0); break;
    case Activation::Sigmoid:
      m = -m;
      sharc::exp_in_place(m.data(), static_cast<std::size_t>(m.size()), kKernelWidth);
      m = (1.0 + m.array()).inverse();
      break;
    case Activation::Linear: break;
  }
}

// d(activation)/dz written with the activation's output `a` (and input `z` for ReLU).
void multiply_derivative(Activation act, const Eigen::MatrixXd& z, const Eigen::MatrixXd& a, Eigen::MatrixXd& g) {
  switch (act) {
    case Activation::Tanh: g.array() *= 1.0 - a.array().square(); break;
    case Activation::Relu: g.array() *= (z.array() > 0.0).cast<double>(); break;
    case Activation::Sigmoid: g.array() *= a.array() * (1.0 - a.array()); break;
    case Activation::Linear: break;
  }
}

// Buffers of one forward/backward pass, kept across mini-batches: fresh matrices per batch cost more in
// page faults than the arithmetic of a 3-25-4 network.
struct Workspace {
  std::vector<Eigen::MatrixXd> z;  // pre-activations per layer
  std::vector<Eigen::MatrixXd> a;  // a[l] = activation of layer l (softmax posteriors for the last)
  Eigen::RowVectorXd column_max, column_sum;
  Eigen::MatrixXd delta, back;
};

// Forward pass; returns the summed weighted cross-entropy (not yet averaged) and leaves the softmax
// posteriors in w.a.back().
double forward(const std::vector<DenseLayer>& layers, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
               std::span<const int> labels, std::span<const double> weights, Workspace& w) {
  const std::size_t L = layers.size();
  w.z.resize(L);
  w.a.resize(L);
  for (std::size_t l = 0; l < L; ++l) {
    if (l == 0) w.z[l].noalias() = layers[l].weights * inputs;
    else w.z[l].noalias() = layers[l].weights * w.a[l - 1];
    w.z[l].colwise() += layers[l].bias;
    w.a[l] = w.z[l];
    if (l + 1 < L) activate(layers[l].activation, w.a[l]);
  }
  // Softmax shifted by each column's maximum; log-sum-exp for the loss so it never takes log(0).
  Eigen::MatrixXd& p = w.a[L - 1];
  w.column_max = p.colwise().maxCoeff();
  p.rowwise() -= w.column_max;
  const Eigen::MatrixXd& logits = w.z[L - 1];
  double total = 0.0;
  w.column_sum.resize(p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const auto y = static_cast<Eigen::Index>(labels[static_cast<std::size_t>(i)]);
    total -= (weights.empty() ? 1.0 : weights[static_cast<std::size_t>(i)]) * (logits(y, i) - w.column_max[i]);
  }
  sharc::exp_in_place(p.data(), static_cast<std::size_t>(p.size()), kKernelWidth);
  w.column_sum = p.colwise().sum();
  p.array().rowwise() /= w.column_sum.array();
  if (weights.empty()) return total + w.column_sum.array().log().sum();
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    total += weights[static_cast<std::size_t>(i)] * std::log(w.column_sum[i]);
  return total;
}

double decay_term(const std::vector<DenseLayer>& layers, double weight_decay) {
  if (weight_decay == 0.0) return 0.0;
  double s = 0.0;
  for (const auto& l : layers) s += l.weights.squaredNorm();
  return 0.5 * weight_decay * s;
}

double loss_and_gradient(const std::vector<DenseLayer>& layers, const Eigen::MatrixXd& inputs,
                         const std::vector<int>& labels, const std::vector<double>& weights, double weight_decay,
                         std::vector<DenseLayer>& gradient, Workspace& w) {
  const double n = static_cast<double>(std::max<Eigen::Index>(1, inputs.cols()));
  const double value = forward(layers, inputs, labels, weights, w) / n + decay_term(layers, weight_decay);
  const std::size_t L = layers.size();
  gradient.resize(L);
  // Softmax cross-entropy: dE/dlogits = (p - onehot(y)) w / n.
  w.delta = w.a[L - 1];
  for (Eigen::Index i = 0; i < w.delta.cols(); ++i)
    w.delta(static_cast<Eigen::Index>(labels[static_cast<std::size_t>(i)]), i) -= 1.0;
  if (weights.empty()) {
    w.delta /= n;
  } else {
    for (Eigen::Index i = 0; i < w.delta.cols(); ++i) w.delta.col(i) *= weights[static_cast<std::size_t>(i)] / n;
  }
  for (std::size_t l = L; l-- > 0;) {
    const Eigen::MatrixXd& in = l == 0 ? inputs : w.a[l - 1];
    gradient[l].activation = layers[l].activation;
    gradient[l].weights.noalias() = w.delta * in.transpose();
    gradient[l].weights += weight_decay * layers[l].weights;
    gradient[l].bias = w.delta.rowwise().sum();
    if (l == 0) break;
    w.back.noalias() = layers[l].weights.transpose() * w.delta;
    multiply_derivative(layers[l - 1].activation, w.z[l - 1], w.a[l - 1], w.back);
    w.delta.swap(w.back);
  }
  return value;
}

}  // namespace

double loss(const std::vector<DenseLayer>& layers, const Eigen::MatrixXd& inputs, const std::vector<int>& labels,
            const std::vector<double>& weights, double weight_decay) {
  Workspace w;
  const double total = forward(layers, inputs, labels, weights, w);
  return total / static_cast<double>(std::max<Eigen::Index>(1, inputs.cols())) + decay_term(layers, weight_decay);
}

double loss_and_gradient(const std::vector<DenseLayer>& layers, const Eigen::MatrixXd& inputs,
                         const std::vector<int>& labels, const std::vector<double>& weights, double weight_decay,
                         std::vector<DenseLayer>& gradient) {
  Workspace w;
  return loss_and_gradient(layers, inputs, labels, weights, weight_decay, gradient, w);
}

std::vector<DenseLayer> init_layers(int n_in, const std::vector<int>& hidden, int n_out, Activation activation,
                                    std::uint64_t seed) {
  Rng rng(seed);
  std::vector<int> sizes{n_in};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(n_out);
  std::vector<DenseLayer> layers;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    DenseLayer layer;
    const int fan_in = sizes[l];
    const int fan_out = sizes[l + 1];
    // Glorot uniform keeps the variance of tanh units' inputs near 1 at the start.
    const double limit = std::sqrt(6.0 / (fan_in + fan_out));
    layer.weights.resize(fan_out, fan_in);
    for (Eigen::Index i = 0; i < layer.weights.size(); ++i) layer.weights.data()[i] = rng.uniform(-limit, limit);
    layer.bias = Eigen::VectorXd::Zero(fan_out);
    layer.activation = l + 2 == sizes.size() ? Activation::Linear : activation;
    layers.push_back(std::move(layer));
  }
  return layers;
}

namespace {

void check(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

struct Adam {
  std::vector<DenseLayer> m, v;
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  long step = 0;

  explicit Adam(const std::vector<DenseLayer>& layers) {
    for (const auto& l : layers) {
      DenseLayer z;
      z.weights = Eigen::MatrixXd::Zero(l.weights.rows(), l.weights.cols());
      z.bias = Eigen::VectorXd::Zero(l.bias.size());
      m.push_back(z);
      v.push_back(z);
    }
  }
  void update(std::vector<DenseLayer>& layers, const std::vector<DenseLayer>& g, double lr) {
    ++step;
    const double c1 = 1.0 - std::pow(beta1, static_cast<double>(step));
    const double c2 = 1.0 - std::pow(beta2, static_cast<double>(step));
    for (std::size_t l = 0; l < layers.size(); ++l) {
      m[l].weights = beta1 * m[l].weights + (1 - beta1) * g[l].weights;
      v[l].weights = beta2 * v[l].weights + (1 - beta2) * g[l].weights.cwiseAbs2();
      layers[l].weights.array() -= lr * (m[l].weights.array() / c1) / ((v[l].weights.array() / c2).sqrt() + eps);
      m[l].bias = beta1 * m[l].bias + (1 - beta1) * g[l].bias;
      v[l].bias = beta2 * v[l].bias + (1 - beta2) * g[l].bias.cwiseAbs2();
      layers[l].bias.array() -= lr * (m[l].bias.array() / c1) / ((v[l].bias.array() / c2).sqrt() + eps);
    }
  }
};

// In chunks of at most 2 048 columns, so that the workspace of the mini-batches serves here too: the
// whole training set at once would mean fresh megabytes, whose page faults cost more than the arithmetic.
double accuracy_of(const std::vector<DenseLayer>& layers, const Eigen::MatrixXd& inputs, const std::vector<int>& labels,
                   double& loss_out, Workspace& w) {
  constexpr Eigen::Index kChunk = 2048;
  double total_loss = 0.0;
  std::size_t correct = 0;
  for (Eigen::Index start = 0; start < inputs.cols(); start += kChunk) {
    const Eigen::Index n = std::min(kChunk, inputs.cols() - start);
    const std::span<const int> chunk_labels(labels.data() + start, static_cast<std::size_t>(n));
    total_loss += forward(layers, inputs.middleCols(start, n), chunk_labels, {}, w);
    const Eigen::MatrixXd& p = w.a.back();
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index best = 0;
      p.col(i).maxCoeff(&best);
      if (best == chunk_labels[static_cast<std::size_t>(i)]) ++correct;
    }
  }
  loss_out = total_loss / static_cast<double>(std::max<Eigen::Index>(1, inputs.cols()));
  return labels.empty() ? 0.0 : static_cast<double>(correct) / static_cast<double>(labels.size());
}

}  // namespace

void apply_arch(Arch arch, TrainOptions& options) {
  options.hidden = {25};
  options.direction_memory = arch == Arch::Memory;
  options.memory = DirectionMemoryConfig{};
}

namespace {

void check_options(const TrainOptions& o) {
  check(!o.hidden.empty() && o.hidden.size() <= 8, "hidden: 1 to 8 hidden layers");
  for (int h : o.hidden) check(h >= 1 && h <= 4096, "hidden: layer widths must be in [1, 4096]");
  check(o.max_epochs >= 1 && o.max_epochs <= 100000, "epochs must be in [1, 100000]");
  check(o.batch_size >= 1 && o.batch_size <= 1 << 20, "batch size must be in [1, 2^20]");
  check(std::isfinite(o.learning_rate) && o.learning_rate > 0.0 && o.learning_rate < 10.0, "learning rate must be in (0, 10)");
  check(std::isfinite(o.weight_decay) && o.weight_decay >= 0.0, "weight decay must be >= 0");
  check(o.validation_fraction >= 0.0 && o.validation_fraction <= 0.5, "validation fraction must be in [0, 0.5]");
  check(o.patience >= 1, "patience must be >= 1");
}

// The rows with the direction memory's inputs, computed once in row order as the controller computes
// them online.
Dataset with_direction_memory(const Dataset& raw_data, const TrainOptions& o) {
  Dataset derived;
  derived.file = raw_data.file;
  derived.y = raw_data.y;
  derived.class_names = raw_data.class_names;
  derived.line = raw_data.line;
  derived.x = model_inputs(raw_data, o.rich_inputs ? InputLayout::Rich : InputLayout::Memory, o.memory, o.stream);
  return derived;
}

// The tail of each class for validation (early stopping), or every row for training.
Split training_split(const Dataset& data, double validation_fraction) {
  Split split;
  if (validation_fraction > 0.0) split = tail_split(data.y, data.class_names.size(), validation_fraction);
  else {
    split.train.resize(data.size());
    std::iota(split.train.begin(), split.train.end(), std::size_t{0});
  }
  return split;
}

// Per-input mean and standard deviation of the training rows only.
struct Standardisation {
  Eigen::VectorXd mean, std_dev;

  Standardisation(const Eigen::MatrixXd& x, const std::vector<std::size_t>& train) {
    const Eigen::Index n_in = x.cols();
    mean = Eigen::VectorXd::Zero(n_in);
    std_dev = Eigen::VectorXd::Zero(n_in);
    for (auto i : train) mean += x.row(static_cast<Eigen::Index>(i)).transpose();
    mean /= static_cast<double>(train.size());
    for (auto i : train) std_dev += (x.row(static_cast<Eigen::Index>(i)).transpose() - mean).cwiseAbs2();
    std_dev = (std_dev / static_cast<double>(train.size())).cwiseSqrt();
    for (Eigen::Index k = 0; k < n_in; ++k)
      if (!(std_dev[k] > 1e-12)) std_dev[k] = 1.0;  // a constant input carries no information
  }

  // The rows as standardised columns, and their labels.
  Eigen::MatrixXd columns(const Dataset& data, const std::vector<std::size_t>& rows, std::vector<int>& labels) const {
    Eigen::MatrixXd m(mean.size(), static_cast<Eigen::Index>(rows.size()));
    labels.resize(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      m.col(static_cast<Eigen::Index>(k)) =
          (data.x.row(static_cast<Eigen::Index>(rows[k])).transpose() - mean).cwiseQuotient(std_dev);
      labels[k] = data.y[rows[k]];
    }
    return m;
  }
};

// Inverse class frequencies of the training rows (all 1 without balancing), so that each present class
// weighs the same in the loss.
std::vector<double> class_weights(const std::vector<int>& y_train, std::size_t n_classes, bool balance) {
  std::vector<double> class_weight(n_classes, 1.0);
  if (!balance) return class_weight;
  std::vector<std::size_t> train_counts(n_classes, 0);
  for (int y : y_train) ++train_counts[static_cast<std::size_t>(y)];
  const auto present_train = std::count_if(train_counts.begin(), train_counts.end(), [](auto c) { return c > 0; });
  for (std::size_t c = 0; c < n_classes; ++c)
    if (train_counts[c] > 0)
      class_weight[c] = static_cast<double>(y_train.size()) /
                        (static_cast<double>(present_train) * static_cast<double>(train_counts[c]));
  return class_weight;
}

// Mini-batch Adam over the standardised training columns, one shuffled epoch per call.
class EpochRunner {
 public:
  EpochRunner(const Eigen::MatrixXd& x_train, const std::vector<int>& y_train, std::vector<double> class_weight,
              const TrainOptions& o)
      : x_train_(x_train), y_train_(y_train), class_weight_(std::move(class_weight)), o_(o),
        order_(y_train.size()), rng_(derive_seed(o.seed, 1)) {
    std::iota(order_.begin(), order_.end(), std::size_t{0});
  }

  // Returns the epoch's mean training loss.
  double run(std::vector<DenseLayer>& layers, Adam& adam) {
    shuffle(order_.begin(), order_.end(), rng_);
    const auto batch = static_cast<std::size_t>(o_.batch_size);
    double train_loss = 0.0;
    for (std::size_t start = 0; start < order_.size(); start += batch) {
      const std::size_t end = std::min(order_.size(), start + batch);
      gather(start, end);
      train_loss += loss_and_gradient(layers, xb_, yb_, wb_, o_.weight_decay, grad_, ws_) *
                    static_cast<double>(end - start);
      adam.update(layers, grad_, o_.learning_rate);
    }
    return train_loss / static_cast<double>(std::max<std::size_t>(1, order_.size()));
  }

  Workspace& workspace() { return ws_; }

 private:
  // The batch order_[start, end) into xb_, yb_ and (when balancing) wb_.
  void gather(std::size_t start, std::size_t end) {
    const std::size_t rows = end - start;
    yb_.resize(rows);
    wb_.resize(o_.balance_classes ? rows : 0);
    for (std::size_t k = start; k < end; ++k) {
      yb_[k - start] = y_train_[order_[k]];
      if (o_.balance_classes) wb_[k - start] = class_weight_[static_cast<std::size_t>(yb_[k - start])];
    }
    xb_.resize(x_train_.rows(), static_cast<Eigen::Index>(rows));
    for (std::size_t k = start; k < end; ++k)
      xb_.col(static_cast<Eigen::Index>(k - start)) = x_train_.col(static_cast<Eigen::Index>(order_[k]));
  }

  const Eigen::MatrixXd& x_train_;
  const std::vector<int>& y_train_;
  std::vector<double> class_weight_;
  const TrainOptions& o_;
  std::vector<std::size_t> order_;
  Rng rng_;
  Eigen::MatrixXd xb_;
  std::vector<int> yb_;
  std::vector<double> wb_;
  std::vector<DenseLayer> grad_;
  Workspace ws_;
};

MlpModel assemble_model(std::vector<DenseLayer> layers, const Standardisation& standardisation,
                     const Dataset& data, const TrainOptions& o) {
  MlpModel model;
  model.layers = std::move(layers);
  model.input_mean = standardisation.mean;
  model.input_std = standardisation.std_dev;
  model.class_names = data.class_names;
  if (o.direction_memory && o.rich_inputs) model.feature_names.assign(kRichInputNames.begin(), kRichInputNames.end());
  else if (o.direction_memory) model.feature_names.assign(kMemoryInputNames.begin(), kMemoryInputNames.end());
  else model.feature_names.assign(kFeatureNames.begin(), kFeatureNames.end());
  model.memory = o.memory;
  model.validate();
  return model;
}

}  // namespace

TrainResult train_mlp(const Dataset& raw_data, const TrainOptions& o,
                      const std::function<void(const EpochReport&)>& on_epoch) {
  const Dataset derived = o.direction_memory ? with_direction_memory(raw_data, o) : Dataset{};
  const Dataset& data = o.direction_memory ? derived : raw_data;
  check_options(o);
  const auto counts = data.class_counts();
  const auto present = std::count_if(counts.begin(), counts.end(), [](std::size_t c) { return c > 0; });
  check(present >= 2, "the data must have at least two classes");

  const std::size_t n_classes = data.class_names.size();
  const Split split = training_split(data, o.validation_fraction);
  const bool validate = !split.test.empty();
  const Standardisation standardisation(data.x, split.train);
  std::vector<int> y_train, y_val;
  const Eigen::MatrixXd x_train = standardisation.columns(data, split.train, y_train);
  const Eigen::MatrixXd x_val = standardisation.columns(data, split.test, y_val);

  EpochRunner epochs(x_train, y_train, class_weights(y_train, n_classes, o.balance_classes), o);
  std::vector<DenseLayer> layers = init_layers(static_cast<int>(data.x.cols()), o.hidden, static_cast<int>(n_classes),
                                               o.activation, derive_seed(o.seed, 0));
  Adam adam(layers);
  std::vector<DenseLayer> best = layers;
  TrainResult result;
  result.train_rows = split.train.size();
  result.validation_rows = split.test.size();
  double best_loss = std::numeric_limits<double>::infinity();
  int since_best = 0;
  Workspace validation_ws;
  // Early stopping on the validation loss (the training loss without validation rows).
  for (int epoch = 1; epoch <= o.max_epochs; ++epoch) {
    EpochReport report;
    report.epoch = epoch;
    report.train_loss = epochs.run(layers, adam);
    report.validation_loss = std::numeric_limits<double>::quiet_NaN();
    report.validation_accuracy = std::numeric_limits<double>::quiet_NaN();
    if (validate)
      report.validation_accuracy = accuracy_of(layers, x_val, y_val, report.validation_loss, validation_ws);
    const double monitored = validate ? report.validation_loss : report.train_loss;
    result.history.push_back(report);
    result.epochs_run = epoch;
    if (on_epoch) on_epoch(report);
    if (monitored < best_loss - 1e-6) {
      best_loss = monitored;
      best = layers;
      result.best_epoch = epoch;
      since_best = 0;
    } else if (++since_best >= o.patience) {
      break;
    }
  }

  result.model = assemble_model(best, standardisation, data, o);
  double unused = 0.0;
  result.train_accuracy = accuracy_of(best, x_train, y_train, unused, epochs.workspace());
  if (validate) result.validation_accuracy = accuracy_of(best, x_val, y_val, result.validation_loss, validation_ws);
  else {
    result.validation_loss = std::numeric_limits<double>::quiet_NaN();
    result.validation_accuracy = std::numeric_limits<double>::quiet_NaN();
  }
  return result;
}

}  // namespace sharc::learn
