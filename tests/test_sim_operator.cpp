// The simulated operator: minimum-jerk profiles, the user population, contact timing, and in closed loop
// with the real controller the feature signatures of each Table 1 class.
#include "sim/dataset.hpp"
#include "sim/interface.hpp"
#include "sim/operator.hpp"
#include "sim/passive_session.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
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
  double force = 0.0;            // median force, all rows [N]
  double angle_pushing = 0.0;    // median angle of the rows at >= 3 N [rad]
  double distance_pushing = 0.0; // median distance of the rows at >= 3 N [m]
  double low_force_share = 0.0;  // share of rows below 3 N
  double zero_share = 0.0;       // share of rows at exactly 0 N
};

std::map<Intention, Signature> signatures(const std::vector<DatasetRow>& rows) {
  std::map<Intention, std::vector<double>> f, a, d;
  std::map<Intention, double> low, zero, n;
  for (const auto& r : rows) {
    f[r.label].push_back(r.features.force_norm);
    n[r.label] += 1;
    if (r.features.force_norm < 3.0) {
      low[r.label] += 1;
    } else {
      a[r.label].push_back(r.features.angle);
      d[r.label].push_back(r.features.distance);
    }
    if (r.features.force_norm == 0.0) zero[r.label] += 1;
  }
  std::map<Intention, Signature> s;
  for (auto i : kIntentions)
    s[i] = Signature{median(f[i]), median(a[i]), median(d[i]), low[i] / n[i], zero[i] / n[i]};
  return s;
}

// One closed loop of the operator, an ideal plant and the controller (1 kHz).
struct Rig {
  ControllerConfig config;
  Operator op;
  IdealPlant plant;
  Controller controller;
  Output out;
  Rig(const ControllerConfig& c, const UserParams& p, std::uint64_t seed, const Vec3& start)
      : config(c), op(p, seed), controller(c) {
    plant.reset(Pose{start, Quat::Identity()});
    controller.reset(Pose{start, Quat::Identity()});
  }
  Wrench cycle() {
    const Wrench hand = op.step(plant.time(), RobotState{plant.pose().position, plant.twist().linear});
    plant.step(config.period, hand);
    controller.update(Input{config.period, plant.pose(), plant.sensed_wrench(), 0.0}, out);
    plant.command(out.pose_command, out.twist_command);
    return hand;
  }
};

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

TEST(SimOperator, LogNormalStrokeProfile) {
  // Progress is the log-normal CDF: 1/2 at t = e^mu, and its rate is the density (the derivative).
  const double mu = std::log(0.4), sigma = 0.3;
  EXPECT_NEAR(lognormal_progress(0.4, mu, sigma), 0.5, 1e-12);
  EXPECT_EQ(lognormal_progress(0.0, mu, sigma), 0.0);
  EXPECT_EQ(lognormal_rate(-1.0, mu, sigma), 0.0);
  EXPECT_NEAR(lognormal_progress(10.0, mu, sigma), 1.0, 1e-9);
  for (double t : {0.2, 0.35, 0.5, 0.9}) {
    EXPECT_NEAR((lognormal_progress(t + 1e-6, mu, sigma) - lognormal_progress(t - 1e-6, mu, sigma)) / 2e-6,
                lognormal_rate(t, mu, sigma), 1e-5);
    EXPECT_NEAR((lognormal_rate(t + 1e-6, mu, sigma) - lognormal_rate(t - 1e-6, mu, sigma)) / 2e-6,
                lognormal_rate_derivative(t, mu, sigma), 1e-4);
  }
  // The speed peaks at the mode e^(mu - sigma^2), before the median: a fast rise, a longer decline.
  EXPECT_NEAR(lognormal_rate_derivative(std::exp(mu - sigma * sigma), mu, sigma), 0.0, 1e-9);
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
  same.spread = UserPopulation::no_spread();
  EXPECT_DOUBLE_EQ(same.draw(1, 1).hand_stiffness, same.median.hand_stiffness);
}

