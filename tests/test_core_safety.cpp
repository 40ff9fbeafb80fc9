// Safety behaviour of the controller: non-finite input, stale sensor data, overload, the
// start-up check, the speed/acceleration/workspace envelope, saturation without chatter, and a
// randomised property test over a million cycles. Every check is on what leaves update(): that is
// what a robot would execute.
#include "envelope_monitor.hpp"
#include "rule_model.hpp"

#include <sharc/controller.hpp>

#include <sharc/random.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

using namespace sharc;
using sharc::test::kRelTol;
using sharc::test::Monitor;
using sharc::test::output_finite;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// Defaults of the library except: no taring, no low-pass, no deadband and no candidates unless a test
// asks for them, so step counts can be worked out by hand, and a workspace box around kStart_m (x, y
// within +-0.85 m, z in [0.10, 1.20] m). The rest of the safety section keeps its defaults (0.25 m/s,
// 3 m/s^2, 140 N, 0.1 s stale timeout, release below 2 N for 0.2 s).
ControllerConfig base_config() {
  ControllerConfig c;
  c.wrench.tare_samples = 0;
  c.wrench.lowpass_cutoff = 0.0;
  c.wrench.force_deadband = 0.0;
  c.wrench.torque_deadband = 0.0;
  c.targets.candidates.clear();
  c.safety.workspace_min = Vec3(-0.85, -0.85, 0.10);
  c.safety.workspace_max = Vec3(0.85, 0.85, 1.20);
  c.shared.enabled = false;  // pure admittance: free-motion speed = F / D
  return c;
}

const Vec3 kStart_m{0.0, 0.0, 0.5};

// An ideal robot holding the handle: the measured pose is the last command; the test supplies the
// sensor reading.
struct Rig {
  ControllerConfig config;
  Controller controller;
  Input input{};
  Output output{};
  Monitor monitor;
  long steps = 0;

  explicit Rig(const ControllerConfig& c, std::optional<MlpModel> model = std::nullopt,
               const Vec3& start = kStart_m)
      : config(c), controller(c, std::move(model)), monitor(c) {
    input.pose_measured.position = start;
    input.dt = c.period;
  }
  Status step() {
    const Status s = controller.update(input, output);
    monitor.check(input, output, steps++);
    if (output_finite(output) && s != Status::InvalidInput) input.pose_measured = output.pose_command;
    return s;
  }
  Status step(const Vec3& force_sensor_N) {
    input.wrench_sensor.force = force_sensor_N;
    return step();
  }
  // Runs with zero force until the start-up check has released the controller.
  void settle() {
    for (int i = 0; i < 10000 && step(Vec3::Zero()) != Status::Ok; ++i) {
    }
    ASSERT_EQ(output.status, Status::Ok);
  }
  // Pushes with `force` for `seconds`.
  void push(const Vec3& force_N, double seconds) {
    const int n = static_cast<int>(std::lround(seconds / config.period));
    for (int i = 0; i < n; ++i) step(force_N);
  }
  // One cycle checked against the limits the controller has in force (a live change lowers them
  // gradually); returns the acceleration limit in force.
  double step_with_live_limits(const Vec3& force_sensor_N) {
    input.wrench_sensor.force = force_sensor_N;
    controller.update(input, output);
    const LiveParameters in_force = controller.live();
    monitor.set_limits_in_force(in_force.max_velocity, in_force.max_acceleration);
    monitor.check(input, output, steps++);
    input.pose_measured = output.pose_command;
    return in_force.max_acceleration;
  }
  [[nodiscard]] const Vec3& v() const { return output.twist_command.linear; }
  [[nodiscard]] const Vec3& p() const { return output.pose_command.position; }
};

void expect_no_violations(const Monitor& m) {
  EXPECT_EQ(m.counts().total(), 0) << m.first();
}

// Sign changes of one acceleration component, ignoring values below `threshold` (rounding noise).
int sign_changes(const std::vector<double>& a, double threshold) {
  int changes = 0, last = 0;
  for (double x : a) {
    const int s = x > threshold ? 1 : (x < -threshold ? -1 : 0);
    if (s != 0 && last != 0 && s != last) ++changes;
    if (s != 0) last = s;
  }
  return changes;
}

// ---------------------------------------------------------------------------------------------------
// Never NaN: every kind of non-finite or out-of-range input is rejected, counted and held.

struct BadInput {
  const char* name;
  std::function<void(Input&)> corrupt;
};

// Printed by name, so that test names are readable and the same in every build.
void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name; }

class CoreSafetyInvalidInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CoreSafetyInvalidInput, RejectsCountsAndDeceleratesMonotonicallyToRest) {
  Rig rig(base_config(), test::rule_model());
  rig.settle();
  rig.push(Vec3(50.0, 0.0, 0.0), 0.5);  // free motion at F / D ~ 0.196 m/s along +x
  const double v0_mps = rig.v().x();
  ASSERT_GT(v0_mps, 0.15);
  const auto invalid_before = rig.output.counters.invalid_inputs;

  double v_prev = v0_mps;
  Input probe = rig.input;
  GetParam().corrupt(probe);
  // A hold brakes at the limit over the time that elapsed (capped at max_dt), or over the nominal
  // period when dt is not a time.
  const double dt_hold = std::isfinite(probe.dt) && probe.dt > 0.0
                             ? std::min(probe.dt, rig.config.safety.max_dt)
                             : rig.config.period;
  const double dv_max = rig.config.safety.max_acceleration * dt_hold;
  const int cycles_to_rest = static_cast<int>(std::ceil(v0_mps / dv_max));
  for (int i = 0; i < cycles_to_rest + 100; ++i) {
    Input bad = rig.input;
    bad.wrench_sensor.force = Vec3(50.0, 0.0, 0.0);  // still pushing: must be ignored
    GetParam().corrupt(bad);
    const Status s = rig.controller.update(bad, rig.output);
    rig.monitor.check(bad, rig.output, rig.steps++);
    ASSERT_EQ(s, Status::InvalidInput) << "cycle " << i;
    EXPECT_EQ(rig.output.mode, Mode::Hold);
    EXPECT_EQ(rig.output.counters.invalid_inputs, invalid_before + static_cast<std::uint64_t>(i) + 1);
    ASSERT_TRUE(output_finite(rig.output)) << "cycle " << i;
    // Monotonic deceleration along the original direction, never faster than the limit.
    const double v = rig.v().x();
    EXPECT_LE(v, v_prev) << "cycle " << i;
    EXPECT_GE(v, 0.0) << "cycle " << i;
    EXPECT_LE(v_prev - v, dv_max * (1 + kRelTol)) << "cycle " << i;
    EXPECT_EQ(rig.v().y(), 0.0);
    EXPECT_EQ(rig.v().z(), 0.0);
    v_prev = v;
  }
  EXPECT_EQ(rig.v().norm(), 0.0) << "at rest after " << cycles_to_rest << " cycles";
  expect_no_violations(rig.monitor);

  // Valid input again: the controller resumes (no latch on invalid input) and moves within limits.
  rig.push(Vec3(50.0, 0.0, 0.0), 0.2);
  EXPECT_EQ(rig.output.status, Status::Ok);
  EXPECT_GT(rig.v().x(), 0.1);
  expect_no_violations(rig.monitor);
}

