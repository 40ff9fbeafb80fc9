// Seeded randomised property test: random forces, targets and behaviours; the outputs stay within the
// safety envelope (envelope_monitor.hpp) for every admittance law, with and without the energy tank,
// under either prediction rule. The measured pose is a robot of its own: it lags the command (first
// order) and now and then is blocked (the pose stops) for a while. Steps: SHARC_PROPERTY_STEPS per case
// (default 100 000; 12 cases).
#include "closed_loop.hpp"
#include "envelope_monitor.hpp"
#include "rule_model.hpp"

#include <sharc/random.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <ostream>
#include <string>
#include <vector>

using namespace sharc;

namespace {

struct PropertyCase {
  AdmittanceLaw law;
  bool tank;
  PredictionRule prediction;
};
// Readable test names in ctest and gtest output ("duchaine, tank on, paper"), not the struct's bytes.
void PrintTo(const PropertyCase& c, std::ostream* os) {
  *os << to_string(c.law) << (c.tank ? ", tank on, " : ", tank off, ") << to_string(c.prediction);
}

// Every combination of law, tank and prediction rule.
std::vector<PropertyCase> all_cases() {
  std::vector<PropertyCase> cases;
  for (AdmittanceLaw law : {AdmittanceLaw::Constant, AdmittanceLaw::Duchaine, AdmittanceLaw::Lecours})
    for (bool tank : {false, true})
      for (PredictionRule rule : {PredictionRule::Paper, PredictionRule::Belief}) cases.push_back({law, tank, rule});
  return cases;
}

class Property : public ::testing::TestWithParam<PropertyCase> {};

}  // namespace

TEST_P(Property, RandomisedRunsStayFiniteAndWithinLimits) {
  const char* env = std::getenv("SHARC_PROPERTY_STEPS");
  const long steps = env ? std::atol(env) : 100000;
  ControllerConfig cfg;  // the shipped defaults, incl. the workspace box
  cfg.admittance.law = GetParam().law;
  cfg.tank.enabled = GetParam().tank;
  cfg.targets.prediction = GetParam().prediction;
  cfg.wrench.tare_samples = 20;
  cfg.safety.release_time = 0.05;
  Rng rng(20260101);
  const auto u = [](Rng& r) { return r.uniform(); };
  auto in_box = [&] {
    Vec3 p;
    for (int i = 0; i < 3; ++i)
      p[i] = cfg.safety.workspace_min[i] + u(rng) * (cfg.safety.workspace_max[i] - cfg.safety.workspace_min[i]);
    return p;
  };
  std::vector<Vec3> targets;
  for (int i = 0; i < 6; ++i) targets.push_back(in_box());
  cfg.targets.candidates = targets;
  Controller controller(cfg, test::rule_model());

  Input in;
  in.pose_measured.position = in_box();
  Output out;
  test::Monitor monitor(cfg);
  Vec3 push = Vec3::Zero();
  long nonfinite = 0;
  // The robot: a first-order lag of time constant lag_s behind the command; blocked (its pose stops)
  // while blocked_left > 0; blocked only while the command moves, so the tracking check is exercised.
  double lag_s = 0.01;
  long blocked_left = 0, blocked_spells = 0, ok_cycles = 0;
  double damping_lo = 1e9, damping_hi = 0.0;
  long autonomy_while_depleted = 0;
  bool depleted_before = false;
  for (long i = 0; i < steps; ++i) {
    // The operator pushes, and now and then lets go (a latched hold releases only once the hand is off).
    if (i % 500 == 0)
      push = u(rng) < 0.3 ? Vec3::Zero() : Vec3(60 * (u(rng) - 0.5), 60 * (u(rng) - 0.5), 40 * (u(rng) - 0.5));
    if (i % 7000 == 0) {
      for (auto& t : targets) t = in_box();
      controller.set_candidates(targets);
    }
    if (i % 11000 == 5000) controller.select_target(static_cast<int>(u(rng) * 6));
    if (i % 23000 == 0) controller.set_shared_enabled(u(rng) > 0.3);
    in.wrench_sensor.force = push + Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    if (i % 3000 == 1500) lag_s = 0.001 + 0.03 * u(rng);
    if (blocked_left == 0 && out.twist_command.linear.norm() > 0.03 && u(rng) < 2e-3) {
      blocked_left = 200 + static_cast<long>(u(rng) * 2000);
      ++blocked_spells;
    }
    in.dt = 0.001 * (0.8 + 0.4 * u(rng));
    controller.update(in, out);
    monitor.check(in, out, i);
    if (out.status == Status::Ok) ++ok_cycles;
    if (!(out.damping.allFinite() && out.mass.allFinite() && out.damping.minCoeff() > 0.0 &&
          out.mass.minCoeff() > 0.0))
      ++nonfinite;
    // Depleted in the previous cycle (the flag is set after the mode of its own cycle was chosen):
    // no autonomous mode now.
    if (depleted_before && out.tank_depleted && (out.mode == Mode::Active || out.mode == Mode::Guiding))
      ++autonomy_while_depleted;
    depleted_before = out.tank_depleted;
    damping_lo = std::min(damping_lo, out.damping.minCoeff());
    damping_hi = std::max(damping_hi, out.damping.maxCoeff());
    if (blocked_left > 0) {
      --blocked_left;
    } else {
      const double k = std::min(1.0, in.dt / lag_s);
      in.pose_measured.position += k * (out.pose_command.position - in.pose_measured.position);
      in.pose_measured.orientation = in.pose_measured.orientation.slerp(k, out.pose_command.orientation).normalized();
    }
  }
  const double damping_span = damping_hi - damping_lo;
  std::cout << "[ property ] " << steps << " cycles, " << monitor.counts().total() << " envelope violations, "
            << out.counters.tracking_holds << " tracking holds, " << blocked_spells << " blocked spells, "
            << ok_cycles << " cycles Ok\n";
  EXPECT_EQ(nonfinite, 0);
  EXPECT_EQ(monitor.counts().total(), 0) << monitor.first();
  EXPECT_GT(ok_cycles, steps / 4) << "the run should mostly move, not hold";
  if (steps >= 100000) {
    EXPECT_GT(out.counters.tracking_holds, 0u) << "the blocked arm should trip the tracking check";
  }
  EXPECT_GT(out.counters.targets_selected, 0u) << "the run should exercise target selection";
  EXPECT_TRUE(std::isfinite(out.tank_level));
  EXPECT_EQ(autonomy_while_depleted, 0) << "an empty tank must keep the autonomy off";
  if (GetParam().law != AdmittanceLaw::Constant) {
    EXPECT_GT(damping_span, 1.0) << "the law should have varied the damping";
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, Property,
                         ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<PropertyCase>& p) {
                           return std::string(to_string(p.param.law)) + (p.param.tank ? "_tank_" : "_") +
                                  std::string(to_string(p.param.prediction));
                         });
