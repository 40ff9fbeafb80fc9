// Live parameters (sharc/live.hpp): changes staged while the loop runs are validated by the YAML's rules,
// taken in at a cycle boundary, and brought in without the change itself shaping the motion.
#include "closed_loop.hpp"

#include <sharc/random.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

using namespace sharc;
using test::Loop;
using test::test_config;

namespace {
Vec3 push_at(int k) { return Vec3(12.0, 0.0, 0.0) * (k >= 0); }
}  // namespace

TEST(Live, TheTableReadsAndWritesTheConfigurationsOwnFields) {
  ControllerConfig cfg = test_config();
  cfg.admittance.damping = Vec3(100.0, 200.0, 300.0);
  cfg.targets.belief_release = 0.2;
  cfg.shared.enabled = false;
  LiveParameters live = LiveParameters::of(cfg);
  EXPECT_EQ(live.damping, Vec3(100.0, 200.0, 300.0));
  EXPECT_EQ(live.belief_release, 0.2);
  EXPECT_FALSE(live.shared);
  live.max_velocity = 0.1;
  live.apply_to(cfg);
  EXPECT_EQ(cfg.safety.max_velocity, 0.1);
  int count = 0;
  LiveParameters::visit(live, [&](std::string_view name, const auto&) {
    ++count;
    EXPECT_NE(name.find('.'), std::string_view::npos) << name;
  });
  EXPECT_EQ(count, 18);
}

TEST(Live, AChangeIsTakenInAtTheNextCycleAndTheSpeedFollowsTheNewDamping) {
  ControllerConfig cfg = test_config();
  Controller controller(cfg);
  Loop loop(controller);
  loop.run(3000, [](const Output&) { return push_at(0); });
  // Free motion: (F - deadband) / D.
  EXPECT_NEAR(loop.output.twist_command.linear.x(), 11.5 / 255.0, 1e-6);
  const std::uint64_t cycles = loop.output.counters.cycles;
  ASSERT_EQ(controller.set_live("admittance.damping", 100.0), "");
  EXPECT_EQ(controller.live().damping, Vec3::Constant(255.0)) << "staged, not yet in force";
  EXPECT_EQ(controller.live_accepted().damping, Vec3::Constant(100.0));
  loop.run(3000, [](const Output&) { return push_at(0); });
  EXPECT_EQ(controller.live().damping, Vec3::Constant(100.0));
  EXPECT_NEAR(loop.output.twist_command.linear.x(), 11.5 / 100.0, 1e-6);
  EXPECT_EQ(loop.output.counters.cycles, cycles + 3000) << "no reset";
  EXPECT_EQ(loop.output.counters.saturated_cycles, 0u);
  // One axis by its index, and back.
  ASSERT_EQ(controller.set_live("admittance.damping[0]", 255.0), "");
  loop.run(3000, [](const Output&) { return push_at(0); });
  EXPECT_EQ(controller.live().damping, Vec3(255.0, 100.0, 100.0));
  EXPECT_NEAR(loop.output.twist_command.linear.x(), 11.5 / 255.0, 1e-6);
  EXPECT_EQ(loop.output.counters.saturated_cycles, 0u) << "raising D under a push must not brake on the envelope";
}