const BadInput kBadInputs[] = {
    {"ForceNaN", [](Input& in) { in.wrench_sensor.force.y() = kNaN; }},
    {"ForcePlusInf", [](Input& in) { in.wrench_sensor.force.x() = kInf; }},
    {"ForceMinusInf", [](Input& in) { in.wrench_sensor.force.z() = -kInf; }},
    {"TorqueNaN", [](Input& in) { in.wrench_sensor.torque.x() = kNaN; }},
    {"TorqueInf", [](Input& in) { in.wrench_sensor.torque.z() = kInf; }},
    {"PositionNaN", [](Input& in) { in.pose_measured.position.x() = kNaN; }},
    {"PositionInf", [](Input& in) { in.pose_measured.position.z() = -kInf; }},
    {"OrientationNaN", [](Input& in) { in.pose_measured.orientation.w() = kNaN; }},
    {"OrientationZero", [](Input& in) { in.pose_measured.orientation.coeffs().setZero(); }},
    {"OrientationFarFromUnit", [](Input& in) { in.pose_measured.orientation.coeffs() *= 2.0; }},
    {"DtNaN", [](Input& in) { in.dt = kNaN; }},
    {"DtInf", [](Input& in) { in.dt = kInf; }},
    {"DtZero", [](Input& in) { in.dt = 0.0; }},
    {"DtNegative", [](Input& in) { in.dt = -0.001; }},
    {"DtAboveMaxDt", [](Input& in) { in.dt = 0.1000001; }},
    {"SampleAgeNaN", [](Input& in) { in.sample_age = kNaN; }},
    {"SampleAgeInf", [](Input& in) { in.sample_age = kInf; }},
    {"SampleAgeNegative", [](Input& in) { in.sample_age = -1e-6; }},
    {"EverythingNaN",
     [](Input& in) {
       in.dt = kNaN;
       in.sample_age = kNaN;
       in.wrench_sensor.force.setConstant(kNaN);
       in.wrench_sensor.torque.setConstant(kNaN);
       in.pose_measured.position.setConstant(kNaN);
       in.pose_measured.orientation.coeffs().setConstant(kNaN);
     }},
};

INSTANTIATE_TEST_SUITE_P(AllFields, CoreSafetyInvalidInput, ::testing::ValuesIn(kBadInputs),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(CoreSafetyNonFinite, InvalidInputBeforeTheFirstValidOneDoesNotInitialise) {
  Rig rig(base_config());
  Input bad = rig.input;
  bad.pose_measured.position.x() = kNaN;
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(rig.controller.update(bad, rig.output), Status::InvalidInput);
    EXPECT_TRUE(output_finite(rig.output));
    EXPECT_EQ(rig.output.twist_command.linear.norm(), 0.0);
  }
  EXPECT_EQ(rig.output.counters.invalid_inputs, 10u);
  // The first valid input initialises the command at the measured pose, not at the origin.
  rig.step(Vec3::Zero());
  EXPECT_TRUE(rig.p().isApprox(kStart_m)) << rig.p().transpose();
}

TEST(CoreSafetyNonFinite, NonFiniteBurstsWhileMovingNeverReachTheOutput) {
  // Alternating bursts of garbage and valid pushes: the envelope holds across every transition.
  Rig rig(base_config(), test::rule_model());
  rig.settle();
  Rng rng(7);
  for (int burst = 0; burst < 200; ++burst) {
    rig.push(Vec3(80.0 * std::cos(burst), 60.0 * std::sin(burst), 20.0), 0.05);
    const int len = 1 + static_cast<int>(rng.next() % 30);
    for (int i = 0; i < len; ++i) {
      rig.input.wrench_sensor.force = Vec3(kNaN, 1.0, kInf);
      rig.step();
    }
  }
  expect_no_violations(rig.monitor);
  EXPECT_GT(rig.output.counters.invalid_inputs, 200u);
  EXPECT_EQ(rig.output.counters.nonfinite_recoveries, 0u);
}

// Finite but absurd magnitudes are not "invalid input", yet nothing they cause may break the envelope.
TEST(CoreSafetyNonFinite, HugeFiniteTorqueWithRotationEnabledKeepsTheEnvelope) {
  ControllerConfig c = base_config();
  c.admittance.rotation_enabled = {true, true, true};
  Rig rig(c);
  rig.settle();
  rig.push(Vec3(50.0, 0.0, 0.0), 0.5);
  ASSERT_GT(rig.v().norm(), 0.15);
  // |tau|^2 overflows: the torque deadband then computes inf / inf.
  rig.input.wrench_sensor.torque = Vec3(1e200, 0.0, 0.0);
  for (int i = 0; i < 10; ++i) rig.step(Vec3(50.0, 0.0, 0.0));
  // (docs/SAFETY.md) |tau|^2 may overflow; the rotational admittance must not go NaN, or the
  // NonFiniteRecovered path would zero the linear velocity in one cycle (196 m/s^2).
  EXPECT_EQ(rig.monitor.counts().total(), 0) << "huge finite torque -> " << rig.monitor.first();
}

TEST(CoreSafetyNonFinite, AbsurdCandidatePositionIsRefusedOrKeepsTheEnvelope) {
  Rig rig(base_config());
  rig.controller.set_shared_enabled(true);
  rig.settle();
  rig.push(Vec3(50.0, 0.0, 0.0), 0.5);
  const Vec3 absurd[] = {Vec3(1.7e308, 1.7e308, 0.0)};
  if (rig.controller.set_candidates(absurd)) {
    ASSERT_TRUE(rig.controller.select_target(0));
    for (int i = 0; i < 10; ++i) rig.step(Vec3(50.0, 0.0, 0.0));
    // e_p may overflow to inf in the motion generator; clamp_norm must not compute inf * 0 = NaN, or
    // the NonFiniteRecovered path would zero the velocity in one cycle.
    EXPECT_EQ(rig.monitor.counts().total(), 0) << "absurd candidate -> " << rig.monitor.first();
    return;
  }
  rig.push(Vec3(50.0, 0.0, 0.0), 0.1);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyNonFinite, ModelWithExtremeFiniteParametersNeverEmitsNonFinitePosteriors) {
  // MlpModel::validate() accepts any finite weights and any positive input_std; a model file can carry
  // weights of 1e300 and a standard deviation of 1e-10. The logits then overflow to +-inf.
  MlpModel m = test::rule_model();
  m.layers[0].weights(0, 0) = 1e300;
  m.layers[0].weights(1, 0) = -1e300;
  m.input_std = Eigen::Vector3d::Constant(1e-10);
  ControllerConfig c = base_config();
  c.shared.enabled = true;
  Rig rig(c, m);
  rig.settle();
  const Vec3 targets[] = {Vec3(0.3, 0.0, 0.5), Vec3(-0.3, 0.0, 0.5)};
  ASSERT_TRUE(rig.controller.set_candidates(targets));
  rig.push(Vec3(10.0, 0.0, 0.0), 0.1);
  // With both infinite, exp(logit - max_logit) in the softmax would be exp(inf - inf) = NaN, and the
  // posterior low-pass would keep the NaN.
  EXPECT_TRUE(output_finite(rig.output)) << "posteriors " << rig.output.posteriors[0] << ", "
                                         << rig.output.posteriors[1];
  EXPECT_EQ(rig.monitor.counts().nonfinite, 0) << rig.monitor.first();
}

// ---------------------------------------------------------------------------------------------------
// Stale sensor data.

TEST(CoreSafetyStale, PastTheTimeoutHoldsAndCountsOneEvent) {
  Rig rig(base_config());
  rig.settle();
  rig.push(Vec3(50.0, 0.0, 0.0), 0.5);
  ASSERT_GT(rig.v().x(), 0.15);
  rig.input.sample_age = rig.config.safety.stale_timeout + 1e-6;
  double v_prev = rig.v().x();
  for (int i = 0; i < 500; ++i) {
    ASSERT_EQ(rig.step(Vec3(50.0, 0.0, 0.0)), Status::StaleSensor) << "cycle " << i;
    EXPECT_EQ(rig.output.mode, Mode::Hold);
    EXPECT_LE(rig.v().x(), v_prev);
    v_prev = rig.v().x();
  }
  EXPECT_EQ(rig.v().norm(), 0.0);
  EXPECT_EQ(rig.output.counters.stale_events, 1u);  // one transition, however long it lasts
  EXPECT_EQ(rig.output.force_base.norm(), 0.0);      // the operator force is ignored while holding
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyStale, ExactlyAtTheTimeoutIsStillFresh) {
  Rig rig(base_config());
  rig.settle();
  rig.input.sample_age = rig.config.safety.stale_timeout;
  EXPECT_EQ(rig.step(Vec3(10.0, 0.0, 0.0)), Status::Ok);
  rig.input.sample_age = std::nextafter(rig.config.safety.stale_timeout, 1.0);
  EXPECT_EQ(rig.step(Vec3(10.0, 0.0, 0.0)), Status::StaleSensor);
}

