// The rich inputs (kRichInputNames): the force history by hand, its independence of the sampling rate,
// the projections on the path, models that read them by name, and the controller computing them from
// the commanded motion, not the measured one.
#include "closed_loop.hpp"
#include "rule_model.hpp"

#include <sharc/config_error.hpp>
#include <sharc/features.hpp>
#include <sharc/intention.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <string>

using namespace sharc;

namespace {

// Runs a history from t = 0 to t_end at step dt on force(t) and returns it.
template <class Force>
ForceHistory run_history(double dt, double t_end, Force&& force) {
  ForceHistory h;
  const auto n = static_cast<int>(std::llround(t_end / dt));
  for (int i = 0; i <= n; ++i) advance_force_history(dt, force(i * dt), h);
  return h;
}

}  // namespace

TEST(RichInputs, ForceRateOfARampIsItsFilteredSlopeByHand) {
  // F = (20 t, -10 t, 0) N from rest at t = 0: dF_lp/dt = (F - F_lp) / T with F_lp(0) = F(0) gives
  // F - F_lp = s T (1 - exp(-t / T)), so the rate at t = 0.1 s (T = 0.05 s) is s (1 - e^-2).
  const auto ramp = [](double t) { return Vec3(20.0 * t, -10.0 * t, 0.0); };
  const double k = 1.0 - std::exp(-0.1 / kRichForceRateTime);
  for (const double dt : {0.001, 0.01}) {
    const ForceHistory h = run_history(dt, 0.1, ramp);
    EXPECT_NEAR(h.force_rate.x(), 20.0 * k, 1e-9) << dt;
    EXPECT_NEAR(h.force_rate.y(), -10.0 * k, 1e-9) << dt;
    EXPECT_NEAR(h.force_rate.z(), 0.0, 1e-12) << dt;
  }
  // A constant force has no rate, however long it lasts.
  const ForceHistory still = run_history(0.001, 0.5, [](double) { return Vec3(7.0, 1.0, -2.0); });
  EXPECT_NEAR(still.force_rate.norm(), 0.0, 1e-12);
}

TEST(RichInputs, ForceRateIsTheSameAtOneKilohertzAndAtTheRecordingsHundredHertz) {
  // Any force linear between the 100 Hz samples (a push rising, held, turned against the plan, let go)
  // gives the same history at 1 kHz at the common instants: the update is exact, not an Euler step.
  const auto force = [](double t) {
    const auto lerp = [](double a, double b, double u) { return a + (b - a) * u; };
    if (t < 0.2) return Vec3(lerp(0.0, 15.0, t / 0.2), 0.0, 0.0);
    if (t < 0.5) return Vec3(15.0, lerp(0.0, 4.0, (t - 0.2) / 0.3), 0.0);
    if (t < 0.8) return Vec3(lerp(15.0, -20.0, (t - 0.5) / 0.3), 4.0, lerp(0.0, 3.0, (t - 0.5) / 0.3));
    const double u = std::min(1.0, (t - 0.8) / 0.1);
    return Vec3(lerp(-20.0, 0.0, u), lerp(4.0, 0.0, u), lerp(3.0, 0.0, u));
  };
  for (const double t_end : {0.15, 0.45, 0.62, 0.79, 0.86, 1.2}) {
    const ForceHistory fast = run_history(0.001, t_end, force);
    const ForceHistory slow = run_history(0.01, t_end, force);
    EXPECT_NEAR((fast.force_rate - slow.force_rate).norm(), 0.0, 1e-8 * (1.0 + fast.force_rate.norm())) << t_end;
    // The push age counts whole steps: the last sample at or above the threshold is known to one step.
    EXPECT_NEAR(fast.push_age, slow.push_age, 0.01 + 1e-9) << t_end;
  }
  // A smooth force (a 2 Hz swing) is not piecewise linear: the two rates then agree to a fraction of it.
  const auto swing = [](double t) { return Vec3(10.0 * std::sin(4.0 * M_PI * t), 0.0, 0.0); };
  const ForceHistory fast = run_history(0.001, 0.9, swing), slow = run_history(0.01, 0.9, swing);
  EXPECT_LT(std::abs(fast.force_rate.x() - slow.force_rate.x()), 0.01 * 10.0 * 4.0 * M_PI);
}

TEST(RichInputs, PushAgeCountsFromTheLastPushAndIsCapped) {
  ForceHistory h;
  advance_force_history(0.01, Vec3(1.0, 0.0, 0.0), h);  // no push yet: as long ago as counted
  EXPECT_EQ(h.push_age, kRichPushAgeCap);
  advance_force_history(0.01, Vec3(0.0, kRichPushForce, 0.0), h);  // at the threshold: a push
  EXPECT_EQ(h.push_age, 0.0);
  for (int i = 0; i < 50; ++i) advance_force_history(0.01, Vec3(0.0, 0.0, 2.9), h);
  EXPECT_NEAR(h.push_age, 0.5, 1e-12);
  for (int i = 0; i < 500; ++i) advance_force_history(0.01, Vec3::Zero(), h);
  EXPECT_EQ(h.push_age, kRichPushAgeCap);
}

