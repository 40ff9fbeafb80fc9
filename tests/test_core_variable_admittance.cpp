// The variable-admittance baselines (sharc/variable_admittance.hpp): each law's damping worked out by
// hand for a given force (or motion) history, alone and inside the controller's loop, and its validation.
#include "closed_loop.hpp"

#include <sharc/config_error.hpp>
#include <sharc/variable_admittance.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace sharc;
using test::Loop;

TEST(Duchaine, DampingFallsWithAForceGrowingAlongTheMotion) {
  // c = c0 - alpha f' sgn(x'), alpha = 4 s^2/m, clamped to [51, 510].
  const DuchaineConfig c;
  EXPECT_DOUBLE_EQ(duchaine_damping(c, 255.0, 10.0, 0.1), 255.0 - 40.0);   // pushing harder: lighter
  EXPECT_DOUBLE_EQ(duchaine_damping(c, 255.0, 10.0, -0.1), 255.0 + 40.0);  // the force grows against the motion
  EXPECT_DOUBLE_EQ(duchaine_damping(c, 255.0, -10.0, 0.1), 255.0 + 40.0);  // letting go: heavier, it brakes
  EXPECT_DOUBLE_EQ(duchaine_damping(c, 255.0, 10.0, 0.0), 255.0);          // at rest: nominal
  EXPECT_DOUBLE_EQ(duchaine_damping(c, 255.0, 100.0, 0.1), 51.0);          // 255 - 400: the floor
  EXPECT_DOUBLE_EQ(duchaine_damping(c, 255.0, -100.0, 0.1), 510.0);        // 255 + 400: the ceiling
  EXPECT_DOUBLE_EQ(duchaine_damping(c, 255.0, std::nan(""), 0.1), 255.0);  // nothing computable: nominal
}

TEST(Duchaine, DampingForARampedForceHistory) {
  // A force rising at r = 50 N/s on x, sampled at 1 kHz, the compliant velocity positive. The backward
  // difference is r from the second sample on; the lag (T = 0.05 s, gain 1 - e^{-dt/T}) gives after n
  // differences f' = r (1 - e^{-n dt / T}): after 50, r (1 - e^{-1}) = 31.606 N/s, c = 255 - 4 f' = 128.58.
  // The force then held for 50 samples: f' decays by e^{-1} to 11.627 N/s, c = 208.49.
  VariableAdmittance law(AdmittanceLaw::Duchaine, DuchaineConfig{}, LecoursConfig{}, Vec3::Constant(10.0),
                         Vec3::Constant(255.0));
  const double dt = 0.001, r = 50.0;
  const Vec3 v(0.05, -0.05, 0.0);  // y moves the other way, z is at rest
  double f = 0.0;
  for (int k = 0; k <= 50; ++k) {
    law.update(dt, Vec3(f, f, f), v, Vec3::Zero());
    f += r * dt;
  }
  const double rate = r * (1.0 - std::exp(-1.0));
  EXPECT_NEAR(law.force_rate().x(), rate, 1e-9);
  EXPECT_NEAR(law.damping().x(), 255.0 - 4.0 * rate, 1e-8);
  EXPECT_NEAR(law.damping().x(), 128.58, 0.01);
  EXPECT_NEAR(law.damping().y(), 255.0 + 4.0 * rate, 1e-8);
  EXPECT_DOUBLE_EQ(law.damping().z(), 255.0);
  EXPECT_EQ(law.mass(), Vec3::Constant(10.0));  // this law leaves the mass alone
  f -= r * dt;
  for (int k = 0; k < 50; ++k) law.update(dt, Vec3(f, f, f), v, Vec3::Zero());
  EXPECT_NEAR(law.force_rate().x(), rate * std::exp(-1.0), 1e-9);
  EXPECT_NEAR(law.damping().x(), 208.49, 0.01);
  law.reset();
  EXPECT_EQ(law.damping(), Vec3::Constant(255.0));
  EXPECT_EQ(law.force_rate(), Vec3::Zero());
}