TEST(SimOperator, TouchesAfterTheReactionTimeThenPushesAndRestsOnTheHandle) {
  UserParams p;
  p.force_noise = 0.0;
  p.force_noise_ratio = 0.0;
  p.tremor_amplitude = 0.0;
  p.aim_error = 0.0;
  p.aim_wander = 0.0;
  p.force_wander = 0.0;
  Operator op(p, 1);
  const Segment path{Vec3(0.4, 0.0, 0.4), Vec3(0.7, 0.0, 0.4)};
  op.act(Intention::Coinciding, path, 1.0);
  const RobotState still{path.start, Vec3::Zero()};
  for (double t = 0.9; t < 1.0 + p.reaction_time - 1e-3; t += 1e-3) {
    EXPECT_EQ(op.step(t, still).force.norm(), 0.0) << "no contact before the reaction time, t=" << t;
    EXPECT_FALSE(op.in_contact());
  }
  // In contact: pushes (activation 1) and rests (activation 0) alternate. With the robot still, a push
  // is the force meant along the path (episode variation +-15 %, three sigma), a rest the hand's
  // resting weight straight down.
  bool pushed = false, rested = false;
  for (double t = 1.0 + p.reaction_time; t < 12.0; t += 1e-3) {
    const Wrench w = op.step(t, still);
    ASSERT_TRUE(op.in_contact());
    if (t < 1.0 + p.reaction_time + 2.0 * p.rise_time) continue;  // the grip closing
    if (op.activation() == 1.0) {
      pushed = true;
      EXPECT_NEAR(w.force.x(), p.push_force, 0.5 * p.push_force);
      EXPECT_NEAR(w.force.y(), 0.0, 1e-9);
      EXPECT_NEAR(w.force.z(), 0.0, 1e-9);
    } else if (op.activation() == 0.0) {
      if (op.phase() == Operator::Phase::Acting) rested = true;
      EXPECT_NEAR(w.force.x(), 0.0, 1e-9);
      EXPECT_NEAR(w.force.z(), -p.hand_weight, 1e-9);
    }
  }
  EXPECT_TRUE(pushed);
  EXPECT_TRUE(rested);
  op.release();
  EXPECT_EQ(op.step(12.1, still).force.norm(), 0.0);
}

TEST(SimOperator, TheRelaxedArmIsDraggedBehindAMovingHandle) {
  // At rest the arm's posture lags the carried handle by follow_time, so a handle moving at v is held
  // back by about K_relaxed follow_time v (the damping term vanishes once the lag is steady).
  UserParams p;
  p.force_noise = 0.0;
  p.tremor_amplitude = 0.0;
  p.hand_weight = 0.0;
  p.rest_time = 100.0;  // the first push comes long after this test ends
  p.rise_time = 0.05;
  Operator op(p, 2);
  const Vec3 v(0.1, 0.0, 0.0);
  op.act(Intention::Coinciding, Segment{Vec3::Zero(), Vec3::UnitX()}, 0.0);
  Wrench w;
  for (double t = 0.0; t < 0.2; t += 1e-3) w = op.step(t, RobotState{Vec3::Zero(), Vec3::Zero()});
  op.act(Intention::Coinciding, Segment{Vec3::Zero(), Vec3::UnitX()}, 0.2);  // a new segment: rest
  for (double t = 0.2; t < 2.0; t += 1e-3) w = op.step(t, RobotState{v * (t - 0.2), v});
  ASSERT_EQ(op.activation(), 0.0);
  EXPECT_NEAR(w.force.x(), -p.relaxed_stiffness * p.follow_time * v.x(), 0.1 * p.relaxed_stiffness * p.follow_time * v.x());
  EXPECT_NEAR(w.force.y(), 0.0, 1e-9);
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
  o.samples = 4 * 4 * 400;
  o.seed = 5;
  const auto rows = generate_dataset(test_config(), std::nullopt, o);
  ASSERT_EQ(rows.size(), o.samples);
  const auto s = signatures(rows);
  const auto& acc = s.at(Intention::Accompany);
  const auto& opp = s.at(Intention::Opposite);
  const auto& coi = s.at(Intention::Coinciding);
  const auto& dev = s.at(Intention::CoincidingDeviation);
  // Opposite: pushing against the planned direction -> angle near pi, a deliberate force.
  EXPECT_GT(opp.angle_pushing, 2.8);
  EXPECT_GT(opp.force, 8.0);
  // Coinciding: along the path -> angle near 0, near the path.
  EXPECT_LT(coi.angle_pushing, 0.4);
  EXPECT_LT(coi.distance_pushing, 0.03);
  // Coinciding deviation: sideways but not back -> angle between, and off the path.
  EXPECT_GT(dev.angle_pushing, 0.8);
  EXPECT_LT(dev.angle_pushing, 2.0);
  EXPECT_GT(dev.distance_pushing, 2.0 * coi.distance_pushing);
  // The three pushing classes rest between pushes, the hand on the handle, as the lab's operators did
  // (a fifth to a half of their rows below 3 N); the recorder, like the lab's, drops zero-force rows.
  for (const auto* c : {&opp, &coi, &dev}) {
    EXPECT_GT(c->low_force_share, 0.1);
    EXPECT_LT(c->low_force_share, 0.7);
    EXPECT_EQ(c->zero_share, 0.0);
  }
  // Accompany: touching without contributing -> mostly inside the 1 N deadband (zero force).
  EXPECT_GT(acc.zero_share, 0.5);
  EXPECT_LT(acc.force, 0.5);
}

