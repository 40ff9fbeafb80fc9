// The energy tank on the autonomous motion (sharc/energy_tank.hpp): an operator who resists the
// autonomy drains it and the robot yields; the energy delivered into the hand stays within the tank's
// initial level (passivity); the tank's level is the integral of the power flows it books, to 1e-6.
#include "closed_loop.hpp"

#include <sharc/config_error.hpp>
#include <sharc/energy_tank.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace sharc;
using test::Loop;

namespace {

// Shared control toward one target at x = 0.3 m, selected by request (no model: the behaviour stays None
// and the mode Active), the guidance's own yielding moved out of the way so that only the tank acts.
ControllerConfig resisted_config(bool tank) {
  ControllerConfig cfg = test::test_config();
  cfg.wrench.force_deadband = 0.0;  // the controller acts on the hand's force exactly
  cfg.targets.predict = false;
  cfg.targets.candidates = {Vec3(0.3, 0.0, 0.0)};
  cfg.shared.yield_onset = 120.0;
  cfg.shared.yield_full = 130.0;
  cfg.tank.enabled = tank;
  cfg.tank.capacity = 1.0;
  cfg.tank.initial = 1.0;
  cfg.tank.fade_level = 0.2;
  cfg.tank.resume_level = 0.5;
  return cfg;
}

// A hand that holds the handle where it was grabbed: a spring-damper anchored at the start (300 N/m,
// 20 N s/m), so every centimetre the autonomy pushes it is energy put into the person.
struct ResistingHand {
  Vec3 anchor = Vec3::Zero();
  Vec3 operator()(const Output& o) const {
    return -300.0 * (o.pose_command.position - anchor) - 20.0 * o.twist_command.linear;
  }
};

struct ResistedRun {
  double max_energy_into_hand = 0.0;  // max over time of -sum F_k . v_bar_k dt: what the robot gave the hand
  double final_x = 0.0;
  double max_x = 0.0;
  double final_energy_into_hand = 0.0;
  double x_after_depletion = 1e9;     // the lowest position reached in the 3 s after the first depletion
  Output last{};
  bool passive_after_depletion = true;
  bool one_mode = true;  // the controller's mode is the decision layer's, tank included
};

ResistedRun resist(bool tank, int steps = 8000) {
  Controller controller(resisted_config(tank));
  Loop loop(controller);
  loop.run(5, [](const Output&) { return Vec3::Zero(); });
  EXPECT_TRUE(controller.select_target(0));
  ResistingHand hand;
  ResistedRun r;
  double into_hand = 0.0;
  int depleted_at = -1, k = 0;
  Vec3 v_prev = loop.output.twist_command.linear;
  bool depleted_before = false;
  loop.run(steps, [&](const Output& o) {
    // The port's energy from what the robot did: F_k over the step at its mean velocity.
    into_hand -= 0.001 * o.force_base.dot(0.5 * (v_prev + o.twist_command.linear));
    v_prev = o.twist_command.linear;
    r.max_energy_into_hand = std::max(r.max_energy_into_hand, into_hand);
    r.max_x = std::max(r.max_x, o.pose_command.position.x());
    if (depleted_before && o.mode != Mode::Passive) r.passive_after_depletion = false;  // one cycle late
    depleted_before = o.tank_depleted;
    if (o.mode != controller.decision().mode()) r.one_mode = false;
    if (o.tank_depleted && depleted_at < 0) depleted_at = k;
    if (depleted_at >= 0 && k < depleted_at + 3000) r.x_after_depletion = std::min(r.x_after_depletion, o.pose_command.position.x());
    ++k;
    return hand(o);
  });
  // The callback saw every output but the last one.
  into_hand -= 0.001 * loop.output.force_base.dot(0.5 * (v_prev + loop.output.twist_command.linear));
  r.final_x = loop.output.pose_command.position.x();
  r.final_energy_into_hand = into_hand;
  r.last = loop.output;
  return r;
}

}  // namespace