TEST(RichInputs, NonFiniteForceOrStepLeavesTheHistory) {
  ForceHistory h;
  for (int i = 0; i < 20; ++i) advance_force_history(0.001, Vec3(i * 0.5, 0.0, 0.0), h);
  const ForceHistory before = h;
  advance_force_history(0.001, Vec3(std::nan(""), 0.0, 0.0), h);
  advance_force_history(0.0, Vec3(1.0, 0.0, 0.0), h);
  advance_force_history(std::numeric_limits<double>::infinity(), Vec3(1.0, 0.0, 0.0), h);
  EXPECT_EQ(h.force_rate, before.force_rate);
  EXPECT_EQ(h.force_lowpass, before.force_lowpass);
  EXPECT_EQ(h.push_age, before.push_age);
}

TEST(RichInputs, AnyPositiveStepKeepsTheHistoryFinite) {
  // A finite dt > 0 passes the controller's checks, however small: the force rate must stay finite and
  // the low-pass must not jump. Over a step of 1e-300 s (or a denormal 1e-310 s) the low-pass barely
  // moves, so a 10 N step in the force reads as (10 - F_lp) / T.
  for (const double dt : {1e-300, 1e-310, 5e-324}) {
    ForceHistory h;
    for (int i = 0; i < 20; ++i) advance_force_history(0.001, Vec3(2.0, 0.0, 0.0), h);
    const Vec3 lowpass = h.force_lowpass;
    advance_force_history(dt, Vec3(12.0, 0.0, 0.0), h);
    ASSERT_TRUE(h.force_lowpass.allFinite()) << dt;
    ASSERT_TRUE(h.force_rate.allFinite()) << dt;
    EXPECT_NEAR((h.force_lowpass - lowpass).norm(), 0.0, 1e-9) << dt;
    EXPECT_NEAR(h.force_rate.x(), (12.0 - lowpass.x()) / kRichForceRateTime, 1e-6) << dt;
    advance_force_history(0.001, Vec3(12.0, 0.0, 0.0), h);
    EXPECT_TRUE(h.force_rate.allFinite()) << dt;
  }
}

TEST(RichInputs, ProjectionsOnThePathByHand) {
  const RichCycle c{Vec3(3.0, 4.0, 0.0), Vec3(-0.1, 0.0, 0.2), 0.7};
  double out[5];
  write_rich_inputs(c, Vec3(2.0, 0.0, 0.0), out);  // the length of the direction does not matter
  EXPECT_DOUBLE_EQ(out[0], 3.0);   // force_rate_along [N/s]
  EXPECT_DOUBLE_EQ(out[1], 4.0);   // force_rate_across
  EXPECT_DOUBLE_EQ(out[2], -0.1);  // velocity_along [m/s]: backwards along the plan
  EXPECT_DOUBLE_EQ(out[3], 0.2);   // velocity_across
  EXPECT_DOUBLE_EQ(out[4], 0.7);   // push_age [s]
  write_rich_inputs(c, Vec3(0.0, 0.0, -1.0), out);
  EXPECT_DOUBLE_EQ(out[0], 0.0);
  EXPECT_DOUBLE_EQ(out[1], 5.0);
  EXPECT_DOUBLE_EQ(out[2], -0.2);
  EXPECT_NEAR(out[3], 0.1, 1e-15);
  // No direction (a path of no length): nothing is along it.
  write_rich_inputs(c, Vec3::Zero(), out);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_DOUBLE_EQ(out[1], 5.0);
  EXPECT_EQ(out[2], 0.0);
  EXPECT_NEAR(out[3], std::sqrt(0.05), 1e-15);
}

TEST(RichInputs, ModelsAreTakenAndRefusedByName) {
  const IntentionEstimator rich(IntentionConfig{}, test::rich_model());
  EXPECT_EQ(rich.layout(), InputLayout::Rich);
  EXPECT_EQ(rich.num_inputs(), kNumRichInputs);
  EXPECT_TRUE(rich.uses_memory());
  EXPECT_EQ(IntentionEstimator(IntentionConfig{}, test::memory_model()).layout(), InputLayout::Memory);
  EXPECT_EQ(IntentionEstimator(IntentionConfig{}, test::rule_model()).layout(), InputLayout::Paper);
  // Another order of the rich names, or one unknown: refused, naming the three layouts.
  MlpModel m = test::rich_model();
  std::swap(m.feature_names[7], m.feature_names[8]);
  try {
    IntentionEstimator est(IntentionConfig{}, m);
    FAIL() << "a rich model with swapped inputs was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "model.feature_names");
    EXPECT_NE(std::string(e.what()).find("velocity_along, velocity_across, push_age"), std::string::npos) << e.what();
  }
  m = test::rich_model();
  m.feature_names[9] = "angle_rate";
  EXPECT_THROW(IntentionEstimator(IntentionConfig{}, m), ConfigError);
}