TEST(CoreSafetyStale, ResumesOnlyAfterFreshDataAndLowForceForTheReleaseTime) {
  Rig rig(base_config());
  rig.settle();
  rig.input.sample_age = 0.5;
  rig.push(Vec3::Zero(), 0.1);
  ASSERT_EQ(rig.output.status, Status::StaleSensor);
  const Vec3 p_hold = rig.p();

  // Fresh data, but the operator still pushes above release_force: stays latched, does not move.
  rig.input.sample_age = 0.0;
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(rig.step(Vec3(0.0, 30.0, 0.0)), Status::StaleSensor) << i;
  EXPECT_EQ(rig.p(), p_hold);

  // Force just above release_force never releases either.
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(rig.step(Vec3(0.0, 2.01, 0.0)), Status::StaleSensor) << i;

  // Below release_force: released after release_time (0.2 s = 200 cycles), not earlier.
  const int release_cycles =
      static_cast<int>(std::lround(rig.config.safety.release_time / rig.config.period));
  for (int i = 0; i < release_cycles - 1; ++i)
    ASSERT_EQ(rig.step(Vec3(0.0, 1.0, 0.0)), Status::StaleSensor) << "released early, cycle " << i;
  EXPECT_EQ(rig.step(Vec3(0.0, 1.0, 0.0)), Status::Ok);
  EXPECT_LT((rig.p() - p_hold).norm(), 1e-6);  // released from rest: only the 1 N push acts, no jump
  rig.push(Vec3(0.0, 40.0, 0.0), 0.2);
  EXPECT_EQ(rig.output.status, Status::Ok);
  EXPECT_GT(rig.v().y(), 0.1);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyStale, AStaleSampleDuringReleaseRestartsTheReleaseTimer) {
  Rig rig(base_config());
  rig.settle();
  rig.input.sample_age = 0.5;
  rig.step(Vec3::Zero());
  rig.input.sample_age = 0.0;
  rig.push(Vec3::Zero(), 0.15);  // 150 of the 200 release cycles
  rig.input.sample_age = 0.5;
  EXPECT_EQ(rig.step(Vec3::Zero()), Status::StaleSensor);
  EXPECT_EQ(rig.output.counters.stale_events, 1u);  // never left StaleSensor: still one event
  rig.input.sample_age = 0.0;
  rig.push(Vec3::Zero(), 0.15);  // not enough on its own
  EXPECT_EQ(rig.output.status, Status::StaleSensor);
  rig.push(Vec3::Zero(), 0.05);
  EXPECT_EQ(rig.output.status, Status::Ok);
}

// ---------------------------------------------------------------------------------------------------
// Overload and the start-up check.

TEST(CoreSafetyOverload, ForceAboveTheLimitStopsAndIsCounted) {
  Rig rig(base_config());
  rig.settle();
  // Ramp the force through the limit: the stop comes at the first cycle above 140 N.
  double force_N = 100.0;
  while (rig.step(Vec3(force_N, 0.0, 0.0)) == Status::Ok) force_N += 0.5;
  EXPECT_EQ(rig.output.status, Status::ProtectiveStop);
  EXPECT_GT(force_N, rig.config.safety.force_limit);
  EXPECT_LE(force_N, rig.config.safety.force_limit + 0.5);
  EXPECT_EQ(rig.output.counters.protective_stops, 1u);

  // Held however hard the operator keeps pushing, and while the force falls but stays above release.
  for (double f : {1000.0, 150.0, 50.0, 3.0}) {
    for (int i = 0; i < 300; ++i) ASSERT_EQ(rig.step(Vec3(f, 0.0, 0.0)), Status::ProtectiveStop) << f;
  }
  EXPECT_EQ(rig.v().norm(), 0.0);
  EXPECT_EQ(rig.output.counters.protective_stops, 1u);
  // Released after release_time below release_force.
  rig.push(Vec3::Zero(), rig.config.safety.release_time);
  EXPECT_EQ(rig.output.status, Status::Ok);
  // A second overload is a second event.
  rig.step(Vec3(0.0, 0.0, -150.0));
  EXPECT_EQ(rig.output.status, Status::ProtectiveStop);
  EXPECT_EQ(rig.output.counters.protective_stops, 2u);
  expect_no_violations(rig.monitor);
}

// During a hold the force the controller acts on is zero, but the force the operator still
// applies is reported, with the latch and the release progress, so a hold that does not end says why.
TEST(CoreSafetyOverload, HoldsReportTheMeasuredForceTheLatchAndTheReleaseProgress) {
  Rig rig(base_config());
  rig.settle();
  EXPECT_EQ(rig.output.latch, Latch::None);
  ASSERT_EQ(rig.step(Vec3(200.0, 0.0, 0.0)), Status::ProtectiveStop);
  for (int i = 0; i < 50; ++i) ASSERT_EQ(rig.step(Vec3(0.0, 10.0, 0.0)), Status::ProtectiveStop);
  EXPECT_EQ(rig.output.force_base.norm(), 0.0);                     // not obeyed ...
  EXPECT_TRUE(rig.output.force_measured_base.isApprox(Vec3(0.0, 10.0, 0.0)));  // ... but shown
  EXPECT_EQ(rig.output.latch, Latch::ProtectiveStop);
  EXPECT_EQ(rig.output.release_elapsed, 0.0);  // 10 N > release_force: the timer has not started
  // Letting go starts the release timer, one period per cycle.
  for (int i = 0; i < 10; ++i) rig.step(Vec3::Zero());
  EXPECT_NEAR(rig.output.release_elapsed, 10 * rig.config.period, 1e-12);
  EXPECT_EQ(rig.output.force_measured_base.norm(), 0.0);

  // Stale samples: the last measured force stays on show, the latch says stale.
  rig.push(Vec3::Zero(), rig.config.safety.release_time);
  ASSERT_EQ(rig.output.status, Status::Ok);
  rig.step(Vec3(0.0, 0.0, 7.0));
  rig.input.sample_age = 1.0;
  ASSERT_EQ(rig.step(Vec3(0.0, 0.0, 99.0)), Status::StaleSensor);  // a stale reading is not taken
  EXPECT_TRUE(rig.output.force_measured_base.isApprox(Vec3(0.0, 0.0, 7.0)));
  EXPECT_EQ(rig.output.latch, Latch::StaleSensor);
  // Fresh again but still pushing: the latch holds and the force is shown.
  rig.input.sample_age = 0.0;
  for (int i = 0; i < 30; ++i) ASSERT_EQ(rig.step(Vec3(0.0, 0.0, 5.0)), Status::StaleSensor);
  EXPECT_TRUE(rig.output.force_measured_base.isApprox(Vec3(0.0, 0.0, 5.0)));
  EXPECT_EQ(rig.output.force_base.norm(), 0.0);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyOverload, ForceExactlyAtTheLimitDoesNotStop) {
  Rig rig(base_config());
  rig.settle();
  EXPECT_EQ(rig.step(Vec3(rig.config.safety.force_limit, 0.0, 0.0)), Status::Ok);
  EXPECT_EQ(rig.output.counters.protective_stops, 0u);
}

TEST(CoreSafetyOverload, NearlyUnitMeasuredOrientationDoesNotWeakenTheForceLimit) {
  // update() accepts an orientation whose norm is within 0.1 of 1. Such a quaternion must not change
  // the magnitude of the force compared with the limit.
  Rig rig(base_config());
  const Quat q(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ()));
  rig.input.pose_measured.orientation = q;
  rig.input.pose_measured.orientation.coeffs() *= 0.92;
  for (int i = 0; i < 1000 && rig.controller.update(rig.input, rig.output) != Status::Ok; ++i) {
  }
  ASSERT_EQ(rig.output.status, Status::Ok);
  const Status s = rig.controller.update(
      [&] {
        Input in = rig.input;
        in.wrench_sensor.force = Vec3(160.0, 0.0, 0.0);  // 160 N > 140 N
        return in;
      }(),
      rig.output);
  // The orientation reaches WrenchPreprocessor::update() normalised: toRotationMatrix() of a
  // non-unit quaternion is not a rotation (160 N would read as 138 N).
  EXPECT_EQ(s, Status::ProtectiveStop) << "160 N read as " << rig.output.force_base.norm()
                                       << " N through a quaternion of norm 0.92 (status " << to_string(s) << ")";
}

