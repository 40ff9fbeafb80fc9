// The direction memory: its update by hand, its independence of the sampling rate, models
// that read it by name, and the no-contact gate.
#include "rule_model.hpp"

#include <sharc/config_error.hpp>
#include <sharc/intention.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

using namespace sharc;

namespace {
constexpr double kPi = std::numbers::pi;

ClassificationState primed_at(double angle, const DirectionMemoryConfig& cfg) {
  ClassificationState s;
  advance_direction_memory(cfg, 0.01, Features{.force_norm = 10.0, .angle = angle, .distance = 0.0}, s);
  s.primed = true;
  return s;
}
}  // namespace

TEST(DirectionMemory, StartsAtTheFirstDirectionThenMovesByTheImpulse) {
  const DirectionMemoryConfig cfg{2.0, 0.0};
  ClassificationState s = primed_at(0.0, cfg);
  EXPECT_DOUBLE_EQ(s.memory_cos, 1.0);
  EXPECT_DOUBLE_EQ(s.memory_sin, 0.0);
  // 20 N for 10 ms at pi/2: an impulse of 0.2 N s against 2 N s, k = 1 - e^-0.1 = 0.0951626.
  advance_direction_memory(cfg, 0.01, Features{.force_norm = 20.0, .angle = kPi / 2, .distance = 0.0}, s);
  EXPECT_NEAR(s.memory_cos, 0.9048374180, 1e-9);
  EXPECT_NEAR(s.memory_sin, 0.0951625820, 1e-9);
}

TEST(DirectionMemory, HoldsWithoutForceAndFollowsAtTheHoldRateWithAny) {
  const DirectionMemoryConfig cfg{2.0, 0.2};
  ClassificationState s = primed_at(0.0, cfg);
  // No force: no direction (the angle is the undefined pi/2), nothing moves, however long.
  for (int i = 0; i < 1000; ++i)
    advance_direction_memory(cfg, 0.001, Features{.force_norm = 0.0, .angle = kPi / 2, .distance = 0.0}, s);
  EXPECT_DOUBLE_EQ(s.memory_cos, 1.0);
  EXPECT_DOUBLE_EQ(s.memory_sin, 0.0);
  // 1 N backwards for 10 ms: rate 1 / 2 + 1 / 0.2 = 5.5 /s, k = 1 - e^-0.055.
  advance_direction_memory(cfg, 0.01, Features{.force_norm = 1.0, .angle = kPi, .distance = 0.0}, s);
  const double k = 1.0 - std::exp(-0.055);
  EXPECT_NEAR(s.memory_cos, 1.0 - 2.0 * k, 1e-12);
  EXPECT_NEAR(s.memory_sin, 0.0, 1e-12);
}

TEST(DirectionMemory, StartsWithTheFirstPushOfAPath) {
  // A decision begins inside the deadband (no force, the undefined angle): the memory follows the current
  // direction until the first force, then starts from that push's direction, not from "sideways".
  const DirectionMemoryConfig cfg{2.0, 0.2};
  ClassificationState s;
  for (int i = 0; i < 3; ++i) {
    advance_direction_memory(cfg, 0.001, Features{.force_norm = 0.0, .angle = kPi / 2, .distance = 0.0}, s);
    s.primed = true;
  }
  EXPECT_FALSE(s.memory_started);
  advance_direction_memory(cfg, 0.001, Features{.force_norm = 1.5, .angle = 0.0, .distance = 0.0}, s);
  EXPECT_TRUE(s.memory_started);
  EXPECT_DOUBLE_EQ(s.memory_cos, 1.0);
  EXPECT_DOUBLE_EQ(s.memory_sin, 0.0);
}

TEST(DirectionMemory, SameMemoryAt1kHzAnd100Hz) {
  // The update is exact for a constant input over a step, so ten 1 ms steps equal one 10 ms step: a
  // model trained on 100 Hz recordings sees the same memory in the 1 kHz loop.
  const DirectionMemoryConfig cfg{2.0, 0.2};
  ClassificationState fast = primed_at(0.2, cfg), slow = primed_at(0.2, cfg);
  for (int step = 0; step < 50; ++step) {
    const Features f{.force_norm = 3.0 + 0.5 * step, .angle = 0.05 * step, .distance = 0.0};
    for (int i = 0; i < 10; ++i) advance_direction_memory(cfg, 0.001, f, fast);
    advance_direction_memory(cfg, 0.01, f, slow);
  }
  EXPECT_NEAR(fast.memory_cos, slow.memory_cos, 1e-12);
  EXPECT_NEAR(fast.memory_sin, slow.memory_sin, 1e-12);
}