TEST(Live, ARefusedChangeNamesTheFieldAndChangesNothing) {
  ControllerConfig cfg = test_config();
  cfg.admittance.law = AdmittanceLaw::Lecours;
  Controller controller(cfg);
  Loop loop(controller);
  loop.run(100, [](const Output&) { return push_at(0); });
  const LiveParameters before = controller.live();
  const auto refused = [&](const std::string& error, const std::string& field) {
    EXPECT_EQ(error.rfind(field, 0), 0u) << "'" << error << "' should name " << field;
  };
  refused(controller.set_live("admittance.damping", -5.0), "admittance.damping[0]");
  // The cross-field checks: D tau / M < 1 at the running period (the Lecours law's lightest mass), the
  // law's clamps around c0, the start-up limits as the safety bounds.
  refused(controller.set_live("admittance.mass", 0.01), "admittance.lecours.damping_max");
  refused(controller.set_live("admittance.lecours.damping_max", 200.0), "admittance.damping[0]");
  refused(controller.set_live("admittance.lecours.damping_min", 600.0), "admittance.lecours.damping_min");
  refused(controller.set_live("safety.max_velocity", 0.3), "safety.max_velocity");
  refused(controller.set_live("safety.max_acceleration", 0.0), "safety.max_acceleration");
  refused(controller.set_live("targets.belief_select", 1.0), "targets.belief_select");
  refused(controller.set_live("intention.decision_margin", -0.1), "intention.decision_margin");
  refused(controller.set_live("admittance.stiffness", 1.0), "admittance.stiffness");  // not live
  refused(controller.set_live("shared.enabled", 1.0), "shared.enabled");             // not a number
  refused(controller.set_live("admittance.damping[3]", 1.0), "admittance.damping[3]");
  loop.run(100, [](const Output&) { return push_at(0); });
  const LiveParameters after = controller.live();
  EXPECT_EQ(after.damping, before.damping);
  EXPECT_EQ(after.mass, before.mass);
  EXPECT_EQ(after.lecours_damping_max, before.lecours_damping_max);
  EXPECT_EQ(after.lecours_damping_min, before.lecours_damping_min);
  EXPECT_EQ(after.max_velocity, before.max_velocity);
  EXPECT_EQ(after.belief_select, before.belief_select);
  EXPECT_EQ(controller.live_accepted().damping, before.damping);
  // A lower speed limit is within the bounds; the speed comes down within the acceleration limit.
  ASSERT_EQ(controller.set_live("admittance.damping", 51.0), "");
  loop.run(2000, [](const Output&) { return push_at(0); });
  ASSERT_GT(loop.output.twist_command.linear.norm(), 0.2);
  ASSERT_EQ(controller.set_live("safety.max_velocity", 0.1), "");
  Vec3 v_prev = loop.output.twist_command.linear;
  for (int k = 0; k < 200; ++k) {
    loop.run(1, [](const Output&) { return push_at(0); });
    const Vec3 v = loop.output.twist_command.linear;
    EXPECT_LE((v - v_prev).norm(), cfg.safety.max_acceleration * loop.input.dt + 1e-12) << k;
    v_prev = v;
  }
  EXPECT_NEAR(loop.output.twist_command.linear.norm(), 0.1, 1e-12);
  EXPECT_EQ(controller.live().max_velocity, 0.1);
}

TEST(Live, RandomSwapsOfMassAndDampingUnderAPushNeverSaturateJumpOrBreakTheTanksBalance) {
  // M and D swapped at random between valid values while the operator pushes. At every swap a copy of
  // the controller goes on without it, under the same force: a cycle the swapped one saturates, the copy
  // saturates too. X_c' never jumps by more than max_acceleration dt, and the virtual mass's kinetic
  // energy plus the tank's level change by exactly the work of the hand (sigma = 1, nothing spills),
  //   (S + T)_{k+1} - (S + T)_k = dt F_k . v_bar_k,   S_k = 1/2 M_k v_k^2.
  ControllerConfig cfg = test_config();
  cfg.tank.enabled = true;
  cfg.tank.capacity = 1000.0;
  cfg.tank.initial = 1.0;
  Controller controller(cfg);
  Loop loop(controller);
  const double dt = loop.input.dt;
  // A time-only force (the copy gets the same), at most 20 N: F / D_min stays under 0.9 v_max.
  const auto force = [](int k) {
    const double t = 0.001 * k;
    return Vec3(18.0 * std::sin(1.3 * t + 0.4), 18.0 * std::cos(1.7 * t), 5.0 * std::sin(2.1 * t));
  };
  const auto kinetic = [](const Vec3& m, const Vec3& v) { return 0.5 * m.dot(v.cwiseProduct(v)); };
  loop.input.wrench_sensor.force = force(0);
  controller.update(loop.input, loop.output);
  loop.input.pose_measured = loop.output.pose_command;
  Vec3 v_prev = loop.output.twist_command.linear;
  const double start = kinetic(loop.output.mass, v_prev) + loop.output.tank_level;
  double supplied = 0.0, worst_balance = 0.0, worst_jump = 0.0;
  int k = 1, swaps = 0, ramped_swaps = 0, unfinished = 0, caused = 0;
  Rng rng(2024);
  while (k < 40000) {
    LiveParameters target = controller.live_accepted();
    for (int i = 0; i < 3; ++i) {
      // Alternately soft and stiff: the large steps are the ones an instant change would not survive.
      target.mass[i] = rng.uniform(3.0, 20.0);
      target.damping[i] = swaps % 2 ? rng.uniform(300.0, 400.0) : rng.uniform(100.0, 160.0);
    }
    Controller shadow = controller;
    Loop shadow_loop(shadow);
    shadow_loop.input = loop.input;
    ASSERT_EQ(controller.stage_live([&](LiveParameters& p) {
      p = target;
      return std::string();
    }), "");
    ++swaps;
    const int window = static_cast<int>(rng.uniform(300.0, 900.0));
    bool ramped = false;
    for (int j = 0; j < window; ++j, ++k) {
      loop.input.wrench_sensor.force = shadow_loop.input.wrench_sensor.force = force(k);
      controller.update(loop.input, loop.output);
      shadow.update(shadow_loop.input, shadow_loop.output);
      loop.input.pose_measured = loop.output.pose_command;
      shadow_loop.input.pose_measured = shadow_loop.output.pose_command;
      const Output& o = loop.output;
      ASSERT_EQ(o.status, Status::Ok);
      if (o.saturated && !shadow_loop.output.saturated) ++caused;
      const Vec3 v = o.twist_command.linear, v_bar = 0.5 * (v_prev + v);
      worst_jump = std::max(worst_jump, (v - v_prev).norm());
      supplied += dt * o.force_base.dot(v_bar);
      worst_balance = std::max(worst_balance, std::abs(kinetic(o.mass, v) + o.tank_level - start - supplied));
      ramped = ramped || (j > 0 && (controller.live().damping != target.damping || controller.live().mass != target.mass));
      v_prev = v;
    }
    ramped_swaps += ramped;
    unfinished += controller.live().damping != target.damping || controller.live().mass != target.mass;
  }
  EXPECT_GE(swaps, 40);
  EXPECT_EQ(caused, 0) << "cycles the swap saturated and the copy without it did not";
  EXPECT_LE(worst_jump, cfg.safety.max_acceleration * dt + 1e-12);
  EXPECT_LT(worst_balance, 1e-6);
  EXPECT_EQ(unfinished, 0) << "every change should have arrived within its window";
  EXPECT_GE(ramped_swaps, 10) << "some swaps should have needed the gradual rule";
  EXPECT_EQ(loop.output.counters.saturated_cycles, 0u);
}

