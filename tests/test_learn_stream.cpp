// Streams (learn/stream.hpp): the spliced stream's invariants, the streamed figures by hand (decision
// latency, ECE, mode switches), the direction memory restarting with each stream, and a problem only
// a recogniser with history can solve.
#include "learn/dataset.hpp"
#include "sharc/random.hpp"
#include "learn/stream.hpp"
#include "learn/trainer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <set>

using namespace sharc;
using namespace sharc::learn;

namespace {
constexpr double kPi = std::numbers::pi;

// Two saturated classes by angle: logits +-50 (angle - pi/2), posteriors 1 or 0 away from pi/2.
MlpModel sharp_model() {
  MlpModel m;
  DenseLayer l;
  l.weights = Eigen::MatrixXd::Zero(2, 3);
  l.weights(0, 1) = -50.0;
  l.weights(1, 1) = 50.0;
  l.bias = Eigen::VectorXd::Zero(2);
  l.activation = Activation::Linear;
  m.layers = {l};
  m.input_mean = Eigen::Vector3d(0.0, kPi / 2, 0.0);
  m.input_std = Eigen::Vector3d::Ones();
  m.class_names = {"coinciding", "opposite"};
  m.feature_names.assign(kFeatureNames.begin(), kFeatureNames.end());
  return m;
}

// `blocks` of (class, rows): class 0 rows at angle 0.2, class 1 at 2.9, force 10 N, no t column.
Dataset blocks(const std::vector<std::pair<int, int>>& spec) {
  Dataset d;
  d.file = "blocks.csv";
  d.class_names = {"coinciding", "opposite"};
  std::size_t n = 0;
  for (auto [c, rows] : spec) n += static_cast<std::size_t>(rows);
  d.x.resize(static_cast<Eigen::Index>(n), 3);
  std::size_t i = 0;
  for (auto [c, rows] : spec) {
    for (int r = 0; r < rows; ++r, ++i) {
      d.x.row(static_cast<Eigen::Index>(i)) << 10.0, c == 0 ? 0.2 : 2.9, 0.0;
      d.y.push_back(c);
      d.line.push_back(static_cast<long>(i) + 2);
    }
  }
  return d;
}
}  // namespace

TEST(LearnStream, DataWithoutTimeNeedsARowPeriod) {
  const Dataset d = blocks({{0, 5}});
  StreamOptions o;
  o.default_dt = 0.0;
  EXPECT_THROW(stream_steps(d, o), std::invalid_argument);
  o.default_dt = 0.01;
  const StreamSteps s = stream_steps(d, o);
  EXPECT_EQ(s.restart[0], 1);
  EXPECT_EQ(std::count(s.restart.begin(), s.restart.end(), 1), 1);
  EXPECT_DOUBLE_EQ(s.dt[3], 0.01);
}

TEST(LearnStream, SplicedStreamKeepsEveryRowOnceInChunksOfOneClass) {
  // Class blocks of 10 s and 7.35 s at 100 Hz cut into 1-3 s chunks.
  const Dataset d = blocks({{0, 1000}, {1, 735}});
  StreamOptions o;
  o.default_dt = 0.01;
  const Dataset s = splice(d, SpliceOptions{1.0, 3.0, 5}, o);
  ASSERT_EQ(s.size(), d.size());
  // Every row exactly once: the source lines are a permutation.
  std::set<long> lines(s.line.begin(), s.line.end());
  EXPECT_EQ(lines.size(), d.size());
  // Chunks: maximal runs of consecutive source rows; each is one class, 1-4 s long (a remainder below
  // 1 s joins the chunk before it), except that two chunks may happen to follow in file order.
  std::vector<std::size_t> lengths;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i == 0 || s.line[i] != s.line[i - 1] + 1) lengths.push_back(0);
    ++lengths.back();
    if (i > 0 && s.line[i] == s.line[i - 1] + 1) {
      EXPECT_EQ(s.y[i], s.y[i - 1]);
    }
  }
  EXPECT_GE(lengths.size(), 7u);  // 17 s in chunks of at most 4 s
  for (std::size_t len : lengths) EXPECT_GE(len, 100u);
  // Continuous time, one step per row, no user column; same seed, same stream; another seed, another.
  ASSERT_EQ(s.t.size(), s.size());
  EXPECT_DOUBLE_EQ(s.t.front(), 0.0);
  EXPECT_NEAR(s.t.back(), 0.01 * static_cast<double>(s.size() - 1), 1e-9);
  EXPECT_FALSE(s.has_user());
  EXPECT_EQ(splice(d, SpliceOptions{1.0, 3.0, 5}, o).line, s.line);
  EXPECT_NE(splice(d, SpliceOptions{1.0, 3.0, 6}, o).line, s.line);
  EXPECT_THROW(splice(d, SpliceOptions{3.0, 1.0, 5}, o), std::invalid_argument);
}

