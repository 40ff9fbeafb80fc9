// The decision layer: the target belief against hand-computed values, recovery from a wrong
// prediction without a special gesture (the live-lock of the 30-user case study), and the safety
// latch's tracking hold.
#include "closed_loop.hpp"
#include "rule_model.hpp"

#include <sharc/targets.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace sharc;

namespace {
// q, the classifier's probability that the operator heads for a candidate (Coinciding 1, Opposite 0,
// Accompany and Coinciding deviation 1/2), from the rule model's logits at force f [N], angle a [rad],
// distance 0: softmax of (20 - 10 f, 10 a - 20, 10 - 5 a, -5).
double rule_q(double f, double a) {
  const double logits[4] = {20.0 - 10.0 * f, 10.0 * a - 20.0, 10.0 - 5.0 * a, -5.0};
  double sum = 0.0, p[4];
  for (int k = 0; k < 4; ++k) sum += p[k] = std::exp(logits[k]);
  for (double& x : p) x /= sum;
  return p[2] + 0.5 * (p[0] + p[3]);
}
double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }
}  // namespace

TEST(TargetBelief, OneCycleMatchesTheHandComputedPosterior) {
  TargetConfig cfg;
  cfg.candidates.clear();
  cfg.prediction = PredictionRule::Belief;
  const IntentionEstimator intention(IntentionConfig{}, test::rule_model());
  CandidateSet set(cfg, intention);
  const Vec3 a(0.3, 0.0, 0.0), b(-0.3, 0.0, 0.0);
  const std::vector<Vec3> positions{a, b};
  ASSERT_TRUE(set.assign(positions, Vec3::Zero()));
  EXPECT_DOUBLE_EQ(set[0].belief, 0.5);  // no evidence yet: uniform

  const double dt = 0.001, force = 10.0, damping = 255.0;
  const Vec3 f(force, 0.0, 0.0);
  const Vec3 v_operator = f / damping;
  set.classify(dt, Vec3::Zero(), f, v_operator, /*deciding=*/true, intention);

  // Evidence: dt / belief_evidence_time of the floored log-odds log((0.05 + q) / (1.05 - q)).
  const double rate = dt / cfg.belief_evidence_time;
  const double e_a = rate * std::log((0.05 + rule_q(force, 0.0)) / (1.05 - rule_q(force, 0.0)));
  const double e_b = rate * std::log((0.05 + rule_q(force, std::numbers::pi)) / (1.05 - rule_q(force, std::numbers::pi)));
  // Motion: the operator moved s = |v| dt toward a; the detour on the way to b is 2 s.
  const double s = v_operator.norm() * dt;
  const double expected_a = sigmoid((e_a - e_b) + 2.0 * s / cfg.belief_motion_scale);
  EXPECT_NEAR(set[0].belief, expected_a, 1e-12);
  EXPECT_NEAR(set[0].belief + set[1].belief, 1.0, 1e-15);
  EXPECT_GT(e_a, 0.0);
  EXPECT_LT(e_b, 0.0);
}

TEST(TargetBelief, WithoutAClassifierTheMotionAloneDecides) {
  TargetConfig cfg;
  cfg.candidates.clear();
  cfg.prediction = PredictionRule::Belief;
  const IntentionEstimator intention(IntentionConfig{}, std::nullopt);
  CandidateSet set(cfg, intention);
  const std::vector<Vec3> positions{Vec3(0.3, 0.0, 0.0), Vec3(-0.3, 0.0, 0.0), Vec3(0.0, 0.3, 0.0)};
  ASSERT_TRUE(set.assign(positions, Vec3::Zero()));
  const double dt = 0.001, speed = 0.04;
  Vec3 x = Vec3::Zero();
  for (int i = 0; i < 100; ++i) {
    set.classify(dt, x, Vec3(10.0, 0.0, 0.0), Vec3(speed, 0.0, 0.0), true, intention);
    x.x() += speed * dt;
  }
  // Path s = 4 mm toward the first; detours: 0, 2 s (behind), s + sqrt(0.3^2 + s^2) - 0.3 (aside).
  const double s = 100 * speed * dt;
  const double w[3] = {1.0, std::exp(-2.0 * s / cfg.belief_motion_scale),
                       std::exp(-(s + std::hypot(0.3, s) - 0.3) / cfg.belief_motion_scale)};
  const double sum = w[0] + w[1] + w[2];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(set[static_cast<std::size_t>(i)].belief, w[i] / sum, 1e-12) << i;
}

