#include "sharc/energy_tank.hpp"

#include "sharc/config_error.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

void TankConfig::validate() const {
  validate_parameters(*this, "tank");
  if (!(fade_level < resume_level)) throw ConfigError("tank.fade_level", "must be below tank.resume_level");
  if (!(resume_level <= capacity)) throw ConfigError("tank.resume_level", "must be at most tank.capacity");
  if (!(initial <= capacity)) throw ConfigError("tank.initial", "must be at most tank.capacity");
}

EnergyTank::EnergyTank(const TankConfig& config) noexcept : config_(config) { reset(); }

void EnergyTank::reset() noexcept {
  level_ = config_.initial;
  depleted_ = config_.enabled && level_ <= config_.fade_level;
}

void EnergyTank::reset_counters() noexcept {
  depletions_ = 0;
  control_work_ = 0.0;
  spilled_ = 0.0;
}

void EnergyTank::integrate(double dt, const Flows& f, double operator_force) noexcept {
  const double next = level_after(dt, f);
  if (!std::isfinite(next)) {
    // Unreachable from finite inputs; should it happen, the level stays and the autonomy stops (a NaN
    // level would never compare as empty and would switch the guard off for good).
    if (config_.enabled && !depleted_) {
      depleted_ = true;
      ++depletions_;
    }
    return;
  }
  control_work_ += dt * f.control;
  spilled_ += std::max(0.0, next - config_.capacity);
  level_ = std::min(next, config_.capacity);
  if (!config_.enabled) return;  // measured only: the level may go below zero
  if (!depleted_ && level_ <= config_.fade_level) {
    depleted_ = true;
    ++depletions_;
  } else if (depleted_ && level_ > config_.resume_level && operator_force <= config_.resume_force) {
    depleted_ = false;
  }
}

double PassivityGuard::admit_mass(VariableAdmittance& law, const Vec3& velocity) noexcept {
  if (!tank_.enabled()) return 0.0;
  const Vec3 v2 = velocity.cwiseProduct(velocity);
  const double work = 0.5 * (law.mass() - mass_previous_).dot(v2);
  if (work <= 0.0 || tank_.level() - work >= 0.0) return std::max(0.0, work);
  for (int i = 0; i < 3; ++i)
    if (law.mass()[i] > mass_previous_[i]) law.hold_mass(i, mass_previous_[i]);
  return std::max(0.0, 0.5 * (law.mass() - mass_previous_).dot(v2));
}

PassivityGuard::Admitted PassivityGuard::admit_autonomy(const SafetyConfig& safety, const CompliantState& state,
                                                        const Vec3& mass, double mass_work, const Vec3& request,
                                                        const Vec3& autonomy, const Vec3& force_base,
                                                        double dt) const noexcept {
  // The level must pay for the autonomy's work: checked when depleted, or when this step's work could
  // exceed what the level holds after the admitted mass change (|F_a| |v_bar| dt, |v_bar| <= |X_c'| +
  // a_max dt).
  const double work_bound =
      dt * mass.cwiseProduct(autonomy).norm() * (state.velocity.norm() + safety.max_acceleration * dt);
  Admitted admitted{request, Vec3::Zero()};
  double share = 1.0;
  if (tank_.enabled() && (tank_.depleted() || tank_.level() - mass_work < work_bound)) {
    const Vec3 operator_part = request - autonomy;  // the hand and the damper
    share = admissible_share(safety, state, mass, operator_part, autonomy, force_base, dt);
    if (share < 1.0) admitted.acceleration = operator_part + share * autonomy;
  }
  admitted.autonomy_force = share * mass.cwiseProduct(autonomy);
  return admitted;
}

void PassivityGuard::book(double dt, const Vec3& velocity_before, const CompliantState& after, const Vec3& mass,
                          const Vec3& force_base, const Vec3& autonomy_force) noexcept {
  const EnergyTank::Flows flows = step_flows(mass, velocity_before, after.velocity, after.acceleration, force_base, autonomy_force);
  tank_.integrate(dt, flows, force_base.norm());
  mass_previous_ = mass;
  port_energy_ -= dt * force_base.dot(0.5 * (velocity_before + after.velocity));
}

EnergyTank::Flows PassivityGuard::step_flows(const Vec3& mass, const Vec3& v_before, const Vec3& v_after,
                                             const Vec3& a, const Vec3& force_base,
                                             const Vec3& autonomy_force) const noexcept {
  const Vec3 v_bar = 0.5 * (v_before + v_after);
  // What neither the hand nor the autonomy explains of M a: the damper, and the envelope's limiting.
  const Vec3 rest = mass.cwiseProduct(a) - force_base - autonomy_force;
  return EnergyTank::Flows{-rest.dot(v_bar), autonomy_force.dot(v_bar),
                           0.5 * (mass - mass_previous_).dot(v_before.cwiseProduct(v_before))};
}

double PassivityGuard::admissible_share(const SafetyConfig& safety, const CompliantState& state, const Vec3& mass,
                                        const Vec3& operator_part, const Vec3& autonomy, const Vec3& force_base,
                                        double dt) const noexcept {
  // The level after the step the envelope would take with a share s of the autonomy.
  const auto level = [&](double s) {
    const LimitedStep step = limit_translation(safety, state.position, state.velocity, operator_part + s * autonomy, dt);
    const Vec3 autonomy_force = s * mass.cwiseProduct(autonomy);
    return tank_.level_after(dt, step_flows(mass, state.velocity, step.velocity, step.acceleration, force_base,
                                            autonomy_force));
  };
  const double full = level(1.0);
  if (full >= 0.0) return 1.0;
  const double none = level(0.0);
  if (!(none > 0.0)) return 0.0;
  const double share = std::clamp(none / (none - full), 0.0, 1.0);  // linear between the two
  return level(share) >= 0.0 ? share : 0.0;
}

}  // namespace sharc