TEST(CoreSafetyStartup, RefusesToActivateWhileAResidualForceRemainsAfterTaring) {
  ControllerConfig c = base_config();
  c.wrench.tare_samples = 100;
  Rig rig(c);
  const Vec3 bias_N(4.0, -3.0, 7.0);  // sensor offset: removed by taring
  // The cycle that takes the last of the 100 samples already reports the start-up check.
  for (int i = 0; i < 99; ++i) ASSERT_EQ(rig.step(bias_N), Status::Taring) << i;
  EXPECT_EQ(rig.step(bias_N), Status::AwaitingRelease);
  EXPECT_EQ(rig.v().norm(), 0.0);

  // The operator already leans on the handle once taring is over: 10 N remain after the bias.
  const Vec3 leaning_N = bias_N + Vec3(0.0, 10.0, 0.0);
  for (int i = 0; i < 2000; ++i) ASSERT_EQ(rig.step(leaning_N), Status::AwaitingRelease) << i;
  EXPECT_EQ(rig.v().norm(), 0.0);
  EXPECT_TRUE(rig.p().isApprox(kStart_m));

  // Let go: the bias alone remains, the controller activates after release_time (200 cycles).
  for (int i = 0; i < 199; ++i) ASSERT_EQ(rig.step(bias_N), Status::AwaitingRelease) << i;
  EXPECT_EQ(rig.step(bias_N), Status::Ok);
  rig.push(bias_N + Vec3(0.0, 40.0, 0.0), 0.3);
  EXPECT_GT(rig.v().y(), 0.1);  // the bias is compensated: moves by the operator's 40 N only
  EXPECT_NEAR(rig.output.force_base.y(), 40.0, 1e-9);
  EXPECT_EQ(rig.output.counters.protective_stops, 0u);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyStartup, WithoutTaringAResidualForceAlsoBlocksActivation) {
  Rig rig(base_config());
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(rig.step(Vec3(0.0, 0.0, -5.0)), Status::AwaitingRelease) << i;
  EXPECT_EQ(rig.v().norm(), 0.0);
}

TEST(CoreSafetyStartup, RequestTareHoldsUntilTheNewBiasIsKnownThenChecksTheRelease) {
  ControllerConfig c = base_config();
  c.wrench.tare_samples = 100;
  Rig rig(c);
  rig.settle();
  rig.push(Vec3(40.0, 0.0, 0.0), 0.3);  // ~0.157 m/s
  rig.step(Vec3::Zero());               // the hand lets go; the robot is still moving
  ASSERT_GT(rig.v().norm(), 0.1);
  const Vec3 drift_N(1.5, 0.0, 0.0);    // what the sensor now reads with nobody touching it
  ASSERT_TRUE(rig.controller.request_tare());
  double v_prev = rig.v().norm();
  for (int i = 0; i < 99; ++i) {
    ASSERT_EQ(rig.step(drift_N), Status::Taring) << i;
    EXPECT_LE(rig.v().norm(), v_prev);  // decelerating within the limit (the monitor checks it)
    v_prev = rig.v().norm();
    EXPECT_EQ(rig.output.force_measured_base.norm(), 0.0);  // no bias known meanwhile
  }
  EXPECT_EQ(rig.v().norm(), 0.0);  // decelerated to rest while taring
  // The end of a tare is the start-up check again, not `ok` at once.
  ASSERT_EQ(rig.step(drift_N), Status::AwaitingRelease);
  EXPECT_EQ(rig.output.latch, Latch::AwaitingRelease);
  for (int i = 0; i < 198; ++i) ASSERT_EQ(rig.step(drift_N), Status::AwaitingRelease) << i;
  EXPECT_EQ(rig.step(drift_N), Status::Ok);  // 200 cycles = release_time at 0 N after the new bias
  EXPECT_NEAR(rig.output.force_measured_base.norm(), 0.0, 1e-12);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyStartup, TareIsRefusedWhileTheOperatorPushes) {
  ControllerConfig c = base_config();
  c.wrench.tare_samples = 100;
  Rig rig(c);
  rig.settle();
  rig.push(Vec3(0.0, 10.0, 0.0), 0.3);
  // A tare under 10 N is refused: it would make the push the zero, and letting go would read -10 N
  // and drift the robot at 10 / 255 m/s with status ok.
  EXPECT_FALSE(rig.controller.request_tare());
  EXPECT_EQ(rig.step(Vec3(0.0, 10.0, 0.0)), Status::Ok);  // nothing changed: no tare, no hold
  // Let go: the robot comes to rest, nothing drifts, and now the tare is accepted.
  rig.push(Vec3::Zero(), 1.0);
  EXPECT_LT(rig.v().norm(), 1e-6);
  EXPECT_TRUE(rig.controller.request_tare());
  EXPECT_EQ(rig.step(Vec3::Zero()), Status::Taring);
}

TEST(CoreSafetyStartup, APushStartedDuringATareHoldsInsteadOfDrifting) {
  ControllerConfig c = base_config();
  c.wrench.tare_samples = 100;
  Rig rig(c);
  rig.settle();
  ASSERT_TRUE(rig.controller.request_tare());
  // The hand grabs in the middle of the tare window and lets go after it: half the window read 10 N,
  // so the new zero is 5 N off. The release check then sees -5 N and keeps holding: no drift.
  for (int i = 0; i < 100; ++i) rig.step(i < 50 ? Vec3::Zero() : Vec3(0.0, 10.0, 0.0));
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(rig.step(Vec3::Zero()), Status::AwaitingRelease) << i;
  EXPECT_EQ(rig.v().norm(), 0.0);
  EXPECT_NEAR(rig.output.force_measured_base.y(), -5.0, 1e-9);  // and the status shows why
  // Another tare with the hands off repairs it.
  EXPECT_FALSE(rig.controller.request_tare());  // -5 N is above release_force too: refused ...
  // ... so the zero is wrong until the operator pushes back to it; a restart tares afresh instead.
  rig.controller.reset(rig.output.pose_command);
  rig.monitor.counters_reset();
  for (int i = 0; i < 100; ++i) rig.step(Vec3::Zero());
  rig.settle();
  EXPECT_NEAR(rig.output.force_measured_base.norm(), 0.0, 1e-12);
  expect_no_violations(rig.monitor);
}

// ---------------------------------------------------------------------------------------------------
// Limits hold and saturation does not chatter.

struct Trace {
  std::vector<double> ax, ay, az;
  void add(const Output& o) {
    ax.push_back(o.acceleration_command.x());
    ay.push_back(o.acceleration_command.y());
    az.push_back(o.acceleration_command.z());
  }
};

// Threshold for counting a sign change: far below any real manoeuvre (3 m/s^2), far above rounding.
constexpr double kChatter_mps2 = 1e-6;