TEST(Duchaine, TheControllerUsesTheLawsDampingForTheForceItActsOn) {
  // Passive mode, a force ramp of 50 N/s on x from zero (no deadband, no low-pass): update k sees
  // F_k = 50 k dt. The first update has no previous force, the second starts from rest (sgn 0); from
  // then on the velocity is positive and update 50 reports c = 255 - 4 * 50 (1 - e^{-1}) = 128.58.
  ControllerConfig cfg = test::test_config();
  cfg.wrench.force_deadband = 0.0;
  cfg.shared.enabled = false;
  cfg.admittance.law = AdmittanceLaw::Duchaine;
  Controller controller(cfg);
  Loop loop(controller);
  int k = 0;
  loop.run(51, [&](const Output&) { return Vec3(50.0 * 0.001 * k++, 0.0, 0.0); });
  EXPECT_EQ(loop.output.status, Status::Ok);
  EXPECT_NEAR(loop.output.damping.x(), 255.0 - 4.0 * 50.0 * (1.0 - std::exp(-1.0)), 1e-8);
  EXPECT_DOUBLE_EQ(loop.output.damping.y(), 255.0);
  EXPECT_EQ(loop.output.mass, Vec3::Constant(10.0));
}

TEST(Lecours, DampingFallsWhileAcceleratingAndRisesWhileDecelerating) {
  // c = c0 - alpha |x''| if x' x'' > 0 else c0 + alpha |x''|, alpha = 200 N s^3/m^2, clamped to [51, 510].
  const LecoursConfig c;
  EXPECT_DOUBLE_EQ(lecours_damping(c, 255.0, 0.1, 0.5), 155.0);
  EXPECT_DOUBLE_EQ(lecours_damping(c, 255.0, -0.1, -0.5), 155.0);  // accelerating the other way
  EXPECT_DOUBLE_EQ(lecours_damping(c, 255.0, 0.1, -0.5), 355.0);
  EXPECT_DOUBLE_EQ(lecours_damping(c, 255.0, 0.1, 0.0), 255.0);
  EXPECT_DOUBLE_EQ(lecours_damping(c, 255.0, 0.1, 2.0), 51.0);     // 255 - 400
  EXPECT_DOUBLE_EQ(lecours_damping(c, 255.0, 0.1, -2.0), 510.0);   // 255 + 400
  // The mass follows the damping: m = 10 * 155 / 255.
  VariableAdmittance law(AdmittanceLaw::Lecours, DuchaineConfig{}, c, Vec3::Constant(10.0), Vec3::Constant(255.0));
  law.update(0.001, Vec3::Zero(), Vec3(0.1, 0.1, 0.1), Vec3(0.5, -0.5, 0.0));
  EXPECT_DOUBLE_EQ(law.damping().x(), 155.0);
  EXPECT_DOUBLE_EQ(law.mass().x(), 10.0 * 155.0 / 255.0);
  EXPECT_DOUBLE_EQ(law.damping().y(), 355.0);
  EXPECT_DOUBLE_EQ(law.mass().y(), 10.0 * 355.0 / 255.0);
  EXPECT_DOUBLE_EQ(law.mass().z(), 10.0);
  LecoursConfig fixed_mass;
  fixed_mass.scale_mass = false;
  VariableAdmittance damping_only(AdmittanceLaw::Lecours, DuchaineConfig{}, fixed_mass, Vec3::Constant(10.0),
                                  Vec3::Constant(255.0));
  damping_only.update(0.001, Vec3::Zero(), Vec3(0.1, 0.1, 0.1), Vec3(0.5, -0.5, 0.0));
  EXPECT_DOUBLE_EQ(damping_only.damping().x(), 155.0);
  EXPECT_EQ(damping_only.mass(), Vec3::Constant(10.0));
}