TEST(DirectionMemory, NonFiniteStepLeavesItAsItWas) {
  const DirectionMemoryConfig cfg{2.0, 0.2};
  ClassificationState s = primed_at(0.3, cfg);
  const double c = s.memory_cos;
  advance_direction_memory(cfg, 0.01, Features{.force_norm = std::nan(""), .angle = 1.0, .distance = 0.0}, s);
  advance_direction_memory(cfg, 0.01, Features{.force_norm = 5.0, .angle = std::nan(""), .distance = 0.0}, s);
  EXPECT_DOUBLE_EQ(s.memory_cos, c);
}

TEST(Intention, MemoryModelRemembersThePushThroughALowForceStretch) {
  IntentionConfig cfg;
  cfg.posterior_time_constant = 0.0;
  const IntentionEstimator est(cfg, test::memory_model());
  MlpWorkspace ws = est.workspace();
  EXPECT_EQ(est.num_inputs(), 5u);
  ClassificationState s;
  const auto step = [&](double f, double a) {
    est.classify(0.01, Features{.force_norm = f, .angle = a, .distance = 0.0}, s, ws);
    return s.behaviour;
  };
  for (int i = 0; i < 50; ++i) step(20.0, 0.1);  // a push along the path
  EXPECT_EQ(s.behaviour, Behaviour::Coinciding);
  // 0.5 N "backwards" for 1 s (the lab recordings' rests read so): 0.5 N s of impulse, e^-0.25 of the memory
  // stays; the instantaneous angle alone would say opposite.
  for (int i = 0; i < 100; ++i) EXPECT_EQ(step(0.5, 3.0), Behaviour::Coinciding) << i;
  // A real push backwards rewrites it within a fraction of a second.
  int steps = 0;
  while (step(25.0, 3.1) != Behaviour::Opposite && steps < 100) ++steps;
  EXPECT_LT(steps, 15);
}

TEST(Intention, ThreeStepClassificationEqualsClassify) {
  const IntentionEstimator est(IntentionConfig{}, test::memory_model(2.0, 0.2));
  MlpWorkspace ws = est.workspace();
  ClassificationState a, b;
  double input[kMaxModelInputs];
  Posteriors raw{};
  for (int i = 0; i < 300; ++i) {
    const Features f{.force_norm = 10.0 + 9.0 * std::sin(0.05 * i), .angle = 1.5 + 1.4 * std::cos(0.03 * i), .distance = 0.01};
    est.classify(0.001, f, a, ws);
    est.prepare_inputs(0.001, f, b, input);
    est.raw_posteriors(1, input, raw.data(), ws);
    est.update_state(0.001, f, raw.data(), b);
    EXPECT_NEAR(a.posteriors[0], b.posteriors[0], 1e-15);
    EXPECT_EQ(a.memory_cos, b.memory_cos);
    EXPECT_EQ(a.behaviour, b.behaviour);
  }
}

TEST(Intention, ModelInputsAreCheckedByName) {
  // The controller computes two layouts, kFeatureNames and kMemoryInputNames; any other list (an
  // unknown input, another order) would be fed the wrong values and is refused.
  MlpModel m = test::memory_model();
  m.feature_names[3] = "force_rate";
  try {
    IntentionEstimator est(IntentionConfig{}, m);
    FAIL() << "an unknown input was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "model.feature_names");
    EXPECT_NE(std::string(e.what()).find("direction_memory_cos"), std::string::npos) << e.what();
  }
  m = test::memory_model();
  std::swap(m.feature_names[3], m.feature_names[4]);
  EXPECT_THROW(IntentionEstimator(IntentionConfig{}, m), ConfigError);
  // Five inputs named as the paper's three: refused, not read as three.
  m = test::memory_model();
  m.feature_names.resize(3);
  EXPECT_THROW(IntentionEstimator(IntentionConfig{}, m), ConfigError);
  EXPECT_EQ(IntentionEstimator(IntentionConfig{}, test::memory_model()).num_inputs(), 5u);
}