TEST(CoreSafetyLimits, PushingHardAgainstTheSpeedLimitIsSmooth) {
  ControllerConfig c = base_config();
  c.wrench.lowpass_cutoff = 15.0;
  Rig rig(c, std::nullopt, Vec3(-0.8, 0.0, 0.5));
  rig.settle();
  Trace trace;
  for (int i = 0; i < 5000; ++i) {  // 5 s at 120 N: F / D = 0.47 m/s asked, 0.25 m/s allowed
    rig.step(Vec3(120.0, 20.0, 0.0));
    trace.add(rig.output);
    if (rig.p().x() > 0.4) break;  // stay clear of the wall: this test is about the speed limit
  }
  EXPECT_NEAR(rig.v().norm(), c.safety.max_velocity, 1e-12);
  EXPECT_GT(rig.output.counters.saturated_cycles, 1000u);
  EXPECT_LE(sign_changes(trace.ax, kChatter_mps2), 1);
  EXPECT_LE(sign_changes(trace.ay, kChatter_mps2), 1);
  // Saturated: the command is constant, not dithering around the limit.
  EXPECT_LT(rig.output.acceleration_command.norm(), kChatter_mps2);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyLimits, PushingIntoAWorkspaceWallStopsAtItWithoutChatter) {
  ControllerConfig c = base_config();
  c.wrench.lowpass_cutoff = 15.0;
  Rig rig(c, std::nullopt, Vec3(0.6, 0.0, 0.5));
  rig.settle();
  Trace trace;
  for (int i = 0; i < 5000; ++i) {  // 5 s pushing 120 N into the x_max wall at 0.85 m
    rig.step(Vec3(120.0, 0.0, 0.0));
    trace.add(rig.output);
  }
  EXPECT_LE(rig.p().x(), c.safety.workspace_max.x());
  EXPECT_GT(rig.p().x(), c.safety.workspace_max.x() - 1e-3);  // it does get there
  EXPECT_EQ(rig.v().norm(), 0.0);
  // Accelerate, brake, rest: at most one sign change, none once at the wall.
  EXPECT_LE(sign_changes(trace.ax, kChatter_mps2), 1);
  const std::vector<double> last_second(trace.ax.end() - 1000, trace.ax.end());
  for (double a : last_second) EXPECT_EQ(a, 0.0);
  // Braking at the wall never exceeds the acceleration limit (fixed period here).
  EXPECT_LE(rig.monitor.max_accel(), c.safety.max_acceleration * (1 + kRelTol));
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyLimits, PushingDiagonallyIntoACornerIsSmooth) {
  Rig rig(base_config(), std::nullopt, Vec3(0.6, -0.6, 0.3));
  rig.settle();
  Trace trace;
  for (int i = 0; i < 6000; ++i) {
    rig.step(Vec3(90.0, -70.0, -50.0));
    trace.add(rig.output);
  }
  const SafetyConfig& s = rig.config.safety;
  EXPECT_NEAR(rig.p().x(), s.workspace_max.x(), 1e-3);
  EXPECT_NEAR(rig.p().y(), s.workspace_min.y(), 1e-3);
  EXPECT_NEAR(rig.p().z(), s.workspace_min.z(), 1e-3);
  EXPECT_EQ(rig.v().norm(), 0.0);
  // Each axis: accelerate, perhaps re-accelerate when another axis stops, brake. Bounded, no dither.
  EXPECT_LE(sign_changes(trace.ax, kChatter_mps2), 3);
  EXPECT_LE(sign_changes(trace.ay, kChatter_mps2), 3);
  EXPECT_LE(sign_changes(trace.az, kChatter_mps2), 3);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyLimits, SlidingAlongAWallAtTheSpeedLimitIsSmooth) {
  Rig rig(base_config(), std::nullopt, Vec3(0.84, -0.5, 0.5));
  rig.settle();
  Trace trace;
  for (int i = 0; i < 3000; ++i) {  // pressed into x_max while pushed along +y
    rig.step(Vec3(60.0, 110.0, 0.0));
    trace.add(rig.output);
    if (rig.p().y() > 0.6) break;
  }
  EXPECT_EQ(rig.v().x(), 0.0);
  EXPECT_NEAR(rig.v().y(), rig.config.safety.max_velocity, 1e-12);
  EXPECT_LE(sign_changes(trace.ax, kChatter_mps2), 1);
  EXPECT_LE(sign_changes(trace.ay, kChatter_mps2), 1);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyLimits, AutonomousMotionToATargetBeyondTheWallStopsWithoutChatter) {
  ControllerConfig c = base_config();
  c.shared.enabled = true;
  c.targets.predict = false;
  Rig rig(c, std::nullopt, Vec3(0.5, 0.0, 0.5));
  rig.settle();
  const Vec3 beyond[] = {Vec3(1.3, 0.0, 0.5)};  // 0.45 m past x_max
  ASSERT_TRUE(rig.controller.set_candidates(beyond));
  ASSERT_TRUE(rig.controller.select_target(0));
  Trace trace;
  for (int i = 0; i < 6000; ++i) {
    rig.step(Vec3::Zero());
    trace.add(rig.output);
  }
  EXPECT_EQ(rig.output.mode, Mode::Active);
  EXPECT_NEAR(rig.p().x(), c.safety.workspace_max.x(), 1e-3);
  EXPECT_EQ(rig.v().norm(), 0.0);
  // Accelerate, a small settling of the admittance onto the generator's speed limit, brake: a handful
  // of sign changes (a dithering limiter gives one per cycle), and none once at the wall.
  EXPECT_LE(sign_changes(trace.ax, kChatter_mps2), 3);
  const std::vector<double> last_second(trace.ax.end() - 1000, trace.ax.end());
  for (double a : last_second) EXPECT_EQ(a, 0.0);
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyLimits, BrakingForAWallKeepsTheAccelerationLimitWhenDtShrinks) {
  // The wall braking curve is computed with the current dt. Approach at 2 ms cycles, then the loop
  // catches up with 0.5 ms cycles inside the braking zone (the last ~1.8 cm before the wall).
  Rig rig(base_config(), std::nullopt, Vec3(0.6, 0.0, 0.5));
  rig.settle();
  rig.input.dt = 0.002;
  while (rig.p().x() < rig.config.safety.workspace_max.x() - 0.01) rig.step(Vec3(120.0, 0.0, 0.0));
  ASSERT_GT(rig.v().x(), 0.1);  // braking, not yet stopped
  rig.input.dt = 0.0005;
  for (int i = 0; i < 400; ++i) rig.step(Vec3(120.0, 0.0, 0.0));
  EXPECT_EQ(rig.v().norm(), 0.0);
  // limit_translation() takes the braking the curve demands as mandatory, so the curve must not depend
  // on the current dt: a smaller dt than the previous cycle's would demand more than a_max dt.
  EXPECT_EQ(rig.monitor.counts().acceleration, 0)
      << "max |a| = " << rig.monitor.max_accel() << " m/s^2; " << rig.monitor.first();
}

// A blocked arm: the measured pose stops while the command moves on. Once the gap passes
// tracking_error_limit the controller holds, restarts the command from the robot (it does not pull the
// arm on) and brakes; the envelope holds throughout, and the hold releases once the hand is off.
TEST(CoreSafetyLimits, ABlockedArmHoldsAndRestartsFromTheRobotWithinTheEnvelope) {
  ControllerConfig c = base_config();
  Rig rig(c);
  rig.settle();
  rig.push(Vec3(20.0, 0.0, 0.0), 0.5);
  const double v0 = rig.v().norm();
  ASSERT_GT(v0, 0.05);
  const Pose blocked = rig.output.pose_command;
  int cycles_to_hold = -1;
  for (int i = 0; i < 5000 && cycles_to_hold < 0; ++i) {
    rig.input.pose_measured = blocked;
    rig.input.wrench_sensor.force = Vec3(20.0, 0.0, 0.0);
    if (rig.controller.update(rig.input, rig.output) == Status::TrackingError) cycles_to_hold = i;
    rig.monitor.check(rig.input, rig.output, rig.steps++);
  }
  ASSERT_GE(cycles_to_hold, 0);
  EXPECT_EQ(rig.output.counters.tracking_holds, 1u);
  // The gap from the command's trail grew at about v0 until it passed the limit (the speed was saturated
  // or steady: v0 or more): held within tracking_lag + limit / v0 of the block, plus one cycle and one of
  // the trail's point spacings (docs/SAFETY.md).
  const double spacing = c.safety.tracking_lag / static_cast<double>(CommandTrail::kPoints - 2);
  EXPECT_LE(cycles_to_hold * c.period * v0,
            c.safety.tracking_error_limit + v0 * (c.period + c.safety.tracking_lag + spacing));
  // The command restarted at the robot and moved on by at most one step.
  EXPECT_LE((rig.p() - blocked.position).norm(), rig.v().norm() * c.period * (1 + kRelTol) + 1e-15);
  // The hand lets go, the arm is free again: the hold releases.
  for (int i = 0; i < 2000 && rig.output.status != Status::Ok; ++i) rig.step(Vec3::Zero());
  EXPECT_EQ(rig.output.status, Status::Ok);
  expect_no_violations(rig.monitor);
}