TEST(EnergyTank, AResistingOperatorDrainsTheTankAndTheRobotYields) {
  // Without the tank the autonomy keeps pushing into the hand: at rest the hand's spring holds the robot
  // where 300 x = D X_d' = 255 (0.3 - x) (Eq. 3 at steady state: X_d' = w (X_t - X_c) / 2 zeta), x = 0.138 m,
  // 41 N, ~2.9 J stored in the person's arm.
  const ResistedRun pushing = resist(false);
  EXPECT_NEAR(pushing.final_x, 76.5 / 555.0, 2e-3);
  EXPECT_GT(pushing.max_energy_into_hand, 2.5);
  EXPECT_EQ(pushing.last.counters.tank_depletions, 0u);
  EXPECT_LT(pushing.last.tank_level, 0.0) << "a disabled tank is still measured, and goes below zero";

  // With a 1 J tank the same push drains it; the autonomy fades to passive and the hand pushes the robot
  // back to where it was grabbed: the robot yields (and may try again only once the hand has let go).
  const ResistedRun guarded = resist(true);
  EXPECT_GE(guarded.last.counters.tank_depletions, 1u);
  EXPECT_TRUE(guarded.passive_after_depletion);
  EXPECT_TRUE(guarded.one_mode) << "the empty tank's Passive is decided by the decision layer";
  EXPECT_LT(guarded.max_x, 0.1);
  EXPECT_LT(guarded.x_after_depletion, 0.01);
  EXPECT_GE(guarded.last.tank_level, -1e-9);
  // Passivity: from rest, the hand can have received at most the tank's initial level (whatever else the
  // tank held came from the hand itself, through the admittance's damping).
  EXPECT_LE(guarded.max_energy_into_hand, 1.0 + 1e-9);
  EXPECT_GT(guarded.max_energy_into_hand, 0.5) << "the autonomy did push before it yielded";
  EXPECT_NEAR(guarded.last.port_energy, guarded.final_energy_into_hand, 1e-9) << "the controller reports the same";
}