TEST(TargetBelief, EvidenceIsForgottenOverTheMemoryTime) {
  // A candidate opposed for a while, then approached: the belief turns (the operator changed goal).
  TargetConfig cfg;
  cfg.candidates.clear();
  cfg.prediction = PredictionRule::Belief;
  const IntentionEstimator intention(IntentionConfig{}, test::rule_model());
  CandidateSet set(cfg, intention);
  const std::vector<Vec3> positions{Vec3(0.3, 0.0, 0.0), Vec3(-0.3, 0.0, 0.0)};
  ASSERT_TRUE(set.assign(positions, Vec3::Zero()));
  const double dt = 0.001;
  for (int i = 0; i < 1000; ++i) set.classify(dt, Vec3::Zero(), Vec3(-10.0, 0.0, 0.0), Vec3::Zero(), true, intention);
  EXPECT_LT(set[0].belief, 0.05);
  for (int i = 0; i < 3000; ++i) set.classify(dt, Vec3::Zero(), Vec3(10.0, 0.0, 0.0), Vec3::Zero(), true, intention);
  EXPECT_GT(set[0].belief, 0.95);
}

namespace {
// The live-lock: the controller executes candidate `wrong`; the operator's hand pulls
// toward `goal` like a spring saturating at `max_force`, whatever the robot does. Returns the time
// to reach the goal [s] (or -1) and the time spent pushing more than 20 N while the controller still
// assists toward the wrong candidate.
struct Outcome {
  double reach_time = -1.0;
  double fight_time = 0.0;
};
Outcome push_toward_another_candidate(PredictionRule rule, double max_force) {
  ControllerConfig cfg = test::test_config();
  cfg.targets.prediction = rule;
  const Vec3 goal(0.45, 0.40, 0.0), wrong(0.62, 0.28, 0.0), third(0.70, 0.05, 0.0);
  cfg.targets.candidates = {goal, wrong, third};
  Controller controller(cfg, test::rule_model());
  test::Loop loop(controller, Vec3(0.5, 0.0, 0.0));
  loop.run(10, [](const Output&) { return Vec3::Zero(); });
  EXPECT_TRUE(controller.select_target(1));  // the wrong prediction
  Outcome o;
  const double dt = cfg.period;
  for (int i = 0; i < 40000; ++i) {
    loop.run(1, [&](const Output& out) {
      const Vec3 pull = 300.0 * (goal - out.pose_command.position);
      return pull.norm() > max_force ? Vec3(pull.normalized() * max_force) : pull;
    });
    const Output& out = loop.output;
    if (out.force_base.norm() > 20.0 && out.selected_target == 1 && (out.mode == Mode::Active || out.mode == Mode::Guiding))
      o.fight_time += dt;
    if ((out.pose_command.position - goal).norm() < 0.02) {
      o.reach_time = (i + 1) * dt;
      break;
    }
  }
  return o;
}
}  // namespace

TEST(DecisionLayer, AWrongPredictionYieldsToTheOperatorWithoutASpecialGesture) {
  for (const PredictionRule rule : {PredictionRule::Paper, PredictionRule::Belief}) {
    for (const double max_force : {15.0, 35.0}) {
      const Outcome o = push_toward_another_candidate(rule, max_force);
      // Free motion at 15 N is 15 / 255 m/s: the 0.45 m to the goal take ~8 s unassisted.
      EXPECT_GT(o.reach_time, 0.0) << "rule " << static_cast<int>(rule) << ", " << max_force
                                   << " N: the robot never got to the operator's goal (live-lock)";
      EXPECT_LT(o.reach_time, 15.0) << "rule " << static_cast<int>(rule) << ", " << max_force << " N";
      // The override ends a tug of war within shared.override_time (1 s) of the force passing the onset.
      EXPECT_LT(o.fight_time, 1.1) << "rule " << static_cast<int>(rule) << ", " << max_force
                                   << " N: the operator fought the wrong guidance this long";
    }
  }
}