TEST(SimOperator, OpenLoopRecordingKeepsHeadingForTheWaypointAsTheLabsPlannerDid) {
  // Without a classifier the lab's robot kept heading for its waypoint whatever the operator did (the
  // authors' planner has no yielding), so an opposite push only slows it down where it is. With sharc's
  // guidance yielding, the same 20-45 N push takes the whole pull away, and the robot is dragged back
  // past the segment's start, away from the path.
  DatasetOptions o;
  o.users = 8;
  o.samples = 8 * 4 * 400;
  o.seed = 5;
  const auto pushing_distance_q95 = [](const std::vector<DatasetRow>& rows) {
    std::vector<double> d;
    for (const auto& r : rows)
      if (r.label == Intention::Opposite && r.features.force_norm >= 3.0) d.push_back(r.features.distance);
    EXPECT_GT(d.size(), 1000u);  // the opposite pushes themselves, not a few stray rows
    std::sort(d.begin(), d.end());
    return d.empty() ? 0.0 : d[d.size() * 19 / 20];
  };
  const double lab = pushing_distance_q95(generate_dataset(test_config(), std::nullopt, o));
  o.open_loop_guidance_yields = true;
  const double yielding = pushing_distance_q95(generate_dataset(test_config(), std::nullopt, o));
  std::printf("opposite pushes, 95th percentile of the distance: %.3f m (lab protocol), %.3f m (yielding)\n", lab,
              yielding);
  EXPECT_LT(lab, 0.6 * yielding);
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

namespace {

// A passive-mode reach behind an arm that follows the command `delay` [s] late (ideal plant, no
// ripple); the operator has learned a response delay of `learned_delay` [s].
struct DelayedReach {
  double pending_error_rms = 0.0;  // |pending - (command - arm)| in the cruise [m]
  double lag_rms = 0.0;            // |command - arm| in the cruise [m]
  int reversals = 0;               // of the command's velocity along the move, in contact
  double overshoot = 0.0;          // furthest the command went past the goal along the move [m]
  bool done = false;
};

DelayedReach delayed_reach(double delay, double learned_delay, UserParams p = {}) {
  ControllerConfig config = test_config();
  config.shared.enabled = false;
  p.load_model_error = 0.0;  // the operator's load model is the controller's admittance
  Operator op(p, 3);
  op.set_load(config.admittance.damping.x(), config.admittance.mass.x(), config.safety.max_velocity, learned_delay);
  InterfaceConfig interface;
  interface.profile = "custom";
  interface.delay = delay;
  InterfacePlant plant(std::make_unique<IdealPlant>(), interface, config.period);
  const Pose start{Vec3(0.5, 0.0, 0.45), Quat::Identity()};
  plant.reset(start);
  Controller controller(config);
  controller.reset(start);
  Output out;
  const Vec3 goal(0.55, 0.25, 0.30);
  const Vec3 dir = (goal - start.position).normalized();
  const double length = (goal - start.position).norm();
  auto cycle = [&] {
    const Wrench hand = op.step(plant.time(), RobotState{plant.pose().position, plant.twist().linear});
    plant.step(config.period, hand);
    controller.update(Input{config.period, plant.pose(), plant.sensed_wrench(), 0.0}, out);
    plant.command(out.pose_command, out.twist_command);
  };
  for (int i = 0; i < 600; ++i) cycle();  // taring and release check
  op.reach(goal, 0.5, plant.time());
  DelayedReach r;
  double last_speed = 0.0, err2 = 0.0, lag2 = 0.0;
  int n = 0;
  for (int i = 0; i < 30000 && op.phase() != Operator::Phase::Done; ++i) {
    cycle();
    const Vec3 lag = out.pose_command.position - plant.pose().position;
    const double done_share = (out.pose_command.position - start.position).dot(dir) / length;
    if (op.in_contact() && done_share > 0.2 && done_share < 0.7) {
      err2 += (op.pending_displacement() - lag).squaredNorm();
      lag2 += lag.squaredNorm();
      ++n;
    }
    r.overshoot = std::max(r.overshoot, (out.pose_command.position - goal).dot(dir));
    const double along = out.twist_command.linear.dot(dir);
    if (op.in_contact() && std::abs(along) > 0.005 && along * last_speed < 0.0) ++r.reversals;
    if (std::abs(along) > 0.005) last_speed = along;
  }
  r.done = op.phase() == Operator::Phase::Done;
  r.pending_error_rms = n > 0 ? std::sqrt(err2 / n) : 1.0;
  r.lag_rms = n > 0 ? std::sqrt(lag2 / n) : 0.0;
  return r;
}

}  // namespace

TEST(SimOperator, BehindADelayedArmTheEfferenceCopyIsTheCommandNotYetMade) {
  // In passive mode the command moves only by the hand's force, so with an exact load model the
  // displacement the operator expects and has not felt is the command's lead over the arm: at the
  // cruise speed v about v * delay (0.28 s x ~0.1 m/s: ~3 cm).
  const DelayedReach r = delayed_reach(0.28, 0.28);
  EXPECT_GT(r.lag_rms, 0.01);
  EXPECT_LT(r.pending_error_rms, 0.15 * r.lag_rms);
  // Without a learned delay nothing is pending: the operator is the one of every other test.
  Operator op(UserParams{}, 3);
  EXPECT_EQ(op.pending_displacement(), Vec3::Zero());
}

TEST(SimOperator, AnOperatorWhoKnowsTheArmsDelayReachesItsGoalWithoutOscillating) {
  // Behind 0.28 s of command-to-arm delay a user with a quick re-planning loop (the case study's
  // user 6: K_h 380 N/m, stroke gain 0.43) who feels only the lagging handle re-plans from where it
  // lags, overshoots the goal by centimetres and swings about it; acting on the handle as its own
  // force will put it, the same user arrives as behind no delay.
  const UserParams p = UserPopulation{}.draw(1, 2006);
  const DelayedReach none = delayed_reach(0.0, 0.0, p);
  const DelayedReach aware = delayed_reach(0.28, 0.28, p);
  const DelayedReach unaware = delayed_reach(0.28, 0.0, p);
  std::printf("overshoot [mm]: none %.1f, aware %.1f, unaware %.1f; reversals %d, %d, %d\n", 1e3 * none.overshoot,
              1e3 * aware.overshoot, 1e3 * unaware.overshoot, none.reversals, aware.reversals, unaware.reversals);
  EXPECT_GE(unaware.reversals, 6) << "the delayed loop this guards against";
  EXPECT_GT(unaware.overshoot, 0.02);
  EXPECT_TRUE(aware.done);
  EXPECT_LE(aware.reversals, 2) << "the hand-admittance loop must not oscillate behind the delay";
  EXPECT_LT(aware.overshoot, 0.005);
  EXPECT_LE(aware.reversals, none.reversals + 2);
}

TEST(SimOperator, LongerReachesAreFasterAndLiftWhenAsked) {
  // Passive mode, the median user, reaches along the table (start and goal at the same height) of
  // 0.15 m and 0.6 m. With the real session's exponent (the default) the preferred speed grows as
  // length^0.67 (4^0.67 = 2.5 times): the long reach's
  // peak speed grows over the short one's clearly more than with the exponent at 0, where only the
  // sub-movements' overlap makes the long reach faster.
  auto reach = [](double length, const UserParams& p, double& peak_speed, double& lift) {
    ControllerConfig config = test_config();
    config.shared.enabled = false;
    const Vec3 start(0.45, -0.3, 0.3), goal = start + Vec3(0.0, length, 0.0);
    Rig rig(config, p, 5, start);
    for (int i = 0; i < 600; ++i) rig.cycle();
    rig.op.reach(goal, 0.3, rig.plant.time());
    peak_speed = 0.0;
    lift = 0.0;
    for (int i = 0; i < 30000 && rig.op.phase() != Operator::Phase::Done; ++i) {
      rig.cycle();
      peak_speed = std::max(peak_speed, rig.plant.twist().linear.norm());
      lift = std::max(lift, rig.plant.pose().position.z() - start.z());
    }
    EXPECT_EQ(rig.op.phase(), Operator::Phase::Done) << length;
  };
  UserParams p;
  double short_peak = 0.0, long_peak = 0.0, short_flat = 0.0, long_flat = 0.0, lift = 0.0, no_lift = 0.0;
  reach(0.15, p, short_peak, lift);
  reach(0.6, p, long_peak, no_lift);
  p.speed_amplitude_exponent = 0.0;
  reach(0.15, p, short_flat, lift);
  reach(0.6, p, long_flat, lift);
  EXPECT_GT(long_peak / short_peak, 1.2 * (long_flat / short_flat));
  // The lift (off by default) raises the hand on the way; without it the hand stays near the table.
  p = UserParams{};
  p.lift_height = 0.04;
  double unused = 0.0;
  reach(0.6, p, unused, lift);
  EXPECT_GT(lift, 0.15 * p.lift_height);
  EXPECT_LT(lift, p.lift_height);
  EXPECT_LT(no_lift, 0.003);
}

TEST(SimOperator, SharedModeTheRobotCarriesTheHandAndAFasterRobotIsFelt) {
  // The same user reaches the same goal with the robot passive (it moves only as pushed) and with the
  // robot heading for that goal by itself (shared mode, the target selected). The operator keeps its
  // own plan: carried, it pushes less, but a robot faster than its plan is felt as a force against the
  // motion until the next re-plan takes it in.
  const Vec3 start(0.5, 0.0, 0.45), goal(0.55, 0.25, 0.30);
  UserParams p;
  p.reach_speed = 0.06;  // slower than the robot's own approach (omega 2, up to 0.25 m/s)
  auto run = [&](bool shared, double& mean_force, double& max_braking) {
    ControllerConfig config = test_config();
    config.targets.predict = false;
    config.targets.candidates = {goal};
    Rig rig(config, p, 4, start);
    rig.controller.set_shared_enabled(shared);
    for (int i = 0; i < 600; ++i) rig.cycle();  // taring and release check
    if (shared) rig.controller.select_target(0);
    rig.op.reach(goal, 0.3, rig.plant.time());
    double sum = 0.0;
    int n = 0;
    max_braking = 0.0;
    for (int i = 0; i < 30000 && rig.op.phase() != Operator::Phase::Done; ++i) {
      const Wrench w = rig.cycle();
      if (!rig.op.in_contact()) continue;
      sum += w.force.norm();
      ++n;
      const Vec3 v = rig.plant.twist().linear;
      if (v.norm() > 0.02) max_braking = std::max(max_braking, -w.force.dot(v.normalized()));
    }
    EXPECT_EQ(rig.op.phase(), Operator::Phase::Done) << (shared ? "shared" : "passive");
    mean_force = n ? sum / n : 0.0;
  };
  double passive_force = 0.0, passive_braking = 0.0, shared_force = 0.0, shared_braking = 0.0;
  run(false, passive_force, passive_braking);
  run(true, shared_force, shared_braking);
  EXPECT_LT(shared_force, 0.8 * passive_force);
  EXPECT_GT(shared_force, 0.05 * passive_force) << "the hand keeps its plan: it is not just carried";
  EXPECT_GT(shared_braking, 2.0) << "a robot faster than the plan is felt";
  EXPECT_GT(shared_braking, passive_braking);
}

TEST(SimOperator, CarriedTowardItsGoalTheHandLetsGoAndComesBack) {
  // Shared mode, the robot heading for the operator's goal by itself: an operator who lets go often
  // takes the hand off while carried (force exactly 0 while the reach goes on), and comes back; the
  // reach still ends at the goal. In passive mode the robot never carries the hand, so it never lets
  // go, and with let_go_rate 0 neither does it in shared mode.
  const Vec3 start(0.5, 0.0, 0.45), goal(0.55, 0.25, 0.30);
  UserParams p;
  p.reach_speed = 0.06;
  p.let_go_rate = 5.0;
  p.let_go_time = 0.5;
  p.let_go_rest_share = 0.0;
  struct Seen {
    double carried_off = 0.0;  // [s] let go, force exactly 0, before arriving
    int returns = 0;           // let-gos that ended with the hand back on the handle
  };
  auto run = [&](bool shared, const UserParams& params) {
    ControllerConfig config = test_config();
    config.targets.predict = false;
    config.targets.candidates = {goal};
    Rig rig(config, params, 4, start);
    rig.controller.set_shared_enabled(shared);
    for (int i = 0; i < 600; ++i) rig.cycle();
    if (shared) rig.controller.select_target(0);
    rig.op.reach(goal, 0.3, rig.plant.time());
    Seen seen;
    bool was_off = false;
    for (int i = 0; i < 30000 && rig.op.phase() != Operator::Phase::Done; ++i) {
      const Wrench w = rig.cycle();
      const bool off = rig.op.letting_go();
      if (off && rig.op.phase() == Operator::Phase::Acting) {
        EXPECT_EQ(w.force.norm(), 0.0);
        seen.carried_off += config.period;
      }
      if (was_off && !off && rig.op.phase() == Operator::Phase::Acting) ++seen.returns;
      was_off = off;
    }
    EXPECT_EQ(rig.op.phase(), Operator::Phase::Done) << (shared ? "shared" : "passive");
    EXPECT_LT((rig.plant.pose().position - goal).norm(), 0.03);
    return seen;
  };
  const Seen shared = run(true, p);
  EXPECT_GT(shared.carried_off, 0.3);
  EXPECT_GE(shared.returns, 1);
  EXPECT_EQ(run(false, p).carried_off, 0.0) << "passive: the robot never carries the hand";
  UserParams never = p;
  never.let_go_rate = 0.0;
  EXPECT_EQ(run(true, never).carried_off, 0.0);
}

TEST(SimOperator, TheLabsDistanceIsToPointsSpacedEverMoreWidely) {
  // check_sspace s = 5 mm, P0 at the origin, the waypoint 0.1 m along x: the points lie at
  // s k (k + 1) / 2 = 0, 5, 15, 30, 50, 75 mm (the next, 105 mm, is beyond the waypoint).
  const Vec3 p0 = Vec3::Zero(), w(0.1, 0.0, 0.0);
  EXPECT_NEAR(lab_distance(p0, w, 0.005, Vec3(0.04, 0.01, 0.0)), std::sqrt(2.0) * 0.01, 1e-12);
  EXPECT_NEAR(lab_distance(p0, w, 0.005, Vec3(0.09, 0.0, 0.0)), 0.015, 1e-12);
  EXPECT_NEAR(lab_distance(p0, w, 0.005, Vec3(0.2, 0.0, 0.0)), 0.125, 1e-12);  // beyond the last point
  EXPECT_NEAR(lab_distance(p0, w, 0.005, Vec3(0.015, 0.0, 0.0)), 0.0, 1e-12);   // on a point
  EXPECT_NEAR(lab_distance(p0, p0, 0.005, Vec3(0.0, 0.03, 0.04)), 0.05, 1e-12); // no direction: |x - P0|
  // On the path between two points it is not zero, unlike the distance from the segment.
  EXPECT_NEAR(lab_distance(p0, w, 0.005, Vec3(0.0625, 0.0, 0.0)), 0.0125, 1e-12);
}

TEST(SimOperator, TheLabsDistanceIsWrittenOnlyWhenAsked) {
  // The same users with the controller's distance and the lab's: the same rows but for the distance,
  // which on the lab's points swings while the robot moves along the path.
  DatasetOptions o;
  o.users = 1;
  o.samples = 800;
  const auto controller = generate_dataset(test_config(), std::nullopt, o);
  o.distance = DatasetOptions::Distance::Lab;
  const auto lab = generate_dataset(test_config(), std::nullopt, o);
  ASSERT_EQ(controller.size(), lab.size());
  int differ = 0;
  for (std::size_t i = 0; i < lab.size(); ++i) {
    EXPECT_EQ(controller[i].features.force_norm, lab[i].features.force_norm);
    EXPECT_EQ(controller[i].features.angle, lab[i].features.angle);
    EXPECT_GE(lab[i].features.distance, 0.0);
    if (std::abs(controller[i].features.distance - lab[i].features.distance) > 1e-3) ++differ;
  }
  EXPECT_GT(differ, static_cast<int>(lab.size() / 4));
}

TEST(SimOperator, PassiveSessionNearTheRealSession) {
  // The real passive session (data/prisma-iiwa, from its first to its last push): |F| mean 21.8 N, std
  // 15.3 N; its motion: dwell fraction 0.112, 0.74 s below 2 cm/s per stop between moves (what the
  // case study's dwell is fitted on), path / straight per move 1.054 (median), speed mean 0.089 m/s
  // (docs/SIMULATION.md). The operator is calibrated to these with 30 users x 2 trials (all
  // within 10 %); this smaller run guards the calibration against drifting, with room for its sampling
  // spread (10 users x 1 trial differ by up to ~10 % between population seeds).
  PassiveSessionOptions o;
  o.users = 10;
  const PassiveSession s = simulate_passive_session(test_config(), CaseStudyConfig{}, o);
  EXPECT_NEAR(s.force.mean, 21.8, 0.15 * 21.8);
  EXPECT_NEAR(s.force.std, 15.3, 0.2 * 15.3);
  EXPECT_GT(s.force.max, 40.0);
  EXPECT_LT(s.force.max, 130.0);
  EXPECT_NEAR(s.motion.dwell_fraction, 0.112, 0.25 * 0.112);
  // Against drift only: 10 users spread -3 to +12 % over seeds 1-4, so a 0.3 s gripper dwell passes too.
  EXPECT_NEAR(s.motion.dwell_per_stop, 0.74, 0.2 * 0.74);
  EXPECT_NEAR(s.motion.path_ratio_median, 1.054, 0.05);
  EXPECT_GT(s.motion.path_ratio_median, 1.0);
  EXPECT_NEAR(s.motion.speed_mean, 0.089, 0.15 * 0.089);
  EXPECT_GE(s.motion.moves, 6 * o.users * 8 / 10);  // six actions per trial, nearly all cut as moves
}

TEST(SimOperator, MovesAreCutAtStopsAndMeasuredByHand) {
  // 100 Hz: still 1 s, 0.3 m along x at 0.1 m/s, still 1 s, a 0.2 m detour (0.1 m up x, 0.1 m back
  // along y... ) then still: two moves, the second's path 0.2 m for 0.1414 m between its ends.
  std::vector<Vec3> p;
  const double dt = 0.01;
  Vec3 x = Vec3::Zero();
  auto hold = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / dt); ++i) p.push_back(x);
  };
  auto go = [&](const Vec3& d, double speed) {
    const int n = static_cast<int>(d.norm() / speed / dt);
    for (int i = 0; i < n; ++i) {
      x += d / n;
      p.push_back(x);
    }
  };
  hold(1.0);
  go(Vec3(0.3, 0, 0), 0.1);
  hold(1.0);
  go(Vec3(0.1, 0, 0), 0.1);
  go(Vec3(0, 0.1, 0), 0.1);
  hold(1.0);
  const MotionStats m = motion_stats({p}, dt);
  ASSERT_EQ(m.moves, 2);
  std::vector<double> r = m.path_ratios;
  EXPECT_NEAR(r[0], 1.0, 0.01);
  EXPECT_NEAR(r[1], 0.2 / std::sqrt(0.02), 0.03);
  // Task period: first move start to last move end (about 3 + 1 s); dwell: the 1 s stop between.
  EXPECT_NEAR(m.task_time, 6.0, 0.15);
  EXPECT_NEAR(m.dwell_fraction, 1.0 / 6.0, 0.03);
  EXPECT_NEAR(m.speed_quantiles[2], 0.1, 0.005);  // the median speed is the moving speed
  // A stop shorter than min_stop is a hesitation inside one move.
  std::vector<Vec3> q;
  x = Vec3::Zero();
  p.clear();
  hold(0.5);
  go(Vec3(0.2, 0, 0), 0.1);
  hold(0.15);
  go(Vec3(0.2, 0, 0), 0.1);
  hold(0.5);
  const MotionStats h = motion_stats({p}, dt);
  EXPECT_EQ(h.moves, 1);
  EXPECT_EQ(h.hesitations, 1);
}