TEST(Lecours, DampingAndMassForAConstantPushFromRest) {
  // F = 10 N on x from rest, passive mode, no deadband; the acceleration limit out of the way so the
  // law's own dynamics show. The law reads the previous step's X_c' and X_c'':
  //  1: x' = 0, x'' = 0: c = 255, m = 10; x'' = 10 / 10 = 1, x' = 0.001
  //  2: accelerating, c = 255 - 200 * 1 = 55, m = 10 * 55 / 255 = 2.15686;
  //     x'' = (10 - 55 * 0.001) / 2.15686 = 4.61086, x' = 0.001 + 0.00461086 = 0.00561086
  //  3: c = 255 - 200 * 4.61 < 51: the floor, m = 2; x'' = (10 - 51 * 0.00561086) / 2 = 4.85692
  ControllerConfig cfg = test::test_config();
  cfg.wrench.force_deadband = 0.0;
  cfg.shared.enabled = false;
  cfg.admittance.law = AdmittanceLaw::Lecours;
  cfg.safety.max_acceleration = 100.0;
  Controller controller(cfg);
  Loop loop(controller);
  const auto push = [](const Output&) { return Vec3(10.0, 0.0, 0.0); };
  loop.run(1, push);
  EXPECT_DOUBLE_EQ(loop.output.damping.x(), 255.0);
  EXPECT_NEAR(loop.output.acceleration_command.x(), 1.0, 1e-12);
  loop.run(1, push);
  EXPECT_NEAR(loop.output.damping.x(), 55.0, 1e-9);
  EXPECT_NEAR(loop.output.mass.x(), 2.15686, 1e-5);
  EXPECT_NEAR(loop.output.acceleration_command.x(), 4.61086, 1e-5);
  loop.run(1, push);
  EXPECT_DOUBLE_EQ(loop.output.damping.x(), 51.0);
  EXPECT_NEAR(loop.output.mass.x(), 2.0, 1e-12);
  EXPECT_NEAR(loop.output.acceleration_command.x(), 4.85692, 1e-5);
  // It settles where the acceleration vanishes: c = c0 again and x' = F / c0, as the constant law.
  loop.run(5000, push);
  EXPECT_NEAR(loop.output.damping.x(), 255.0, 0.5);
  EXPECT_NEAR(loop.output.twist_command.linear.x(), 10.0 / 255.0, 1e-4);
}

TEST(VariableAdmittance, ValidationNamesTheField) {
  const auto message = [](const ControllerConfig& c) {
    try {
      Controller controller(c);
    } catch (const ConfigError& e) {
      return e.field();
    }
    return std::string("(accepted)");
  };
  ControllerConfig c;
  c.admittance.law = AdmittanceLaw::Duchaine;
  EXPECT_EQ(message(c), "(accepted)");
  c.admittance.duchaine.damping_min = 300.0;  // above c0 = 255
  EXPECT_EQ(message(c), "admittance.damping[0]");
  c.admittance.duchaine.damping_min = 51.0;
  c.admittance.duchaine.damping_max = 40.0;   // below the floor
  EXPECT_EQ(message(c), "admittance.duchaine.damping_min");
  c.admittance.duchaine.damping_max = 10000.0;  // 10000 * 0.001 / 10 >= 1
  EXPECT_EQ(message(c), "admittance.duchaine.damping_max");
  c.admittance.duchaine.damping_max = 510.0;
  c.admittance.duchaine.force_rate_time_constant = 0.0;
  EXPECT_EQ(message(c), "admittance.duchaine.force_rate_time_constant");
  // Lecours: the lightest mass (10 * 51 / 255 = 2 kg) with the largest damping: 2500 * 0.001 / 2 >= 1.
  ControllerConfig l;
  l.admittance.law = AdmittanceLaw::Lecours;
  EXPECT_EQ(message(l), "(accepted)");
  l.admittance.lecours.damping_max = 2500.0;
  EXPECT_EQ(message(l), "admittance.lecours.damping_max");
  l.admittance.lecours.scale_mass = false;  // 2500 * 0.001 / 10 < 1
  EXPECT_EQ(message(l), "(accepted)");
  // The constant law ignores the baselines' sections.
  ControllerConfig k;
  k.admittance.duchaine.damping_min = 300.0;
  EXPECT_EQ(message(k), "(accepted)");
}

TEST(VariableAdmittance, LawNamesRoundTrip) {
  for (auto law : {AdmittanceLaw::Constant, AdmittanceLaw::Duchaine, AdmittanceLaw::Lecours}) {
    AdmittanceLaw parsed = AdmittanceLaw::Constant;
    ASSERT_TRUE(admittance_law_from_string(to_string(law), parsed));
    EXPECT_EQ(parsed, law);
  }
  AdmittanceLaw parsed{};
  EXPECT_FALSE(admittance_law_from_string("variable", parsed));
}