TEST(SafetyLatch, ARobotThatDoesNotFollowItsCommandHoldsAndResynchronises) {
  ControllerConfig cfg = test::test_config();
  cfg.shared.enabled = false;
  cfg.safety.tracking_error_limit = 0.05;
  cfg.safety.release_force = 2.0;  // a 20 N push is a hand on the handle: no release
  Controller controller(cfg);
  test::Loop loop(controller, Vec3(0.5, 0.0, 0.3));
  loop.run(1, [](const Output&) { return Vec3::Zero(); });  // the start-up check: hands off
  loop.run(500, [](const Output&) { return Vec3(20.0, 0.0, 0.0); });
  ASSERT_EQ(loop.output.status, Status::Ok);
  EXPECT_EQ(loop.output.counters.tracking_holds, 0u);
  // The arm is stopped by an obstacle: the measured pose stays where it is while the command moves on.
  const Vec3 stuck = loop.output.pose_command.position;
  Input in = loop.input;
  Output out;
  int cycles_to_hold = -1;
  for (int i = 0; i < 2000 && cycles_to_hold < 0; ++i) {
    in.pose_measured.position = stuck;
    in.wrench_sensor.force = Vec3(20.0, 0.0, 0.0);
    if (controller.update(in, out) == Status::TrackingError) cycles_to_hold = i;
  }
  ASSERT_GE(cycles_to_hold, 0) << "the tracking error was never seen";
  EXPECT_EQ(out.mode, Mode::Hold);
  EXPECT_EQ(out.latch, Latch::TrackingError);
  EXPECT_EQ(out.counters.tracking_holds, 1u);
  EXPECT_GT(out.tracking_error, cfg.safety.tracking_error_limit);
  // The hold re-synchronises: the command comes back to the robot and stops there.
  for (int i = 0; i < 500; ++i) {
    in.pose_measured.position = stuck;
    controller.update(in, out);
  }
  EXPECT_EQ(out.status, Status::TrackingError);  // still pushing: not released
  EXPECT_LT((out.pose_command.position - stuck).norm(), 1e-3);
  EXPECT_LT(out.twist_command.linear.norm(), 1e-9);
  // The operator lets go: released, and the robot follows its command again.
  in.wrench_sensor.force.setZero();
  in.pose_measured = out.pose_command;
  controller.update(in, out);
  EXPECT_EQ(out.status, Status::Ok);
  EXPECT_EQ(out.counters.tracking_holds, 1u);
}

TEST(SafetyLatch, AHoldAtRestDoesNotFollowACreepingRobot) {
  // After the re-synchronisation the hold is at rest. A robot whose inner loop sags then creeps (here
  // 2 mm/s and 2 deg/s, hands off, the measured force just above release_force so the hold stays):
  // the command stays where the hold stopped instead of following it, until the robot is again beyond
  // the tracking limit, which re-synchronises once more.
  ControllerConfig cfg = test::test_config();
  cfg.shared.enabled = false;
  cfg.safety.tracking_error_limit = 0.05;
  cfg.safety.release_force = 2.0;
  Controller controller(cfg);
  test::Loop loop(controller, Vec3(0.5, 0.0, 0.3));
  loop.run(1, [](const Output&) { return Vec3::Zero(); });
  loop.run(500, [](const Output&) { return Vec3(20.0, 0.0, 0.0); });
  const Vec3 stuck = loop.output.pose_command.position;
  Input in = loop.input;
  Output out;
  in.wrench_sensor.force = Vec3(20.0, 0.0, 0.0);
  for (int i = 0; i < 2000 && out.status != Status::TrackingError; ++i) {
    in.pose_measured.position = stuck;
    controller.update(in, out);
  }
  ASSERT_EQ(out.status, Status::TrackingError);
  for (int i = 0; i < 500; ++i) controller.update(in, out);  // the hold comes to rest on the robot
  const Pose held = out.pose_command;
  ASSERT_LT((held.position - stuck).norm(), 1e-3);
  in.wrench_sensor.force = Vec3(3.0, 0.0, 0.0);
  const double dt = cfg.period;
  Quat creep_rotation = in.pose_measured.orientation;
  const Quat per_cycle(Eigen::AngleAxisd(2.0 * std::numbers::pi / 180.0 * dt, Vec3::UnitX()));
  for (int i = 0; i < 10000; ++i) {  // 10 s: 2 cm and 20 deg of creep
    in.pose_measured.position += Vec3(0.002 * dt, 0.0, 0.0);
    creep_rotation = (per_cycle * creep_rotation).normalized();
    in.pose_measured.orientation = creep_rotation;
    controller.update(in, out);
    ASSERT_EQ(out.status, Status::TrackingError) << i;
  }
  EXPECT_LT((out.pose_command.position - held.position).norm(), 1e-9) << "the held command crept";
  EXPECT_LT(out.pose_command.orientation.angularDistance(held.orientation), 1e-9);
  // Far beyond the limit (a push of the arm, say): the command comes to the robot again.
  in.pose_measured.position += Vec3(0.1, 0.0, 0.0);
  controller.update(in, out);
  EXPECT_LT((out.pose_command.position - in.pose_measured.position).norm(), 1e-3);
}