TEST(SimOperator, PeakSpeedAgainstMoveLengthIsFittedOnLogLog) {
  // Three moves at constant speed v = 0.1 (L / 0.5)^0.5 (100 Hz), each followed by a 1 s stop: the fit
  // returns the exponent 0.5 and 0.1 m/s at the reference length.
  const double dt = 0.01;
  std::vector<Vec3> p;
  Vec3 x = Vec3::Zero();
  for (int i = 0; i < 100; ++i) p.push_back(x);
  for (double length : {0.2, 0.4, 0.8}) {
    const double v = 0.1 * std::sqrt(length / kReachReferenceLength);
    const int n = static_cast<int>(std::round(length / v / dt));
    for (int i = 0; i < n; ++i) {
      x.x() += length / n;
      p.push_back(x);
    }
    for (int i = 0; i < 100; ++i) p.push_back(x);
  }
  const MotionStats m = motion_stats({p}, dt);
  ASSERT_EQ(m.moves, 3);
  EXPECT_NEAR(m.speed_amplitude_exponent, 0.5, 0.03);
  EXPECT_NEAR(m.peak_speed_at_reference, 0.1, 0.005);
  // Two 1 s stops between the three moves (per move it would read 2/3 of that). Each stop loses 2-4
  // samples at either end, where the +-50 ms difference quotient still sees more than 2 cm/s.
  EXPECT_GT(m.dwell_per_stop, 0.9);
  EXPECT_LT(m.dwell_per_stop, 1.0);
  // Moves along x at one height: no rise; the 0.8 m move is the only long one.
  EXPECT_DOUBLE_EQ(m.rise_long_median, 0.0);
  EXPECT_DOUBLE_EQ(m.rise_short_median, 0.0);
  // One move: no stop, no fit.
  const MotionStats one = motion_stats({std::vector<Vec3>(p.begin(), p.begin() + 100 + 40 + 100)}, dt);
  ASSERT_EQ(one.moves, 1);
  EXPECT_TRUE(std::isnan(one.dwell_per_stop));
  EXPECT_TRUE(std::isnan(one.speed_amplitude_exponent));
  EXPECT_TRUE(std::isnan(one.peak_speed_at_reference));
}