// A robot blocked at a wall while the command heads back toward it: the tracking hold restarts the
// command near the robot, but not so near the wall that its velocity could no longer brake within
// max_acceleration (found by the long property run: 72 m/s^2 in one cycle).
TEST(CoreSafetyLimits, ATrackingHoldAtAWallStillBrakesWithinTheLimit) {
  ControllerConfig c = base_config();
  // Checked against the last command (no trail), so the hold trips while the command still heads for
  // the wall: the case the restart's stopping margin is for.
  c.safety.tracking_lag = 0.0;
  Rig rig(c);
  rig.settle();
  rig.push(Vec3(60.0, 0.0, 0.0), 6.0);
  ASSERT_NEAR(rig.p().x(), c.safety.workspace_max.x(), 1e-6);
  const Pose blocked = rig.output.pose_command;  // the arm is stuck here, at the wall
  auto stuck_step = [&](const Vec3& force_N) {
    rig.input.pose_measured = blocked;
    rig.input.wrench_sensor.force = force_N;
    const Status s = rig.controller.update(rig.input, rig.output);
    rig.monitor.check(rig.input, rig.output, rig.steps++);
    return s;
  };
  for (int i = 0; i < 5000 && rig.p().x() > blocked.position.x() - 0.03; ++i) stuck_step(Vec3(-60.0, 0.0, 0.0));
  bool held = false;
  double vx_at_hold = 0.0;
  for (int i = 0; i < 5000 && !held; ++i) {
    const double vx = rig.v().x();
    held = stuck_step(Vec3(60.0, 60.0, 0.0)) == Status::TrackingError;
    if (held) vx_at_hold = vx;
  }
  ASSERT_TRUE(held);
  EXPECT_GT(vx_at_hold, 0.05) << "the command should be heading for the wall when the hold trips";
  for (int i = 0; i < 1000; ++i) stuck_step(Vec3::Zero());
  EXPECT_EQ(rig.v().norm(), 0.0);
  EXPECT_LE(rig.p().x(), c.safety.workspace_max.x());
  expect_no_violations(rig.monitor);
}

TEST(CoreSafetyLimits, StartingOutsideTheWorkspaceDoesNotJump) {
  // The robot is handed over below the box (z = 0.05 m < z_min = 0.10 m). Refusing (InvalidInput, not
  // initialised) is fine; any command it does issue must start at the measured pose and move within
  // the speed limit, never leap to the wall (it once did: the position clamp moved it 5 cm in 1 ms).
  const Vec3 start_m(0.0, 0.0, 0.05);
  Rig rig(base_config(), std::nullopt, start_m);
  for (int i = 0; i < 10; ++i) {
    const Status s = rig.step(Vec3::Zero());
    if (s == Status::InvalidInput) continue;
    const double jump_m = (rig.p() - start_m).norm();
    const double allowed_m = rig.config.safety.max_velocity * rig.config.period * (i + 1);
    EXPECT_LE(jump_m, allowed_m) << "cycle " << i << " command jumped " << jump_m << " m (status "
                                 << to_string(s) << ")";
  }
  if (rig.output.status == Status::InvalidInput) return;  // refused: nothing more to check
  rig.settle();
  // Pushed further out (down), it does not follow; pushed back in, it enters within the limits.
  rig.push(Vec3(0.0, 0.0, -60.0), 1.0);
  EXPECT_GE(rig.p().z(), start_m.z());
  rig.push(Vec3(0.0, 0.0, 60.0), 1.0);
  EXPECT_GE(rig.p().z(), rig.config.safety.workspace_min.z());
  // Every limit held throughout, the box as the monitor widens it to the start (never further out).
  const auto& n = rig.monitor.counts();
  EXPECT_EQ(n.nonfinite + n.velocity + n.acceleration + n.workspace + n.jump + n.angular + n.nonfinite_recovered, 0)
      << rig.monitor.first();
}



// A measured pose far outside the box during a tracking hold is a sensor fault: the command brakes
// where it is (InvalidInput) instead of restarting at the box's nearest point, which would pull the
// command, and the arm behind it, across the gap in one cycle (the core fuzzer found 0.38 m).
TEST(CoreSafetyLimits, AMeasuredPoseFarOutsideTheBoxInATrackingHoldIsASensorFault) {
  ControllerConfig c = base_config();
  Rig rig(c);
  rig.settle();
  rig.push(Vec3(20.0, 0.0, 0.0), 0.5);
  ASSERT_GT(rig.v().norm(), 0.05);
  const Pose blocked = rig.output.pose_command;
  for (int i = 0; i < 5000 && rig.output.status != Status::TrackingError; ++i) {
    rig.input.pose_measured = blocked;
    rig.input.wrench_sensor.force = Vec3(20.0, 0.0, 0.0);
    rig.controller.update(rig.input, rig.output);
    rig.monitor.check(rig.input, rig.output, rig.steps++);
  }
  ASSERT_EQ(rig.output.status, Status::TrackingError);
  // A command still moving, so the hold is braking; then the position reads 1 m beyond the +x wall,
  // and 2 mm past the margin below the -z wall.
  rig.input.pose_measured = blocked;
  rig.controller.update(rig.input, rig.output);
  rig.monitor.check(rig.input, rig.output, rig.steps++);
  const Vec3 held = rig.output.pose_command.position;
  const double margin = c.safety.measured_position_margin;
  for (const Vec3& garbage : {Vec3(c.safety.workspace_max.x() + 1.0, held.y(), held.z()),
                              Vec3(held.x(), held.y(), c.safety.workspace_min.z() - margin - 0.002)}) {
    const Vec3 before = rig.output.pose_command.position;
    const std::uint64_t invalid_before = rig.output.counters.invalid_inputs;
    for (int i = 0; i < 20; ++i) {
      rig.input.pose_measured = blocked;
      rig.input.pose_measured.position = garbage;
      EXPECT_EQ(rig.controller.update(rig.input, rig.output), Status::InvalidInput) << garbage.transpose();
      rig.monitor.check(rig.input, rig.output, rig.steps++);
    }
    EXPECT_EQ(rig.output.counters.invalid_inputs, invalid_before + 20);
    // Braking from where it was: at most the speed limit's distance in 20 cycles, not to the wall.
    EXPECT_LE((rig.output.pose_command.position - before).norm(), 20 * c.safety.max_velocity * c.period);
    // The reading comes back: the tracking hold goes on from the robot.
    rig.input.pose_measured = blocked;
    EXPECT_EQ(rig.controller.update(rig.input, rig.output), Status::TrackingError);
    rig.monitor.check(rig.input, rig.output, rig.steps++);
  }
  // Within the margin the pose is the robot's: the hold restarts on it, clamped into the box.
  rig.input.pose_measured = blocked;
  rig.input.pose_measured.position.z() = c.safety.workspace_min.z() - 0.5 * margin;
  EXPECT_EQ(rig.controller.update(rig.input, rig.output), Status::TrackingError);
  rig.monitor.check(rig.input, rig.output, rig.steps++);
  EXPECT_GE(rig.p().z(), c.safety.workspace_min.z());
  EXPECT_LE(rig.p().z(), c.safety.workspace_min.z() + 0.01);
  // The arm is free again and the hand lets go: the hold releases.
  for (int i = 0; i < 2000 && rig.output.status != Status::Ok; ++i) rig.step(Vec3::Zero());
  EXPECT_EQ(rig.output.status, Status::Ok);
  expect_no_violations(rig.monitor);
}