TEST(SafetyLatch, TrackingSupervisionCanBeTurnedOff) {
  ControllerConfig cfg = test::test_config();
  cfg.shared.enabled = false;
  cfg.safety.tracking_error_limit = 0.0;
  Controller controller(cfg);
  Input in;
  Output out;
  in.pose_measured.position = Vec3(0.5, 0.0, 0.3);
  controller.update(in, out);
  in.pose_measured.position = Vec3(0.8, 0.0, 0.3);  // the measured x jumps 0.3 m
  EXPECT_EQ(controller.update(in, out), Status::Ok);
}

TEST(DecisionLayer, AlgorithmOnePhasesFollowTheirEvents) {
  // Executing -> (reach) Settling -> (push) Deciding; Executing -> (persistent Opposite) passive until a
  // new target. Each phase with the mode and X_t Algorithm 1 gives it.
  ControllerConfig cfg = test::test_config();
  cfg.targets.prediction = PredictionRule::Paper;
  const Vec3 target(0.3, 0.0, 0.0);
  cfg.targets.candidates = {target};
  Controller controller(cfg, test::rule_model());
  test::Loop loop(controller);
  const auto hands_off = [](const Output&) { return Vec3::Zero(); };
  loop.run(5, hands_off);
  EXPECT_EQ(controller.decision().phase(), DecisionPhase::Deciding);
  ASSERT_TRUE(controller.select_target(0));
  EXPECT_EQ(controller.decision().phase(), DecisionPhase::Executing);
  loop.run(20000, hands_off, [](const Output& o) { return o.reached_target >= 0; });
  ASSERT_EQ(loop.output.reached_target, 0);
  EXPECT_EQ(loop.output.counters.targets_selected, 1u);
  EXPECT_EQ(loop.output.counters.targets_reached, 1u);
  EXPECT_EQ(controller.decision().phase(), DecisionPhase::Settling);
  EXPECT_EQ(loop.output.mode, Mode::Idle);
  EXPECT_EQ(loop.output.selected_target, -1);
  EXPECT_EQ(loop.output.x_target, target) << "settling holds the reached target";
  EXPECT_FALSE(controller.candidates()[0].selected);
  const Vec3 x_c = loop.output.pose_command.position;
  loop.run(1, [](const Output&) { return Vec3(0.0, 5.0, 0.0); });
  EXPECT_EQ(controller.decision().phase(), DecisionPhase::Deciding);
  EXPECT_EQ(loop.output.x_target, x_c) << "deciding: X_t = X_c";

  // Back to the start, select again and push away from the target: Opposite for decision_time.
  controller.reset(Pose{});
  loop.input.pose_measured = Pose{};
  loop.run(5, hands_off);
  ASSERT_TRUE(controller.select_target(0));
  EXPECT_TRUE(controller.candidates()[0].selected);
  loop.run(300, [](const Output&) { return Vec3(-10.0, 0.0, 0.0); },
           [](const Output& o) { return o.counters.decision_restarts > 0; });
  ASSERT_EQ(loop.output.counters.decision_restarts, 1u);
  EXPECT_EQ(controller.decision().phase(), DecisionPhase::PassiveAfterRestart);
  EXPECT_EQ(loop.output.mode, Mode::Passive);
  EXPECT_EQ(loop.output.selected_target, -1);
  EXPECT_FALSE(controller.candidates()[0].selected);
}

namespace {
// A classifier that reads Coinciding into any touch: two classes, no Accompany, and at zero force
// (angle pi/2, undefined) P(coinciding) = 1 / (1 + e^-(8 - 4 pi/2)) = 0.85.
MlpModel coinciding_at_zero_force() {
  MlpModel m;
  DenseLayer out;
  out.weights.resize(2, 3);
  out.weights << 0, 0, 0,  //
      0, -4, 0;
  out.bias.resize(2);
  out.bias << 0, 8;
  out.activation = Activation::Linear;
  m.layers.push_back(out);
  m.input_mean = Eigen::Vector3d::Zero();
  m.input_std = Eigen::Vector3d::Ones();
  m.class_names = {"opposite", "coinciding"};
  m.feature_names = {"force_norm", "angle", "distance"};
  return m;
}
}  // namespace

