// The simulated operator: minimum-jerk profiles, the user population, contact timing, and in closed loop
// with the real controller the feature signatures of each Table 1 class.
#include "sim/dataset.hpp"
#include "sim/operator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numbers>

using namespace sharc;
using namespace sharc::sim;

namespace {

// The controller configuration of config/default.yaml's values that matter here (1 kHz, authors'
// admittance, 15 Hz low-pass, 1 N deadband, taring), built in code so the test needs no file.
ControllerConfig test_config() {
  ControllerConfig c;
  c.period = 0.001;
  c.wrench.tare_samples = 200;
  c.wrench.lowpass_cutoff = 15.0;
  c.wrench.force_deadband = 1.0;
  c.safety.workspace_min = Vec3(0.20, -0.60, 0.15);
  c.safety.workspace_max = Vec3(0.80, 0.60, 0.80);
  c.targets.candidates = {Vec3(0.55, 0.25, 0.30), Vec3(0.55, -0.25, 0.30), Vec3(0.40, 0.35, 0.30),
                          Vec3(0.40, -0.35, 0.30)};
  return c;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Signature {
  double force = 0.0, angle = 0.0, distance = 0.0;
};

std::map<Intention, Signature> signatures(const std::vector<DatasetRow>& rows) {
  std::map<Intention, std::vector<double>> f, a, d;
  for (const auto& r : rows) {
    f[r.label].push_back(r.features.force_norm);
    a[r.label].push_back(r.features.angle);
    d[r.label].push_back(r.features.distance);
  }
  std::map<Intention, Signature> s;
  for (auto i : kIntentions) s[i] = Signature{median(f[i]), median(a[i]), median(d[i])};
  return s;
}

}  // namespace

TEST(SimOperator, MinimumJerkProfile) {
  EXPECT_DOUBLE_EQ(minimum_jerk(0.0), 0.0);
  EXPECT_DOUBLE_EQ(minimum_jerk(1.0), 1.0);
  EXPECT_DOUBLE_EQ(minimum_jerk(0.5), 0.5);
  EXPECT_DOUBLE_EQ(minimum_jerk(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(minimum_jerk(2.0), 1.0);
  EXPECT_DOUBLE_EQ(minimum_jerk_rate(0.5), 1.875);  // the peak speed of a minimum-jerk reach: 1.875 D / T
  // The rate is the derivative of the position profile.
  for (double tau : {0.1, 0.3, 0.7, 0.9})
    EXPECT_NEAR((minimum_jerk(tau + 1e-6) - minimum_jerk(tau - 1e-6)) / 2e-6, minimum_jerk_rate(tau), 1e-6);
}

TEST(SimOperator, PopulationIsSeededPerUserAndVaried) {
  const UserPopulation pop;
  const UserParams a = pop.draw(1, 7);
  const UserParams b = pop.draw(1, 7);
  EXPECT_EQ(a.hand_stiffness, b.hand_stiffness);
  EXPECT_EQ(a.push_force, b.push_force);
  EXPECT_NE(pop.draw(1, 8).hand_stiffness, a.hand_stiffness);
  EXPECT_NE(pop.draw(2, 7).hand_stiffness, a.hand_stiffness);
  double lo = 1e9, hi = 0.0;
  for (int u = 0; u < 200; ++u) {
    const UserParams p = pop.draw(3, static_cast<std::uint64_t>(u));
    lo = std::min(lo, p.push_force);
    hi = std::max(hi, p.push_force);
    EXPECT_GE(p.reaction_time, 0.08);
    EXPECT_LE(p.reaction_time, 0.5);
    EXPECT_GE(p.hand_stiffness, 100.0);
    EXPECT_LE(p.max_force, 130.0);
  }
  EXPECT_GT(hi / lo, 2.0) << "users differ in force level";
  // No spread: every user is the median.
  UserPopulation same;
  same.spread = UserParams{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(same.draw(1, 1).hand_stiffness, same.median.hand_stiffness);
}

TEST(SimOperator, TouchesAfterTheReactionTimeAndPushesAlongThePath) {
  UserParams p;
  p.force_noise = 0.0;
  p.tremor_amplitude = 0.0;
  p.aim_error = 0.0;
  Operator op(p, 1);
  const Segment path{Vec3(0.4, 0.0, 0.4), Vec3(0.7, 0.0, 0.4)};
  op.act(Intention::Coinciding, path, 1.0);
  const RobotState still{path.start, Vec3::Zero()};
  for (double t = 0.9; t < 1.0 + p.reaction_time - 1e-3; t += 1e-3) {
    EXPECT_EQ(op.step(t, still).force.norm(), 0.0) << "no contact before the reaction time, t=" << t;
    EXPECT_FALSE(op.in_contact());
  }
  Wrench w;
  for (double t = 1.0 + p.reaction_time; t < 2.0; t += 1e-3) w = op.step(t, still);
  EXPECT_TRUE(op.in_contact());
  EXPECT_NEAR(w.force.x(), p.push_force, 0.2 * p.push_force);  // episode variation is +-15 %
  EXPECT_NEAR(w.force.y(), 0.0, 1e-9);
  op.release();
  EXPECT_EQ(op.step(2.1, still).force.norm(), 0.0);
}

TEST(SimOperator, ForceNeverExceedsTheUsersLimit) {
  UserParams p;
  p.max_force = 30.0;
  p.oppose_force = 200.0;
  Operator op(p, 2);
  op.act(Intention::Opposite, Segment{Vec3::Zero(), Vec3::UnitX()}, 0.0);
  for (double t = 0.0; t < 2.0; t += 1e-3)
    EXPECT_LE(op.step(t, RobotState{}).force.norm(), 30.0 + 1e-9);
}

TEST(SimOperator, ClassesProduceTheirFeatureSignaturesInClosedLoop) {
  DatasetOptions o;
  o.users = 4;
  o.samples = 4 * 4 * 300;
  o.seed = 5;
  const auto rows = generate_dataset(test_config(), std::nullopt, o);
  ASSERT_EQ(rows.size(), o.samples);
  const auto s = signatures(rows);
  const auto& acc = s.at(Intention::Accompany);
  const auto& opp = s.at(Intention::Opposite);
  const auto& coi = s.at(Intention::Coinciding);
  const auto& dev = s.at(Intention::CoincidingDeviation);
  // Opposite: pushing against the planned direction -> angle near pi, a deliberate force.
  EXPECT_GT(opp.angle, 2.8);
  EXPECT_GT(opp.force, 8.0);
  // Coinciding: along the path -> angle near 0, on the path.
  EXPECT_LT(coi.angle, 0.4);
  EXPECT_GT(coi.force, 5.0);
  EXPECT_LT(coi.distance, 0.01);
  // Coinciding deviation: sideways but not back -> angle between, and off the path.
  EXPECT_GT(dev.angle, 0.8);
  EXPECT_LT(dev.angle, 2.0);
  EXPECT_GT(dev.distance, 3.0 * coi.distance);
  // Accompany: touching without contributing -> a small force (inside or near the 1 N deadband).
  EXPECT_LT(acc.force, 2.0);
  EXPECT_LT(acc.force, 0.2 * std::min({opp.force, coi.force, dev.force}));
}

TEST(SimOperator, DatasetIsBalancedDeterministicAndTimeOrdered) {
  DatasetOptions o;
  o.users = 3;
  o.first_user = 40;
  o.samples = 3 * 4 * 50 + 5;
  const auto a = generate_dataset(test_config(), std::nullopt, o);
  const auto b = generate_dataset(test_config(), std::nullopt, o);
  ASSERT_EQ(a.size(), o.samples);
  ASSERT_EQ(a.size(), b.size());
  std::map<std::pair<int, Intention>, int> count;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].features.force_norm, b[i].features.force_norm);
    EXPECT_EQ(a[i].features.angle, b[i].features.angle);
    EXPECT_EQ(a[i].user, b[i].user);
    EXPECT_GE(a[i].user, 40);
    EXPECT_LE(a[i].user, 42);
    EXPECT_GE(a[i].features.angle, 0.0);
    EXPECT_LE(a[i].features.angle, std::numbers::pi);
    if (i > 0 && a[i].user == a[i - 1].user) {
      EXPECT_GT(a[i].t, a[i - 1].t);
    }
    ++count[{a[i].user, a[i].label}];
  }
  for (const auto& [key, n] : count) EXPECT_NEAR(n, 50, 1) << "user " << key.first;
  // A different seed gives different users and scenarios.
  o.seed = 2;
  const auto c = generate_dataset(test_config(), std::nullopt, o);
  double sum_a = 0.0, sum_c = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sum_a += a[i].features.force_norm;
    sum_c += c[i].features.force_norm;
  }
  EXPECT_NE(sum_a, sum_c);
}