// An acceleration limit lowered live while the motion heads for a wall: taken at once, the wall
// limiter would stop the motion within a cycle (160 m/s^2, found by reasoning about the fuzzer's
// LiveSet); it comes in as the motion can brake within it, and every cycle keeps the limits in force.
TEST(CoreSafetyLimits, AnAccelerationLimitLoweredNearAWallComesInAsTheMotionBrakes) {
  ControllerConfig c = base_config();
  Rig rig(c);
  rig.settle();
  for (int i = 0; i < 10000 && rig.p().x() < c.safety.workspace_max.x() - 0.01; ++i)
    rig.step_with_live_limits(Vec3(120.0, 0.0, 0.0));
  ASSERT_GT(rig.v().x(), 0.1);
  ASSERT_EQ(rig.controller.set_live("safety.max_acceleration", 0.05), "");
  double a_prev = c.safety.max_acceleration;
  for (int i = 0; i < 3000; ++i) {
    const double a = rig.step_with_live_limits(Vec3(120.0, 0.0, 0.0));
    EXPECT_LE(a, a_prev) << "cycle " << i;  // the limit in force only comes down
    a_prev = a;
  }
  // Stopped at the wall, inside the box, with the lowered limit in force.
  EXPECT_LE(rig.p().x(), c.safety.workspace_max.x());
  EXPECT_NEAR(rig.v().norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(rig.controller.live().max_acceleration, 0.05);
  expect_no_violations(rig.monitor);
  // Away from walls, a lowered limit is in force at once.
  ASSERT_EQ(rig.controller.set_live("safety.max_acceleration", 0.02), "");
  EXPECT_DOUBLE_EQ(rig.step_with_live_limits(Vec3::Zero()), 0.02);
}

// A speed limit lowered below the speed while the push turns: the speed's cut and the turn share one
// acceleration budget (the core fuzzer found 3.3 m/s^2 with a 3 m/s^2 limit when they added up).
TEST(CoreSafetyLimits, ASpeedLimitLoweredBelowTheSpeedWhileThePushTurnsKeepsTheAccelerationLimit) {
  ControllerConfig c = base_config();
  Rig rig(c);
  rig.settle();
  for (int i = 0; i < 1000; ++i) rig.step_with_live_limits(Vec3(40.0, 0.0, 0.0));
  ASSERT_GT(rig.v().norm(), 0.12);
  ASSERT_EQ(rig.controller.set_live("safety.max_velocity", 0.05), "");
  for (int i = 0; i < 1000; ++i) rig.step_with_live_limits(Vec3(0.0, 140.0 * (i % 2), -100.0));
  EXPECT_LE(rig.v().norm(), 0.05 * (1 + kRelTol));
  EXPECT_DOUBLE_EQ(rig.controller.live().max_velocity, 0.05);
  expect_no_violations(rig.monitor);
}

// The same bound at the start: a first pose beyond it initialises nothing; one within it does.
TEST(CoreSafetyLimits, AFirstPoseFarOutsideTheBoxIsNeverCommanded) {
  const ControllerConfig c = base_config();
  const double margin = c.safety.measured_position_margin;
  Rig far(c, std::nullopt, Vec3(c.safety.workspace_max.x() + margin + 0.001, 0.0, 0.5));
  for (int i = 0; i < 10; ++i) EXPECT_EQ(far.step(Vec3::Zero()), Status::InvalidInput);
  Rig near(c, std::nullopt, Vec3(c.safety.workspace_max.x() + margin - 0.001, 0.0, 0.5));
  EXPECT_NE(near.step(Vec3::Zero()), Status::InvalidInput);
  EXPECT_NEAR(near.p().x(), c.safety.workspace_max.x() + margin - 0.001, 1e-12);
}

// ---------------------------------------------------------------------------------------------------
// Property test at scale.

// One randomised session: a controller with a random configuration driven by random forces, bursts of
// garbage, spikes, stale data, random target sets, mode toggles and random time steps.
struct SessionOptions {
  bool jitter_dt = true;   //!< random dt within (0, max_dt]; false: dt = period
  long steps = 20000;
  bool variable_laws = false;  //!< a variable-admittance law and (mostly) an energy tank of random size
};

Monitor run_session(std::uint64_t seed, const SessionOptions& opt, Counters& counters_out) {
  Rng rng(seed);
  auto uniform = [&](double lo, double hi) { return rng.uniform(lo, hi); };
  auto chance = [&](double p) { return rng.uniform() < p; };

  ControllerConfig c;
  c.wrench.tare_samples = chance(0.5) ? 0 : 20;
  c.wrench.lowpass_cutoff = chance(0.5) ? 0.0 : uniform(2.0, 50.0);
  c.wrench.force_deadband = chance(0.3) ? 0.0 : uniform(0.1, 3.0);
  c.admittance.rotation_enabled = {chance(0.5), chance(0.5), chance(0.5)};
  c.admittance.damping = Vec3::Constant(uniform(40.0, 400.0));
  c.safety.release_time = chance(0.3) ? 0.0 : uniform(0.01, 0.3);
  c.shared.enabled = chance(0.7);
  c.shared.transition_time = chance(0.2) ? 0.0 : uniform(0.05, 0.5);
  c.targets.decision_time = uniform(0.0, 0.2);
  const bool with_model = chance(0.8);
  if (opt.variable_laws) {
    c.admittance.law = chance(0.5) ? AdmittanceLaw::Duchaine : AdmittanceLaw::Lecours;
    const double c0 = c.admittance.damping.x();
    c.admittance.duchaine.damping_min = c.admittance.lecours.damping_min = c0 / 5.0;
    c.admittance.duchaine.damping_max = c.admittance.lecours.damping_max = 2.0 * c0;
    c.admittance.duchaine.alpha = uniform(0.0, 10.0);
    c.admittance.lecours.alpha = uniform(0.0, 400.0);
    c.admittance.lecours.scale_mass = chance(0.7);
    c.tank.enabled = chance(0.7);
    c.tank.capacity = uniform(0.1, 10.0);
    c.tank.initial = uniform(0.0, c.tank.capacity);
    c.tank.fade_level = uniform(0.0, 0.3) * c.tank.capacity;
    c.tank.resume_level = c.tank.fade_level + uniform(0.05, 1.0) * (c.tank.capacity - c.tank.fade_level);
    c.tank.harvest = uniform(0.0, 1.0);
  }

  const SafetyConfig& s = c.safety;
  auto random_point = [&](double margin) {
    Vec3 p;
    for (int i = 0; i < 3; ++i) p[i] = uniform(s.workspace_min[i] - margin, s.workspace_max[i] + margin);
    return p;
  };
  Controller controller(c, with_model ? std::optional<MlpModel>(test::rule_model()) : std::nullopt);
  Monitor monitor(c);
  Input in;
  Output out;
  in.pose_measured.position = random_point(-0.05);

  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  int garbage_left = 0, stale_left = 0;
  for (long k = 0; k < opt.steps; ++k) {
    // The operator: a piecewise-constant push with noise; occasionally an overload spike.
    if (chance(0.002)) force = Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)).normalized() * uniform(0, 130);
    if (chance(0.002)) torque = Vec3(uniform(-5, 5), uniform(-5, 5), uniform(-5, 5));
    if (chance(0.001)) force = Vec3::Zero();
    Input step_in = in;
    step_in.wrench_sensor.force = force + Vec3(uniform(-2, 2), uniform(-2, 2), uniform(-2, 2));
    step_in.wrench_sensor.torque = torque;
    if (chance(0.0005)) step_in.wrench_sensor.force *= uniform(1.2, 20.0);  // spike, often > 140 N
    step_in.dt = opt.jitter_dt ? (chance(0.95) ? uniform(0.5, 2.0) * c.period : uniform(1e-6, s.max_dt))
                               : c.period;
    step_in.sample_age = uniform(0.0, 0.01);

    // Faults.
    if (garbage_left == 0 && chance(0.001)) garbage_left = 1 + static_cast<int>(rng.next() % 20);
    if (stale_left == 0 && chance(0.0005)) stale_left = 1 + static_cast<int>(rng.next() % 300);
    if (garbage_left > 0) {
      --garbage_left;
      const double bad = chance(0.5) ? kNaN : (chance(0.5) ? kInf : -kInf);
      switch (rng.next() % 7) {
        case 0: step_in.wrench_sensor.force[static_cast<int>(rng.next() % 3)] = bad; break;
        case 1: step_in.wrench_sensor.torque[static_cast<int>(rng.next() % 3)] = bad; break;
        case 2: step_in.pose_measured.position[static_cast<int>(rng.next() % 3)] = bad; break;
        case 3: step_in.pose_measured.orientation.coeffs()[static_cast<int>(rng.next() % 4)] = bad; break;
        case 4: step_in.dt = chance(0.5) ? bad : (chance(0.5) ? 0.0 : -c.period); break;
        case 5: step_in.dt = s.max_dt * uniform(1.0001, 100.0); break;
        default: step_in.sample_age = chance(0.5) ? bad : -1.0; break;
      }
    }
    if (stale_left > 0) {
      --stale_left;
      step_in.sample_age = uniform(s.stale_timeout * 1.0001, 10.0);
    }

    // The application: target sets, selections, mode toggles, re-taring.
    if (chance(0.0005)) {
      std::vector<Vec3> targets(rng.next() % 7);
      for (auto& t : targets) t = random_point(0.2);  // some outside the workspace box
      controller.set_candidates(targets);
    }
    if (chance(0.0005)) controller.select_target(static_cast<int>(rng.next() % 8) - 1);
    if (chance(0.0003)) controller.clear_target();
    if (chance(0.0002)) controller.set_shared_enabled(!controller.shared_enabled());
    if (chance(0.00005)) controller.request_tare();

    controller.update(step_in, out);
    monitor.check(step_in, out, k);
    // An ideal robot follows the command.
    if (output_finite(out) && out.status != Status::InvalidInput) in.pose_measured = out.pose_command;
  }
  counters_out = out.counters;
  return monitor;
}