TEST(LearnStream, DecisionLatencyByHand) {
  // 30 rows of class 0 then 30 of class 1 at 10 ms, posteriors saturated, filter T = 0.05 s:
  // k = dt / (T + dt) = 1/6, the new class leads once 1 - (5/6)^(m + 1) > 0.5, i.e. m = 3 rows after the
  // change: 0.03 s. Without the filter: 0 s.
  const Dataset d = blocks({{0, 30}, {1, 30}});
  StreamOptions o;
  o.default_dt = 0.01;
  o.intention.posterior_time_constant = 0.05;
  const StreamReport r = evaluate_stream(sharp_model(), d, o);
  ASSERT_EQ(r.latencies.size(), 1u);
  EXPECT_NEAR(r.latencies[0], 0.03, 1e-12);
  EXPECT_EQ(r.missed, 0u);
  EXPECT_EQ(r.streamed.count(1, 0), 3u);
  EXPECT_EQ(r.per_sample.count(1, 0), 0u);
  // One true mode switch (Active -> Passive) and one predicted, over 0.6 s: 100 per minute.
  EXPECT_EQ(r.true_mode_switches, 1u);
  EXPECT_EQ(r.mode_switches, 1u);
  EXPECT_NEAR(r.mode_switches_per_minute(), 100.0, 1e-9);
  o.intention.posterior_time_constant = 0.0;
  EXPECT_NEAR(evaluate_stream(sharp_model(), d, o).latency_quantile(0.9), 0.0, 1e-12);
}

TEST(LearnStream, AccuracySinceTheLastChangeByHand) {
  // 150 rows of class 0 then 150 of class 1 at 10 ms, posteriors saturated, filter T = 0.05 s: each
  // class lasts 1.5 s, so 50 rows fall in each of the bins 0-0.5, 0.5-1 and 1-2 s, twice, and none in
  // >= 2 s. The 3 rows after the change that the filter still calls class 0 (DecisionLatencyByHand) are
  // all in the first bin: 97 of 100 right there, every row right in the others.
  const Dataset d = blocks({{0, 150}, {1, 150}});
  StreamOptions o;
  o.default_dt = 0.01;
  o.intention.posterior_time_constant = 0.05;
  StreamReport r = evaluate_stream(sharp_model(), d, o);
  EXPECT_EQ(r.since_change_rows, (std::array<double, 4>{100.0, 100.0, 100.0, 0.0}));
  EXPECT_EQ(r.since_change_right, (std::array<double, 4>{97.0, 100.0, 100.0, 0.0}));
  EXPECT_NEAR(r.since_change_accuracy(0), 0.97, 1e-12);
  EXPECT_TRUE(std::isnan(r.since_change_accuracy(3)));
  const auto j = r.to_json()["streamed_accuracy_since_change"];
  ASSERT_EQ(j.size(), 4u);
  EXPECT_DOUBLE_EQ(j[1]["from_s"].get<double>(), 0.5);
  EXPECT_TRUE(j[3]["to_s"].is_null());
  EXPECT_TRUE(j[3]["streamed_accuracy"].is_null());
  // Pooled reports add up, bin by bin.
  const StreamReport same = r;
  r.add(same);
  EXPECT_EQ(r.since_change_rows[0], 200.0);
  EXPECT_EQ(r.since_change_right[0], 194.0);
}

TEST(LearnStream, NeverRecognisedChangeCountsAsMissedWithItsDuration) {
  // The model always says class 0: the change to class 1 at row 20 is never recognised (0.2 s left).
  MlpModel m = sharp_model();
  m.layers[0].weights.setZero();
  m.layers[0].bias << 1.0, 0.0;
  const Dataset d = blocks({{0, 20}, {1, 20}});
  StreamOptions o;
  o.default_dt = 0.01;
  const StreamReport r = evaluate_stream(m, d, o);
  ASSERT_EQ(r.latencies.size(), 1u);
  EXPECT_NEAR(r.latencies[0], 0.2, 1e-12);
  EXPECT_EQ(r.missed, 1u);
  EXPECT_EQ(r.mode_switches, 0u);
}

