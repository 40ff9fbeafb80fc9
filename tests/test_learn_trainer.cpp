// Trainer: learns a separable problem, is deterministic per seed, and its gradient is the derivative
// of its loss (central finite differences).
#include "learn/dataset.hpp"
#include "learn/metrics.hpp"
#include "learn/provenance.hpp"
#include "sharc/random.hpp"
#include "learn/trainer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>
#include <tuple>

using namespace sharc;
using namespace sharc::learn;

namespace {

// Three classes told apart by the angle alone (0-0.8, 1.2-1.9, 2.4-pi), with uninformative force and
// distance: the problem a Table 1 classifier must at least solve.
Dataset separable(std::size_t n_per_class, std::uint64_t seed) {
  Rng rng(seed);
  Dataset d;
  d.class_names = {"coinciding", "coinciding_deviation", "opposite"};
  const double lo[3] = {0.0, 1.2, 2.4};
  const double hi[3] = {0.8, 1.9, std::numbers::pi};
  d.x.resize(static_cast<Eigen::Index>(3 * n_per_class), 3);
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < n_per_class; ++i) {
      const auto r = static_cast<Eigen::Index>(c * n_per_class + i);
      d.x(r, 0) = rng.uniform(2.0, 30.0);
      d.x(r, 1) = rng.uniform(lo[c], hi[c]);
      d.x(r, 2) = rng.uniform(0.0, 0.1);
      d.y.push_back(static_cast<int>(c));
      d.line.push_back(r + 2);
    }
  return d;
}

}  // namespace

TEST(LearnTrainer, LearnsSeparableProblemToNearlyHundredPercent) {
  const Dataset train = separable(400, 1);
  const Dataset test = separable(200, 2);
  TrainOptions o;
  o.max_epochs = 150;
  const TrainResult r = train_mlp(train, o);
  EXPECT_GE(r.train_accuracy, 0.99);
  EXPECT_GE(r.validation_accuracy, 0.98);
  const Confusion c = confusion_of(test, predict(r.model, test.x));
  EXPECT_GE(c.accuracy(), 0.98) << c.format();
  // The model the trainer returns is what the core runs: 3-25-3, tanh hidden, linear logits.
  ASSERT_EQ(r.model.layers.size(), 2u);
  EXPECT_EQ(r.model.layers[0].weights.rows(), 25);
  EXPECT_EQ(r.model.layers[0].activation, Activation::Tanh);
  EXPECT_EQ(r.model.layers[1].activation, Activation::Linear);
  EXPECT_EQ(r.model.class_names, train.class_names);
  EXPECT_LE(r.best_epoch, r.epochs_run);
}