TEST(SimOperator, TaskWindowDropsTheIdleEnds) {
  EXPECT_EQ(task_window({0.0, 0.5, 2.0, 0.0, 3.0, 0.2, 0.0}), (std::vector<double>{2.0, 0.0, 3.0}));
  EXPECT_TRUE(task_window({0.0, 0.5}).empty());
}

TEST(SimOperator, ForceStatsByHand) {
  const ForceStats s = force_stats({0.0, 2.0, 4.0, 0.0, 4.0});
  EXPECT_EQ(s.samples, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt((4 + 0 + 4 + 4 + 4) / 5.0));
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(s.nonzero_mean, 10.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.zero_fraction, 0.4);
  // Sorted 0 0 2 4 4, positions 0-4: 25 % at position 1, 50 % at 2, 75 % at 3, 10 % at 0.4.
  EXPECT_DOUBLE_EQ(s.quantiles[3], 2.0);
  EXPECT_DOUBLE_EQ(s.quantiles[2], 0.0);
  EXPECT_DOUBLE_EQ(s.quantiles[4], 4.0);
  EXPECT_DOUBLE_EQ(s.quantiles[1], 0.0);
}


TEST(SimOperator, ProtocolSessionsCarryTheOperatorsOwnChangesAndTheMotionTheControllerSaw) {
  // Two steps toward two candidates: coinciding, then opposite changing to coinciding after 2 s.
  ControllerConfig config = test_config();
  config.targets.candidates = {Vec3(0.7, 0.3, 0.4), Vec3(0.3, -0.3, 0.4)};
  std::vector<ProtocolStepPlan> steps(2);
  steps[0] = ProtocolStepPlan{Intention::Coinciding, 0, 3.0, std::nullopt, 0.0};
  steps[1] = ProtocolStepPlan{Intention::Opposite, 1, 4.0, Intention::Coinciding, 2.0};
  DatasetOptions o;
  o.users = 2;
  o.first_user = 40;
  o.seed = 3;
  const auto rows = generate_protocol_sessions(config, std::nullopt, steps, 0.1, o);
  ASSERT_GT(rows.size(), 500u);
  // Per user: coinciding, then opposite, then coinciding again: exactly the protocol's classes, in order.
  for (const int user : {40, 41}) {
    std::vector<Intention> runs;
    for (const auto& r : rows)
      if (r.user == user && (runs.empty() || runs.back() != r.label)) runs.push_back(r.label);
    EXPECT_EQ(runs, (std::vector<Intention>{Intention::Coinciding, Intention::Opposite, Intention::Coinciding})) << user;
  }
  // The motion columns: the force acted on, the commanded velocity (at most the protocol's speed plus
  // what the operator adds), and the path toward the step's target.
  double pushing_along = 0.0;
  for (const auto& r : rows) {
    EXPECT_NEAR(r.force_base.norm(), r.features.force_norm, 1e-9);
    EXPECT_LE(r.velocity_command.norm(), config.safety.max_velocity + 1e-9);
    if (r.label == Intention::Coinciding) pushing_along += r.force_base.dot(r.path_direction.normalized());
  }
  EXPECT_GT(pushing_along, 0.0);
  // A target that is not a candidate is refused.
  steps[1].target = 2;
  EXPECT_THROW((void)generate_protocol_sessions(config, std::nullopt, steps, 0.1, o), std::invalid_argument);
}