TEST(EnergyTank, EnergyBalanceOfTheClosedLoopMatchesItsIntegratedPower) {
  // A closed loop that exercises every flow: the Lecours law (a varying mass), shared control toward a
  // target, an operator who first accompanies, then resists, then pushes the robot around in passive
  // mode once the tank has emptied. From the outputs alone: the kinetic energy of the virtual mass,
  // S_k = 1/2 M_{k-1} v_k^2, plus the tank's level changes by exactly the work the hand did, the tank
  // keeping all the dissipation (sigma = 1) and never spilling:
  //   (S + T)_{k+1} - (S + T)_k = dt F_k . v_bar_k,   v_bar_k = (v_k + v_{k+1}) / 2,
  // to 1e-6 J over the whole run.
  ControllerConfig cfg = resisted_config(true);
  cfg.admittance.law = AdmittanceLaw::Lecours;
  cfg.tank.capacity = 100.0;  // nothing spills: the balance has no other term
  cfg.tank.initial = 1.0;
  cfg.targets.candidates = {Vec3(0.8, 0.0, 0.0)};
  Controller controller(cfg);
  Loop loop(controller);
  const double dt = loop.input.dt;
  loop.run(1, [](const Output&) { return Vec3::Zero(); });
  ASSERT_TRUE(controller.select_target(0));
  const auto kinetic = [](const Vec3& m, const Vec3& v) { return 0.5 * m.dot(v.cwiseProduct(v)); };
  Vec3 v_prev = loop.output.twist_command.linear, m_prev = loop.output.mass;
  const double start = kinetic(m_prev, v_prev) + loop.output.tank_level;
  double supplied = 0.0, worst = 0.0, mass_change = 0.0;
  int depleted_steps = 0;
  ResistingHand hand;
  for (int step = 0; step < 9000; ++step) {
    Vec3 f = Vec3::Zero();
    if (step < 1500) {
      f = Vec3(4.0, 0.0, 0.0);  // accompanies the autonomy
    } else if (step < 5000) {   // resists where it is
      if (step == 1500) hand.anchor = loop.output.pose_command.position;
      f = hand(loop.output);
    } else {                    // pushes the robot around
      f = Vec3(-6.0 * std::sin(0.004 * step), 5.0 * std::cos(0.003 * step), 0.0);
    }
    loop.input.wrench_sensor.force = f;
    controller.update(loop.input, loop.output);
    loop.input.pose_measured = loop.output.pose_command;
    const Output& o = loop.output;
    ASSERT_EQ(o.status, Status::Ok);
    const Vec3 v = o.twist_command.linear, v_bar = 0.5 * (v_prev + v);
    supplied += dt * o.force_base.dot(v_bar);
    worst = std::max(worst, std::abs(kinetic(o.mass, v) + o.tank_level - start - supplied));
    mass_change += (o.mass - m_prev).cwiseAbs().sum();
    depleted_steps += o.tank_depleted;
    v_prev = v;
    m_prev = o.mass;
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(mass_change, 1.0) << "the run should exercise the mass term";
  EXPECT_GT(depleted_steps, 0) << "the run should empty the tank";
  EXPECT_GE(loop.output.counters.tank_depletions, 1u);
  EXPECT_GT(loop.output.counters.saturated_cycles, 0u) << "the envelope's share is booked too";
}

TEST(EnergyTank, AnEmptyTankRefusesAGrowingMass) {
  // Lecours with the mass scaled, passive mode (no autonomy), a tank that starts empty and harvests
  // nothing. A push, then the hand lets go: decelerating raises the damping and with it the mass, which
  // creates kinetic energy 1/2 e' dM e' from nothing. With the tank the mass may only grow on what the
  // tank holds (the energy an earlier decrease of the mass returned), so the virtual kinetic energy
  // never exceeds the work the hand did; without it, it does.
  const auto excess = [](bool tank) {
    ControllerConfig cfg = test::test_config();
    cfg.wrench.force_deadband = 0.0;
    cfg.shared.enabled = false;
    cfg.admittance.law = AdmittanceLaw::Lecours;
    cfg.tank.enabled = tank;
    cfg.tank.initial = 0.0;
    cfg.tank.harvest = 0.0;
    Controller controller(cfg);
    Loop loop(controller);
    double work = 0.0, worst = -1e9, lowest_level = 0.0;
    Vec3 x_prev = Vec3::Zero();
    int k = 0;
    loop.run(1200, [&](const Output& o) {
      work += o.force_base.dot(o.pose_command.position - x_prev);
      x_prev = o.pose_command.position;
      const double kinetic = 0.5 * o.mass.dot(o.twist_command.linear.cwiseProduct(o.twist_command.linear));
      worst = std::max(worst, kinetic - work);
      lowest_level = std::min(lowest_level, o.tank_level);
      return ++k < 300 ? Vec3(10.0, 0.0, 0.0) : Vec3::Zero();
    });
    if (tank) {
      EXPECT_GE(lowest_level, 0.0);
    }
    return worst;
  };
  EXPECT_LT(excess(true), 1e-4);
  EXPECT_GT(excess(false), 1e-3);
}

TEST(EnergyTank, ACooperatingOperatorKeepsItFull) {
  // Pushing along the autonomy's motion gives energy to the tank (F.X_d' > 0): it never depletes.
  ControllerConfig cfg = resisted_config(true);
  Controller controller(cfg);
  Loop loop(controller);
  loop.run(1, [](const Output&) { return Vec3::Zero(); });
  ASSERT_TRUE(controller.select_target(0));
  double lowest = 1e9;
  bool reached = false;
  int steps_after_reach = 0;
  loop.run(20000, [&](const Output& o) {
    lowest = std::min(lowest, o.tank_level);
    reached = reached || o.reached_target == 0;
    steps_after_reach += reached;
    return reached ? Vec3::Zero() : Vec3(3.0, 0.0, 0.0);
  }, [&](const Output&) { return steps_after_reach > 3000; });
  EXPECT_TRUE(reached);
  // Accelerating the virtual mass borrows from the tank (it comes back as the robot slows down); the
  // hand's push along the motion pays for the rest and refills it.
  EXPECT_GT(lowest, cfg.tank.fade_level);
  EXPECT_GT(loop.output.tank_level, 0.99 * cfg.tank.capacity);
  EXPECT_EQ(loop.output.counters.tank_depletions, 0u);
  EXPECT_LT(loop.output.port_energy, 0.0) << "the operator gave energy to the robot, not the reverse";
}

TEST(EnergyTank, ValidationNamesTheField) {
  const auto field = [](const TankConfig& t) {
    try {
      t.validate();
    } catch (const ConfigError& e) {
      return e.field();
    }
    return std::string("(accepted)");
  };
  TankConfig t;
  EXPECT_EQ(field(t), "(accepted)");
  t.fade_level = 3.0;  // above resume_level
  EXPECT_EQ(field(t), "tank.fade_level");
  t = TankConfig{};
  t.resume_level = 10.0;
  EXPECT_EQ(field(t), "tank.resume_level");
  t = TankConfig{};
  t.initial = 7.0;
  EXPECT_EQ(field(t), "tank.initial");
  t = TankConfig{};
  t.harvest = 1.5;
  EXPECT_EQ(field(t), "tank.harvest");
  t = TankConfig{};
  t.capacity = -1.0;
  EXPECT_EQ(field(t), "tank.capacity");
}

TEST(EnergyTank, ANonFiniteFlowStopsTheAutonomyAndKeepsTheLevel) {
  // Unreachable from finite inputs (the controller checks its state first); should it happen, a NaN level
  // would never compare as empty and would switch the guard off for good.
  TankConfig cfg;
  cfg.enabled = true;
  EnergyTank tank(cfg);
  const double before = tank.level();
  ASSERT_FALSE(tank.depleted());
  tank.integrate(0.001, EnergyTank::Flows{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}, 0.0);
  EXPECT_TRUE(tank.depleted());
  EXPECT_EQ(tank.depletions(), 1u);
  EXPECT_EQ(tank.level(), before);
  tank.integrate(0.001, EnergyTank::Flows{0.0, std::numeric_limits<double>::infinity(), 0.0}, 0.0);
  EXPECT_EQ(tank.depletions(), 1u);  // one depletion, not one per cycle
  EXPECT_TRUE(std::isfinite(tank.level()));
}