TEST(LearnTrainer, StandardisesWithTheTrainingRowsStatistics) {
  const Dataset d = separable(100, 3);
  TrainOptions o;
  o.max_epochs = 2;
  o.validation_fraction = 0.0;  // all rows train: the statistics are the whole file's
  const TrainResult r = train_mlp(d, o);
  const Eigen::VectorXd mean = d.x.colwise().mean().transpose();
  const Eigen::VectorXd sd = ((d.x.rowwise() - mean.transpose()).array().square().colwise().mean()).sqrt().transpose();
  EXPECT_LT((r.model.input_mean - mean).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((r.model.input_std - sd).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(LearnTrainer, DeterministicForAGivenSeed) {
  const Dataset d = separable(150, 4);
  TrainOptions o;
  o.max_epochs = 20;
  o.seed = 7;
  const TrainResult a = train_mlp(d, o);
  const TrainResult b = train_mlp(d, o);
  ASSERT_EQ(a.epochs_run, b.epochs_run);
  for (std::size_t l = 0; l < a.model.layers.size(); ++l) {
    EXPECT_EQ(a.model.layers[l].weights, b.model.layers[l].weights);
    EXPECT_EQ(a.model.layers[l].bias, b.model.layers[l].bias);
  }
  o.seed = 8;
  const TrainResult c = train_mlp(d, o);
  EXPECT_NE(a.model.layers[0].weights, c.model.layers[0].weights);
}

TEST(LearnTrainer, ProvenanceRecordsTheDataTheSettingsAndTheDate) {
  const Dataset d = separable(40, 5);
  TrainOptions o;
  o.max_epochs = 3;
  o.seed = 9;
  const TrainResult r = train_mlp(d, o);
  // SOURCE_DATE_EPOCH pins the date (reproducible builds): 86400 s after the epoch is 1970-01-02.
  ::setenv("SOURCE_DATE_EPOCH", "86400", 1);
  const nlohmann::json p = training_provenance(d, r, o.seed, "paper", "sharc train --data x.csv");
  ::unsetenv("SOURCE_DATE_EPOCH");
  EXPECT_EQ(p["date"], "1970-01-02T00:00:00Z");
  EXPECT_EQ(p["samples"], 120);
  EXPECT_EQ(p["class_counts"]["coinciding"], 40);
  EXPECT_EQ(p["class_counts"]["opposite"], 40);
  EXPECT_EQ(p["seed"], 9);
  EXPECT_EQ(p["arch"], "paper");
  EXPECT_EQ(p["command"], "sharc train --data x.csv");
  EXPECT_EQ(p["trainer"]["epochs_run"], r.epochs_run);
  EXPECT_EQ(p["trainer"]["train_rows"], r.train_rows);
  EXPECT_EQ(p["trainer"]["train_rows"].get<std::size_t>() + p["trainer"]["validation_rows"].get<std::size_t>(), 120u);
  EXPECT_FALSE(p["sharc_version"].get<std::string>().empty());
}

TEST(LearnTrainer, GradientMatchesFiniteDifferences) {
  for (const Activation act : {Activation::Tanh, Activation::Sigmoid, Activation::Relu}) {
    std::vector<DenseLayer> layers = init_layers(3, {6, 5}, 4, act, 11);
    Rng rng(12);
    for (auto& l : layers)
      for (Eigen::Index i = 0; i < l.bias.size(); ++i) l.bias[i] = rng.uniform(-0.5, 0.5);
    Eigen::MatrixXd x(3, 9);
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.normal();
    const std::vector<int> y{0, 1, 2, 3, 0, 1, 2, 3, 1};
    const std::vector<double> w{1.0, 0.5, 2.0, 1.0, 1.5, 1.0, 0.7, 1.2, 1.0};
    const double decay = 1e-3;
    std::vector<DenseLayer> g;
    loss_and_gradient(layers, x, y, w, decay, g);
    const double h = 1e-6;
    double worst = 0.0;
    for (std::size_t l = 0; l < layers.size(); ++l) {
      for (int which = 0; which < 2; ++which) {
        Eigen::Map<Eigen::VectorXd> p = which == 0
            ? Eigen::Map<Eigen::VectorXd>(layers[l].weights.data(), layers[l].weights.size())
            : Eigen::Map<Eigen::VectorXd>(layers[l].bias.data(), layers[l].bias.size());
        const Eigen::VectorXd analytic =
            which == 0 ? Eigen::Map<const Eigen::VectorXd>(g[l].weights.data(), g[l].weights.size()).eval() : g[l].bias;
        for (Eigen::Index i = 0; i < p.size(); ++i) {
          const double keep = p[i];
          p[i] = keep + h;
          const double up = loss(layers, x, y, w, decay);
          p[i] = keep - h;
          const double down = loss(layers, x, y, w, decay);
          p[i] = keep;
          const double numeric = (up - down) / (2 * h);
          worst = std::max(worst, std::abs(numeric - analytic[i]) / std::max(1e-3, std::abs(numeric) + std::abs(analytic[i])));
        }
      }
    }
    // ReLU has kinks, but with random inputs none lies within h of a parameter's kink.
    EXPECT_LT(worst, 1e-5) << "activation " << to_string(act);
  }
}

TEST(LearnTrainer, BalancedWeightsLiftTheRareClass) {
  // A rare class overlapping a frequent one: weighting classes by 1/frequency raises its recall.
  Rng rng(5);
  Dataset d;
  d.class_names = {"coinciding", "opposite"};
  const std::size_t n_common = 1800, n_rare = 200;
  d.x.resize(static_cast<Eigen::Index>(n_common + n_rare), 3);
  for (std::size_t i = 0; i < n_common + n_rare; ++i) {
    const bool rare = i >= n_common;
    const auto r = static_cast<Eigen::Index>(i);
    d.x(r, 0) = rng.uniform(0.0, 10.0);
    d.x(r, 1) = rare ? rng.normal(1.8, 0.5) : rng.normal(1.2, 0.5);
    d.x(r, 2) = 0.0;
    d.y.push_back(rare ? 1 : 0);
    d.line.push_back(r + 2);
  }
  TrainOptions o;
  o.max_epochs = 40;
  o.validation_fraction = 0.0;
  const auto plain = confusion_of(d, predict(train_mlp(d, o).model, d.x));
  o.balance_classes = true;
  const auto balanced = confusion_of(d, predict(train_mlp(d, o).model, d.x));
  EXPECT_GT(balanced.recall(1), plain.recall(1) + 0.2);
  EXPECT_GT(balanced.balanced_accuracy(), plain.balanced_accuracy());
}

TEST(LearnTrainer, RejectsBadOptionsAndSingleClassData) {
  Dataset d = separable(20, 6);
  TrainOptions o;
  o.hidden = {};
  EXPECT_THROW((void)train_mlp(d, o), std::invalid_argument);
  o = TrainOptions{};
  o.learning_rate = -1.0;
  EXPECT_THROW((void)train_mlp(d, o), std::invalid_argument);
  o = TrainOptions{};
  for (auto& y : d.y) y = 0;
  EXPECT_THROW((void)train_mlp(d, o), std::invalid_argument);
}

TEST(LearnRng, ReproducibleAndUniform) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
  Rng r(1);
  double sum = 0.0, sum2 = 0.0;
  std::size_t bins[4] = {0, 0, 0, 0};
  for (int i = 0; i < 40000; ++i) {
    const double n = r.normal();
    sum += n;
    sum2 += n * n;
    ++bins[r.below(4)];
  }
  EXPECT_NEAR(sum / 40000, 0.0, 0.02);
  EXPECT_NEAR(sum2 / 40000, 1.0, 0.03);
  for (auto c : bins) EXPECT_NEAR(static_cast<double>(c), 10000.0, 400.0);
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
  EXPECT_NE(derive_seed(1, 0), derive_seed(2, 0));
}