TEST(SimOperator, GoalDirectedReachArrivesAndDwellsWithoutOscillating) {
  // Passive mode: the robot goes only where the hand takes it.
  ControllerConfig config = test_config();
  config.shared.enabled = false;
  UserParams p;
  Operator op(p, 3);
  IdealPlant plant;
  const Pose start{Vec3(0.5, 0.0, 0.45), Quat::Identity()};
  plant.reset(start);
  Controller controller(config);
  controller.reset(start);
  Output out;
  const Vec3 goal(0.55, 0.25, 0.30);
  const double dt = config.period;
  auto cycle = [&] {
    const Wrench hand = op.step(plant.time(), RobotState{plant.pose().position, plant.twist().linear});
    plant.step(dt, hand);
    controller.update(Input{dt, plant.pose(), plant.sensed_wrench(), 0.0}, out);
    plant.command(out.pose_command, out.twist_command);
  };
  for (int i = 0; i < 600; ++i) cycle();  // taring and release check
  op.reach(goal, 0.5, plant.time());
  const Vec3 dir = (goal - start.position).normalized();
  int reversals = 0;
  double last_speed = 0.0;
  double t_released = -1.0;
  for (int i = 0; i < 20000 && op.phase() != Operator::Phase::Done; ++i) {
    cycle();
    const double along = out.twist_command.linear.dot(dir);
    if (op.in_contact() && std::abs(along) > 0.005 && along * last_speed < 0.0) ++reversals;
    if (std::abs(along) > 0.005) last_speed = along;
    if (t_released < 0.0 && op.phase() == Operator::Phase::Dwelling) t_released = plant.time();
  }
  EXPECT_EQ(op.phase(), Operator::Phase::Done);
  EXPECT_LT((plant.pose().position - goal).norm(), 0.03);
  EXPECT_LE(reversals, 2) << "the hand-admittance loop must not oscillate";
  EXPECT_GT(t_released, 0.0);
}