void run_property(std::uint64_t seed0, int sessions, const SessionOptions& opt) {
  Monitor::Counts sum{};
  std::string first;
  Counters totals{};
  for (int i = 0; i < sessions; ++i) {
    Counters counters{};
    const Monitor m = run_session(seed0 + static_cast<std::uint64_t>(i), opt, counters);
    const auto& n = m.counts();
    sum.nonfinite += n.nonfinite;
    sum.velocity += n.velocity;
    sum.acceleration += n.acceleration;
    sum.workspace += n.workspace;
    sum.jump += n.jump;
    sum.angular += n.angular;
    sum.nonfinite_recovered += n.nonfinite_recovered;
    sum.hold += n.hold;
    sum.counters += n.counters;
    if (first.empty() && n.total() != 0) first = "seed " + std::to_string(seed0 + i) + ": " + m.first();
    totals.invalid_inputs += counters.invalid_inputs;
    totals.stale_events += counters.stale_events;
    totals.protective_stops += counters.protective_stops;
    totals.targets_selected += counters.targets_selected;
    totals.saturated_cycles += counters.saturated_cycles;
  }
  // Each category on its own, so a failure says which limit broke.
  EXPECT_EQ(sum.nonfinite, 0) << first;
  EXPECT_EQ(sum.velocity, 0) << first;
  EXPECT_EQ(sum.workspace, 0) << first;
  EXPECT_EQ(sum.jump, 0) << first;
  EXPECT_EQ(sum.angular, 0) << first;
  EXPECT_EQ(sum.nonfinite_recovered, 0) << first;
  EXPECT_EQ(sum.acceleration, 0) << first;
  EXPECT_EQ(sum.hold, 0) << first;
  EXPECT_EQ(sum.counters, 0) << first;
  // The run must actually have exercised the faults and the features it claims to.
  EXPECT_GT(totals.invalid_inputs, 1000u);
  EXPECT_GT(totals.stale_events, 100u);
  EXPECT_GT(totals.protective_stops, 50u);
  EXPECT_GT(totals.targets_selected, 50u);
  EXPECT_GT(totals.saturated_cycles, 10000u);
}

TEST(CoreSafetyProperty, MillionCyclesAtTheNominalPeriodNeverBreakTheEnvelope) {
  SessionOptions opt;
  opt.jitter_dt = false;
  run_property(1000, 50, opt);  // 50 sessions x 20 000 cycles
}

TEST(CoreSafetyProperty, MillionCyclesWithRandomDtNeverBreakTheEnvelope) {
  SessionOptions opt;
  opt.jitter_dt = true;
  run_property(2000, 50, opt);
}

TEST(CoreSafetyProperty, MillionCyclesWithTheVariableLawsAndTheTankNeverBreakTheEnvelope) {
  SessionOptions opt;
  opt.jitter_dt = true;
  opt.variable_laws = true;
  run_property(3000, 50, opt);
}

// Hold steps brake within max_acceleration over the time that elapsed, for any spacing of
// cycles. Each trial moves at a random speed, then holds for one of the reasons a hold has (a refused
// field with a usable dt, a stale sample, an overload, a tare) over cycles whose dt is drawn log-uniformly
// from 1e-5 s to 2 max_dt, with late-then-early pairs: a refused cycle integrated over the nominal
// period would make a cycle coming 5 ms after a late one brake at 2x the limit at 100 Hz.
TEST(CoreSafetyProperty, HoldStepsBrakeWithinTheLimitForAnySpacingOfCycles) {
  Rng rng(18);
  auto u01 = [&rng] { return rng.uniform(); };
  double worst_ratio = 0.0;
  long hold_steps = 0;
  for (int trial = 0; trial < 400; ++trial) {
    ControllerConfig c = base_config();
    c.period = trial % 2 == 0 ? 0.01 : 0.001;  // the ROS rate and the CLI rate
    c.safety.max_dt = c.period * (2.0 + 20.0 * u01());
    c.wrench.tare_samples = 0;
    Rig rig(c);
    rig.settle();
    rig.push(Vec3(60.0 * u01(), 60.0 * (u01() - 0.5), 0.0), 0.3);
    const double a_max = c.safety.max_acceleration;
    const int reason = trial % 4;
    if (reason == 3) rig.controller.request_tare();
    for (int k = 0; k < 200; ++k) {
      Input in = rig.input;
      in.wrench_sensor.force = Vec3(30.0, 0.0, 0.0);
      // Log-uniform dt, and every fourth cycle a late one followed by an early one.
      in.dt = std::exp(std::log(1e-5) + (std::log(2.0 * c.safety.max_dt) - std::log(1e-5)) * u01());
      if (k % 4 == 1) in.dt = 1.5 * c.period;
      if (k % 4 == 2) in.dt = 0.5 * c.period;
      switch (reason) {
        case 0: in.wrench_sensor.force.y() = kNaN; break;               // refused field, dt usable
        case 1: in.sample_age = c.safety.stale_timeout * 2.0; break;     // stale
        case 2: in.wrench_sensor.force.x() = 2.0 * c.safety.force_limit; break;  // overload
        default: break;                                                  // taring (tare_samples 0: one cycle)
      }
      const Vec3 v_prev = rig.output.twist_command.linear;
      const Status s = rig.controller.update(in, rig.output);
      rig.monitor.check(in, rig.output, rig.steps++);
      if (s == Status::Ok) continue;
      ++hold_steps;
      const double dv = (rig.output.twist_command.linear - v_prev).norm();
      worst_ratio = std::max(worst_ratio, dv / (a_max * in.dt));
      ASSERT_LE(dv, a_max * in.dt * (1 + kRelTol))
          << "trial " << trial << " cycle " << k << ": " << to_string(s) << " braked at " << dv / in.dt
          << " m/s^2 over dt = " << in.dt << " s";
    }
    expect_no_violations(rig.monitor);
  }
  EXPECT_GT(hold_steps, 40000);
  EXPECT_GT(worst_ratio, 0.99);  // the limit was really reached, not just approached
}

}  // namespace
