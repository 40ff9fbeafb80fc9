#include "sharc/admittance.hpp"

#include "sharc/config_error.hpp"

#include <cmath>
#include <string>

namespace sharc {

namespace {
// The selected law's clamps hold the nominal damping, and every damping it can reach with every mass it
// can reach keeps the discretisation free of oscillation (D tau / M < 1), as the constant law does.
void validate_law(const AdmittanceConfig& c, double period) {
  if (c.law == AdmittanceLaw::Constant) return;
  const bool duchaine = c.law == AdmittanceLaw::Duchaine;
  const std::string section = duchaine ? "admittance.duchaine" : "admittance.lecours";
  const double lo = duchaine ? c.duchaine.damping_min : c.lecours.damping_min;
  const double hi = duchaine ? c.duchaine.damping_max : c.lecours.damping_max;
  if (!(lo <= hi)) throw ConfigError(section + ".damping_min", "must be at most " + section + ".damping_max");
  for (int i = 0; i < 3; ++i) {
    const std::string axis = "[" + std::to_string(i) + "]";
    if (!(c.damping[i] >= lo && c.damping[i] <= hi))
      throw ConfigError("admittance.damping" + axis, "the nominal damping c0 must lie within [" + section +
                                                          ".damping_min, " + section + ".damping_max]");
    // Lecours with the mass scaled: the lightest mass (at damping_min) may meet the largest damping for a
    // cycle (the energy tank may hold a mass while the damping rises), so check that worst case.
    const double mass_min = (!duchaine && c.lecours.scale_mass) ? c.mass[i] * lo / c.damping[i] : c.mass[i];
    if (hi * period / mass_min >= 1.0)
      throw ConfigError(section + ".damping_max", "damping_max * period / (lightest mass " + std::to_string(mass_min) +
                                                      " kg) >= 1: the discrete admittance would oscillate");
  }
}
}  // namespace

void AdmittanceConfig::validate(double period) const {
  validate_parameters(*this, "admittance");
  validate_parameters(duchaine, "admittance.duchaine");
  validate_parameters(lecours, "admittance.lecours");
  validate_law(*this, period);
  // Explicit integration of m x'' + d x' = f is stable while d tau / m < 2 and free of oscillation
  // while d tau / m < 1: require the latter, at the nominal period. A late cycle (dt up to
  // safety.max_dt) can exceed it; the safety envelope, not this check, bounds that step.
  for (int i = 0; i < 3; ++i) {
    if (damping[i] * period / mass[i] >= 1.0) {
      throw ConfigError("admittance.damping[" + std::to_string(i) + "]",
                        "damping * period / mass = " + std::to_string(damping[i] * period / mass[i]) +
                            " >= 1: the discrete admittance would oscillate; raise the mass or the rate");
    }
    if (rotation_enabled[i] && rotational_damping[i] * period / rotational_inertia[i] >= 1.0) {
      throw ConfigError("admittance.rotational_damping[" + std::to_string(i) + "]",
                        "damping * period / inertia >= 1: unstable discretisation");
    }
  }
}

Vec3 admittance_acceleration(const Vec3& mass, const Vec3& damping, const Vec3& stiffness,
                             const CompliantState& state, const DesiredMotion& desired,
                             const Vec3& force_base) noexcept {
  const Vec3 spring_damper = damping.cwiseProduct(state.velocity - desired.velocity) +
                             stiffness.cwiseProduct(state.position - desired.position);
  return desired.acceleration + (force_base - spring_damper).cwiseQuotient(mass);
}

Vec3 admittance_acceleration(const AdmittanceConfig& config, const CompliantState& state,
                             const DesiredMotion& desired, const Vec3& force_base) noexcept {
  return admittance_acceleration(config.mass, config.damping, config.stiffness, state, desired, force_base);
}

Vec3 rotational_acceleration(const AdmittanceConfig& config, const CompliantState& state,
                             const Vec3& torque_base, double dt) noexcept {
  const Mat3 r = state.orientation.toRotationMatrix();
  const Vec3 torque_tool = r.transpose() * torque_base;
  const Vec3 omega_tool = r.transpose() * state.angular_velocity;
  Vec3 alpha_tool;
  for (int i = 0; i < 3; ++i) {
    alpha_tool[i] = config.rotation_enabled[i]
                        ? (torque_tool[i] - config.rotational_damping[i] * omega_tool[i]) /
                              config.rotational_inertia[i]
                        : -omega_tool[i] / dt;
  }
  return r * alpha_tool;
}

Quat integrate_orientation(const Quat& q, const Vec3& omega_base, double dt) noexcept {
  const double angle = omega_base.norm() * dt;
  if (angle < 1e-12) return q;
  const Quat dq(Eigen::AngleAxisd(angle, omega_base.normalized()));
  return (dq * q).normalized();
}

}  // namespace sharc