TEST(Live, ChangesStagedFromAnotherThreadArriveWholeWhileTheLoopRuns) {
  // Every staged change keeps D = 25 M on every axis; the ramp moves both along a line through the
  // origin, so a torn change (M of one, D of another) would show as D != 25 M.
  ControllerConfig cfg = test_config();
  cfg.admittance.mass = Vec3::Constant(10.0);
  cfg.admittance.damping = Vec3::Constant(250.0);
  Controller controller(cfg);
  Loop loop(controller);
  std::atomic<bool> stop{false};
  std::atomic<int> staged{0};
  std::thread stager([&] {
    Rng rng(5);
    while (!stop.load()) {
      const double m = rng.uniform(4.0, 20.0);
      const std::string error = controller.stage_live([&](LiveParameters& p) {
        p.mass = Vec3::Constant(m);
        p.damping = Vec3::Constant(25.0 * m);
        return std::string();
      });
      if (error.empty()) staged.fetch_add(1);
      std::this_thread::yield();
    }
  });
  double worst = 0.0;
  for (int k = 0; k < 20000 || staged.load() < 50; ++k) {
    loop.run(1, [](const Output&) { return Vec3(8.0, -3.0, 1.0); });
    const LiveParameters in_force = controller.live();
    worst = std::max(worst, (in_force.damping - 25.0 * in_force.mass).cwiseAbs().maxCoeff());
    ASSERT_EQ(loop.output.status, Status::Ok);
  }
  stop = true;
  stager.join();
  EXPECT_GE(staged.load(), 50);
  EXPECT_LT(worst, 1e-9);
}

TEST(Live, ACopyOfTheControllerKeepsItsOwnLiveParameters) {
  Controller a(test_config());
  ASSERT_EQ(a.set_live("admittance.damping", 150.0), "");
  Controller b = a;  // takes the pending change with it
  ASSERT_EQ(b.set_live("admittance.damping", 300.0), "");
  Loop la(a), lb(b);
  la.run(10, [](const Output&) { return Vec3::Zero(); });
  lb.run(10, [](const Output&) { return Vec3::Zero(); });
  EXPECT_EQ(a.live().damping, Vec3::Constant(150.0));
  EXPECT_EQ(b.live().damping, Vec3::Constant(300.0));
}

TEST(Live, SharedAndTheThresholdsReachTheirStages) {
  Controller controller(test_config());
  Loop loop(controller);
  loop.run(1, [](const Output&) { return Vec3::Zero(); });
  ASSERT_TRUE(controller.shared_enabled());
  ASSERT_EQ(controller.set_live("shared.enabled", false), "");
  ASSERT_EQ(controller.set_live("targets.belief_release", 0.3), "");
  ASSERT_EQ(controller.set_live("intention.posterior_time_constant", 0.2), "");
  loop.run(1, [](const Output&) { return Vec3::Zero(); });
  EXPECT_FALSE(controller.shared_enabled());
  EXPECT_EQ(controller.decision().thresholds().belief_release, 0.3);
  EXPECT_EQ(controller.intention().config().posterior_time_constant, 0.2);
  EXPECT_EQ(controller.config().targets.belief_release, test_config().targets.belief_release)
      << "the configuration built from stays as it was";
}