TEST(DecisionLayer, NoSelectionWithoutAPushForAnyDurationWithEitherRule) {
  for (const PredictionRule rule : {PredictionRule::Paper, PredictionRule::Belief}) {
    ControllerConfig cfg = test::test_config();
    cfg.targets.prediction = rule;
    const Vec3 a(1.2, 0.0, 0.0), b(-1.2, 0.0, 0.0);
    cfg.targets.candidates = {a, b};
    Controller controller(cfg, coinciding_at_zero_force());
    test::Loop loop(controller);
    // Just below the threshold after the deadband, straight at a, for 30 s: the classifier reads a
    // Coinciding and b Opposite the whole time, but a force this small carries no evidence.
    const double below = cfg.wrench.force_deadband + cfg.targets.evidence_force - 0.05;
    bool selected = false;
    double force_max = 0.0;
    loop.run(30000, [&](const Output& o) {
      selected = selected || o.selected_target >= 0;
      force_max = std::max(force_max, o.force_base.norm());
      return Vec3(below, 0.0, 0.0);
    });
    selected = selected || loop.output.selected_target >= 0;
    EXPECT_FALSE(selected) << to_string(rule);
    EXPECT_LT(force_max, cfg.targets.evidence_force) << to_string(rule);
    EXPECT_GT(force_max, 0.9 * cfg.targets.evidence_force) << to_string(rule) << ": the force reached the controller";
    EXPECT_EQ(loop.output.counters.targets_selected, 0u) << to_string(rule);
    // Hands off as well: nothing.
    loop.run(5000, [](const Output&) { return Vec3::Zero(); });
    EXPECT_EQ(loop.output.counters.targets_selected, 0u) << to_string(rule);

    // A push above the threshold selects a, once it has lasted select_push_time.
    int pushed_cycles = 0;
    loop.run(3000, [&](const Output&) {
      ++pushed_cycles;
      return Vec3(10.0, 0.0, 0.0);
    }, [](const Output& o) { return o.selected_target >= 0; });
    EXPECT_EQ(loop.output.selected_target, 0) << to_string(rule);
    EXPECT_GE(pushed_cycles * cfg.period + 1e-9, cfg.targets.select_push_time) << to_string(rule);
  }
}

TEST(DecisionLayer, ABriefPushSelectsNothing) {
  // Blips shorter than select_push_time, however strong and however often, never select.
  for (const PredictionRule rule : {PredictionRule::Paper, PredictionRule::Belief}) {
    ControllerConfig cfg = test::test_config();
    cfg.targets.prediction = rule;
    cfg.targets.candidates = {Vec3(1.2, 0.0, 0.0), Vec3(-1.2, 0.0, 0.0)};
    Controller controller(cfg, coinciding_at_zero_force());
    test::Loop loop(controller);
    const int blip = static_cast<int>(0.8 * cfg.targets.select_push_time / cfg.period);
    for (int k = 0; k < 20; ++k) {
      loop.run(blip, [](const Output&) { return Vec3(30.0, 0.0, 0.0); });
      loop.run(50, [](const Output&) { return Vec3::Zero(); });
      EXPECT_EQ(loop.output.counters.targets_selected, 0u) << to_string(rule) << ", blip " << k;
    }
  }
}

TEST(DecisionLayer, ALoneCandidateIsSelectedOnlyWhileTheOperatorHeadsForIt) {
  // With one candidate the belief is 1 whatever the evidence: the selection also needs the classifier
  // to read the operator heading for it (Coinciding), as the paper's rule does.
  for (const PredictionRule rule : {PredictionRule::Paper, PredictionRule::Belief}) {
    ControllerConfig cfg = test::test_config();
    cfg.targets.prediction = rule;
    cfg.targets.candidates = {Vec3(1.2, 0.0, 0.0)};
    Controller controller(cfg, test::rule_model());
    test::Loop loop(controller);
    // 10 N straight away from it for 3 s: the rule model reads Opposite (angle pi).
    loop.run(3000, [](const Output&) { return Vec3(-10.0, 0.0, 0.0); });
    EXPECT_DOUBLE_EQ(controller.candidates()[0].belief, 1.0) << to_string(rule);
    EXPECT_EQ(loop.output.counters.targets_selected, 0u) << to_string(rule) << ": selected against the push";
    // Let go (the next push starts a new decision where the robot is), then toward it: selected.
    loop.run(500, [](const Output&) { return Vec3::Zero(); });
    EXPECT_EQ(loop.output.counters.targets_selected, 0u) << to_string(rule);
    loop.run(1000, [](const Output&) { return Vec3(10.0, 0.0, 0.0); },
             [](const Output& o) { return o.selected_target >= 0; });
    EXPECT_EQ(loop.output.selected_target, 0) << to_string(rule);
  }
}
