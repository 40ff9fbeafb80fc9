// Seeded randomised property test: random forces, targets and behaviours; the outputs stay finite and
// within every configured limit, for every admittance law, with and without the energy tank. Steps:
// SHARC_PROPERTY_STEPS (default 200 000 per case).
#include "closed_loop.hpp"
#include "rule_model.hpp"

#include <sharc/random.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <ostream>
#include <string>

using namespace sharc;

namespace {

struct PropertyCase {
  AdmittanceLaw law;
  bool tank;
};
// Readable test names in ctest and gtest output ("duchaine, tank on"), not the struct's bytes.
void PrintTo(const PropertyCase& c, std::ostream* os) { *os << to_string(c.law) << (c.tank ? ", tank on" : ", tank off"); }

class Property : public ::testing::TestWithParam<PropertyCase> {};

}  // namespace

TEST_P(Property, RandomisedRunsStayFiniteAndWithinLimits) {
  const char* env = std::getenv("SHARC_PROPERTY_STEPS");
  const long steps = env ? std::atol(env) : 200000;
  ControllerConfig cfg;  // the shipped defaults, incl. the workspace box
  cfg.admittance.law = GetParam().law;
  cfg.tank.enabled = GetParam().tank;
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
  Vec3 push = Vec3::Zero();
  Vec3 v_prev = Vec3::Zero();
  long violations = 0, nonfinite = 0;
  double damping_lo = 1e9, damping_hi = 0.0;
  long autonomy_while_depleted = 0;
  bool depleted_before = false;
  const double v_max = cfg.safety.max_velocity, a_max = cfg.safety.max_acceleration;
  for (long i = 0; i < steps; ++i) {
    if (i % 500 == 0) push = Vec3(60 * (u(rng) - 0.5), 60 * (u(rng) - 0.5), 40 * (u(rng) - 0.5));
    if (i % 7000 == 0) {
      for (auto& t : targets) t = in_box();
      controller.set_candidates(targets);
    }
    if (i % 11000 == 5000) controller.select_target(static_cast<int>(u(rng) * 6));
    if (i % 23000 == 0) controller.set_shared_enabled(u(rng) > 0.3);
    in.wrench_sensor.force = push + Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    in.dt = 0.001 * (0.8 + 0.4 * u(rng));
    controller.update(in, out);
    const auto& p = out.pose_command.position;
    const auto& v = out.twist_command.linear;
    if (!(p.allFinite() && v.allFinite() && out.acceleration_command.allFinite() &&
          out.pose_command.orientation.coeffs().allFinite() && out.twist_command.angular.allFinite()))
      ++nonfinite;
    if (v.norm() > v_max * (1 + 1e-9)) ++violations;
    if ((v - v_prev).norm() > a_max * in.dt * (1 + 1e-6) + 1e-12) ++violations;
    for (int k = 0; k < 3; ++k)
      if (p[k] < cfg.safety.workspace_min[k] - 1e-12 || p[k] > cfg.safety.workspace_max[k] + 1e-12) ++violations;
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
    v_prev = v;
    in.pose_measured = out.pose_command;
  }
  const double damping_span = damping_hi - damping_lo;
  EXPECT_EQ(nonfinite, 0);
  EXPECT_EQ(violations, 0);
  EXPECT_GT(out.counters.targets_selected, 0u) << "the run should exercise target selection";
  EXPECT_TRUE(std::isfinite(out.tank_level));
  EXPECT_EQ(autonomy_while_depleted, 0) << "an empty tank must keep the autonomy off";
  if (GetParam().law != AdmittanceLaw::Constant) {
    EXPECT_GT(damping_span, 1.0) << "the law should have varied the damping";
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, Property,
                         ::testing::Values(PropertyCase{AdmittanceLaw::Constant, false},
                                           PropertyCase{AdmittanceLaw::Constant, true},
                                           PropertyCase{AdmittanceLaw::Duchaine, true},
                                           PropertyCase{AdmittanceLaw::Lecours, false},
                                           PropertyCase{AdmittanceLaw::Lecours, true}),
                         [](const ::testing::TestParamInfo<PropertyCase>& p) {
                           return std::string(to_string(p.param.law)) + (p.param.tank ? "_tank" : "");
                         });