TEST(SimOperator, PassiveSessionForceStatisticsNearTheRealSession) {
  // The real passive session (data/prisma-iiwa/README.md): mean |F| 19.1 N, std 16.0 N, max 83.3 N,
  // mean over non-zero samples 24.0 N, 20.4 % zero samples. The simulation is calibrated to these
  // (docs/LEARNING.md); this guards the calibration against drifting.
  PassiveSessionOptions o;
  o.users = 10;
  const PassiveSession s = simulate_passive_session(test_config(), o);
  EXPECT_NEAR(s.force.mean, 19.1, 0.15 * 19.1);
  EXPECT_NEAR(s.force.nonzero_mean, 24.0, 0.15 * 24.0);
  EXPECT_NEAR(s.force.std, 16.0, 0.25 * 16.0);
  EXPECT_NEAR(s.force.zero_fraction, 0.204, 0.08);
  EXPECT_GT(s.force.max, 40.0);
  EXPECT_LT(s.force.max, 130.0);
}

TEST(SimOperator, ForceStatsByHand) {
  const ForceStats s = force_stats({0.0, 2.0, 4.0, 0.0, 4.0});
  EXPECT_EQ(s.samples, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt((4 + 0 + 4 + 4 + 4) / 5.0));
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(s.nonzero_mean, 10.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.zero_fraction, 0.4);
}