TEST(LearnStream, ExpectedCalibrationErrorByHand) {
  // Constant posteriors 0.8 / 0.2 (logit difference ln 4): every row predicted class 0 with confidence
  // 0.8, half of them right: ECE = |0.5 - 0.8| = 0.3. A calibrated 0.5 / 0.5 split would be 0.
  MlpModel m = sharp_model();
  m.layers[0].weights.setZero();
  m.layers[0].bias << std::log(4.0), 0.0;
  const Dataset d = blocks({{0, 50}, {1, 50}});
  StreamOptions o;
  o.default_dt = 0.01;
  EXPECT_NEAR(evaluate_stream(m, d, o).ece(), 0.3, 1e-12);
}

TEST(LearnStream, MemoryRestartsWithEachStream) {
  // Two users: the memory of user 2's first row is its own direction, not user 1's.
  Dataset d = blocks({{0, 10}, {1, 10}});
  d.user.assign(10, 1);
  d.user.resize(20, 2);
  StreamOptions o;
  o.default_dt = 0.01;
  const Eigen::MatrixXd x = model_inputs(d, true, DirectionMemoryConfig{2.0, 0.0}, o);
  ASSERT_EQ(x.cols(), 5);
  EXPECT_DOUBLE_EQ(x(0, 3), std::cos(0.2));
  EXPECT_LT(x(9, 3), std::cos(0.2) + 1e-12);
  EXPECT_DOUBLE_EQ(x(10, 3), std::cos(2.9));  // restarted
  EXPECT_DOUBLE_EQ(x(10, 4), std::sin(2.9));
  // The paper's inputs are the features themselves.
  EXPECT_EQ(model_inputs(d, false, DirectionMemoryConfig{}, o), d.x);
}

namespace {
// Intentions in blocks of 2 s: a 0.3 s push of 15 N along (class 0) or against (class 1) the path, then
// 1.7 s of 0.4 N whose angle is noise. Only the memory of the push tells the rest apart.
Dataset pushes_then_rest(std::uint64_t seed, int blocks_per_class) {
  Rng rng(seed);
  Dataset d;
  d.file = "pushes.csv";
  d.class_names = {"coinciding", "opposite"};
  std::vector<int> order;
  for (int b = 0; b < blocks_per_class; ++b) order.insert(order.end(), {0, 1});
  shuffle(order.begin(), order.end(), rng);
  std::vector<std::array<double, 3>> rows;
  for (int c : order) {
    for (int i = 0; i < 200; ++i) {
      const bool push = i < 30;
      const double angle = push ? (c == 0 ? 0.15 : kPi - 0.15) + rng.normal(0.0, 0.05) : rng.uniform(0.0, kPi);
      rows.push_back({push ? 15.0 + rng.normal(0.0, 1.0) : 0.4, std::clamp(angle, 0.0, kPi), 0.0});
      d.y.push_back(c);
    }
  }
  d.x.resize(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    d.x.row(static_cast<Eigen::Index>(i)) << rows[i][0], rows[i][1], rows[i][2];
    d.t.push_back(0.01 * static_cast<double>(i));
    d.line.push_back(static_cast<long>(i) + 2);
  }
  return d;
}
}  // namespace

TEST(LearnStream, OnlyTheRecogniserWithHistoryLearnsWhatTheRestMeans) {
  const Dataset train = pushes_then_rest(1, 20);
  const Dataset test = pushes_then_rest(2, 10);
  StreamOptions o;
  o.intention.posterior_time_constant = 0.05;
  TrainOptions paper, memory;
  apply_arch(Arch::Paper, paper);
  apply_arch(Arch::Memory, memory);
  paper.max_epochs = memory.max_epochs = 60;
  memory.stream = o;
  const double paper_acc = evaluate_stream(train_mlp(train, paper).model, test, o).streamed.accuracy();
  const TrainResult mem = train_mlp(train, memory);
  EXPECT_EQ(mem.model.feature_names.size(), 5u);
  const double memory_acc = evaluate_stream(mem.model, test, o).streamed.accuracy();
  // Without the hold the memory keeps the push through 1.7 s at 0.4 N (0.68 N s against 2 N s).
  memory.memory.hold_time = 0.0;
  const double impulse_only_acc = evaluate_stream(train_mlp(train, memory).model, test, o).streamed.accuracy();
  // The paper's network can only guess through the rests (85 % of the rows): about 15 % + 85 % / 2.
  EXPECT_LT(paper_acc, 0.7);
  EXPECT_GT(impulse_only_acc, 0.9);
  // The default hold (0.2 s) lets the memory follow even a weak force: it forgets a push within a few
  // tenths of a second of rest, which bounds the decision latency after a change; it still helps here.
  EXPECT_GT(memory_acc, paper_acc + 0.05);
  EXPECT_LT(memory_acc, impulse_only_acc);
}