TEST(RichInputs, PrepareInputsWritesFeaturesMemoryAndRichInputs) {
  const IntentionEstimator est(IntentionConfig{}, test::rich_model());
  ClassificationState s;
  double in[kMaxModelInputs];
  const Features f{.force_norm = 12.0, .angle = 0.5, .distance = 0.03};
  const RichCycle c{Vec3(0.0, 6.0, 0.0), Vec3(0.0, 0.15, 0.0), 0.0};
  est.prepare_inputs(0.001, f, s, in, c, Vec3(0.0, 1.0, 0.0));
  EXPECT_EQ(in[0], 12.0);
  EXPECT_EQ(in[1], 0.5);
  EXPECT_EQ(in[2], 0.03);
  EXPECT_DOUBLE_EQ(in[3], std::cos(0.5));  // the memory starts from the first push
  EXPECT_DOUBLE_EQ(in[5], 6.0);
  EXPECT_DOUBLE_EQ(in[6], 0.0);
  EXPECT_DOUBLE_EQ(in[7], 0.15);
  EXPECT_DOUBLE_EQ(in[8], 0.0);
  EXPECT_EQ(in[9], 0.0);
  // The batch form: path i runs start -> ends[i].
  ClassificationState a, b;
  ClassificationState* states[2] = {&a, &b};
  const Features fs[2] = {f, f};
  const Vec3 start(1.0, 1.0, 1.0), ends[2] = {Vec3(1.0, 2.0, 1.0), Vec3(1.0, 0.0, 1.0)};
  double rows[2 * kNumRichInputs];
  est.prepare_inputs(0.001, 2, fs, states, rows, c, &start, ends);
  EXPECT_DOUBLE_EQ(rows[7], 0.15);
  EXPECT_DOUBLE_EQ(rows[kNumRichInputs + 7], -0.15);
  EXPECT_DOUBLE_EQ(rows[kNumRichInputs + 5], -6.0);
}

TEST(RichInputs, ControllerReadsTheCommandedMotionNotTheMeasuredOne) {
  // Two controllers with a rich model and the same hand force; one arm follows the command at once,
  // the other 0.28 s late (a real arm's lag). The rich inputs come from the command, so everything the
  // classifier decides is the same, to the bit.
  ControllerConfig cfg = test::test_config();
  cfg.targets.candidates = {Vec3(0.5, 0.0, 0.0), Vec3(0.0, 0.5, 0.0), Vec3(-0.4, -0.3, 0.0)};
  Controller prompt(cfg, test::rich_model()), lagging(cfg, test::rich_model());
  Input in_p, in_l;
  Output out_p, out_l;
  std::deque<Pose> delay;
  int disagreements = 0, classified = 0;
  for (int i = 0; i < 4000; ++i) {
    const double t = i * 0.001;
    const Vec3 push = t < 1.5 ? Vec3(12.0, 2.0 * std::sin(3.0 * t), 0.0) : t < 2.5 ? Vec3(-15.0, 0.0, 0.0) : Vec3(0.0, 8.0, 0.0);
    in_p.wrench_sensor.force = in_l.wrench_sensor.force = push;
    prompt.update(in_p, out_p);
    lagging.update(in_l, out_l);
    in_p.pose_measured = out_p.pose_command;
    delay.push_back(out_l.pose_command);
    if (delay.size() > 280) {
      in_l.pose_measured = delay.front();
      delay.pop_front();
    }
    ASSERT_EQ(out_p.status, Status::Ok) << i;
    ASSERT_EQ(out_l.status, Status::Ok) << i;
    disagreements += out_p.posteriors[0] != out_l.posteriors[0] || out_p.mode != out_l.mode ? 1 : 0;
    classified += out_p.behaviour != Behaviour::None ? 1 : 0;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(classified, 3000);
  EXPECT_EQ(out_p.pose_command.position, out_l.pose_command.position);
  EXPECT_GT(out_p.counters.targets_selected, 0u);
}

TEST(RichInputs, ControllerFeedsItsCommandedVelocityAlongTheExecutedPath) {
  // The model's class is the sign of velocity_along: pushed toward the selected target the robot's
  // commanded velocity runs along the path (coinciding); pulled back hard it runs backwards (opposite).
  ControllerConfig cfg = test::test_config();
  cfg.targets.candidates = {Vec3(1.0, 0.0, 0.0)};
  cfg.targets.predict = false;
  cfg.shared.restart_on_opposite = false;
  Controller c(cfg, test::rich_model());
  test::Loop loop(c);
  c.select_target(0);
  loop.run(500, [](const Output&) { return Vec3(10.0, 0.0, 0.0); });
  EXPECT_GT(loop.output.twist_command.linear.x(), 0.0);
  EXPECT_EQ(loop.output.behaviour, Behaviour::Coinciding);
  loop.run(1500, [](const Output&) { return Vec3(-40.0, 0.0, 0.0); });
  EXPECT_LT(loop.output.twist_command.linear.x(), 0.0);
  EXPECT_EQ(loop.output.behaviour, Behaviour::Opposite);
}