TEST(Intention, NoContactGateSaysAccompanyAfterTheForceStaysZero) {
  // Two classes and no accompany, like a model trained on the lab recordings; at zero force (angle pi/2)
  // its logits say opposite.
  MlpModel m;
  DenseLayer out;
  out.weights.resize(2, 3);
  out.weights << 0, 10, 0,  //
      0, -10, 0;
  out.bias = Eigen::Vector2d(-15.0, 15.0);
  out.activation = Activation::Linear;
  m.layers.push_back(out);
  m.input_mean = Eigen::Vector3d::Zero();
  m.input_std = Eigen::Vector3d::Ones();
  m.class_names = {"opposite", "coinciding"};
  IntentionConfig cfg;
  cfg.posterior_time_constant = 0.0;
  cfg.no_contact_time = 0.1;
  m.feature_names.assign(kFeatureNames.begin(), kFeatureNames.end());
  const IntentionEstimator gated(cfg, m);
  cfg.no_contact_time = 0.0;
  const IntentionEstimator ungated(cfg, m);
  MlpWorkspace ws = gated.workspace();
  ClassificationState g, u;
  const Features zero{.force_norm = 0.0, .angle = kUndefinedAngle, .distance = 0.0};
  for (int i = 1; i <= 150; ++i) {
    gated.classify(0.001, zero, g, ws);
    ungated.classify(0.001, zero, u, ws);
    EXPECT_EQ(g.behaviour, i < 100 ? Behaviour::Opposite : Behaviour::Accompany) << i;
    EXPECT_EQ(u.behaviour, Behaviour::Opposite);
  }
  gated.classify(0.001, Features{.force_norm = 10.0, .angle = 0.0, .distance = 0.0}, g, ws);  // touched again
  EXPECT_EQ(g.behaviour, Behaviour::Coinciding);
  EXPECT_EQ(g.no_force_time, 0.0);
  cfg.no_contact_time = -1.0;
  EXPECT_THROW(cfg.validate(), ConfigError);
}

TEST(Intention, DecisionMarginHoldsTheDecidedClassAgainstNearEqualPosteriors) {
  // Raw posteriors given by hand, no filter (T = 0): the filtered ones are the raw ones.
  const auto run = [](double margin, const std::vector<std::array<double, 4>>& raws) {
    IntentionConfig cfg;
    cfg.posterior_time_constant = 0.0;
    cfg.no_contact_time = 0.0;
    cfg.decision_margin = margin;
    const IntentionEstimator est(cfg, test::rule_model());
    ClassificationState s;
    std::vector<int> decided;
    const Features f{.force_norm = 5.0, .angle = 1.0, .distance = 0.0};
    for (const auto& r : raws) {
      Posteriors raw{};
      for (std::size_t k = 0; k < 4; ++k) raw[k] = r[k];
      est.update_state(0.001, f, raw.data(), s);
      decided.push_back(s.decided);
      EXPECT_EQ(s.behaviour, est.behaviour_of(static_cast<std::size_t>(s.decided)));
    }
    return decided;
  };
  const std::vector<std::array<double, 4>> raws{{0.6, 0.4, 0.0, 0.0},    // first decision: the argmax
                                                {0.45, 0.55, 0.0, 0.0},  // 0.55 - 0.45 = 0.10 < 0.2: held
                                                {0.39, 0.61, 0.0, 0.0},  // 0.22 > 0.2: switches
                                                {0.5, 0.5, 0.0, 0.0},    // a tie: held
                                                {0.41, 0.3, 0.29, 0.0}}; // class 0 leads class 1 by 0.11: held
  EXPECT_EQ(run(0.2, raws), (std::vector<int>{0, 0, 1, 1, 1}));
  // A new decision (CandidateSet::restart clears `primed`) decides afresh: the previous decision's class
  // is not held against the new posteriors.
  {
    IntentionConfig cfg;
    cfg.posterior_time_constant = 0.0;
    cfg.no_contact_time = 0.0;
    cfg.decision_margin = 0.2;
    const IntentionEstimator est(cfg, test::rule_model());
    ClassificationState s;
    const Features f{.force_norm = 5.0, .angle = 1.0, .distance = 0.0};
    Posteriors raw{};
    raw[0] = 0.6;
    raw[1] = 0.4;
    est.update_state(0.001, f, raw.data(), s);
    ASSERT_EQ(s.decided, 0);
    s.primed = false;
    raw[0] = 0.45;
    raw[1] = 0.55;
    est.update_state(0.001, f, raw.data(), s);
    EXPECT_EQ(s.decided, 1);
  }
  // Margin 0 is the argmax, as before the margin existed.
  EXPECT_EQ(run(0.0, raws), (std::vector<int>{0, 1, 1, 0, 0}));
}
