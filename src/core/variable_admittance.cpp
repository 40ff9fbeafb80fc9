#include "sharc/variable_admittance.hpp"

#include <algorithm>
#include <cmath>

namespace sharc {

std::string_view to_string(AdmittanceLaw law) noexcept {
  switch (law) {
    case AdmittanceLaw::Constant: return "constant";
    case AdmittanceLaw::Duchaine: return "duchaine";
    case AdmittanceLaw::Lecours: return "lecours";
  }
  return "unknown";
}

bool admittance_law_from_string(std::string_view name, AdmittanceLaw& out) noexcept {
  for (auto law : {AdmittanceLaw::Constant, AdmittanceLaw::Duchaine, AdmittanceLaw::Lecours}) {
    if (to_string(law) == name) {
      out = law;
      return true;
    }
  }
  return false;
}

namespace {
double sign(double x) noexcept { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

// A value the law cannot compute (a non-finite input) keeps the nominal damping.
double clamped(double c, double c0, double lo, double hi) noexcept {
  return std::isfinite(c) ? std::clamp(c, lo, hi) : std::clamp(c0, lo, hi);
}
}  // namespace

double duchaine_damping(const DuchaineConfig& config, double c0, double force_rate, double velocity) noexcept {
  return clamped(c0 - config.alpha * force_rate * sign(velocity), c0, config.damping_min, config.damping_max);
}

double lecours_damping(const LecoursConfig& config, double c0, double velocity, double acceleration) noexcept {
  const double change = config.alpha * std::abs(acceleration);
  const double c = velocity * acceleration > 0.0 ? c0 - change : c0 + change;
  return clamped(c, c0, config.damping_min, config.damping_max);
}

VariableAdmittance::VariableAdmittance(AdmittanceLaw law, const DuchaineConfig& duchaine,
                                       const LecoursConfig& lecours, const Vec3& mass,
                                       const Vec3& damping) noexcept
    : law_(law),
      duchaine_(duchaine),
      lecours_(lecours),
      mass_nominal_(mass),
      damping_nominal_(damping),
      mass_(mass),
      damping_(damping) {}

void VariableAdmittance::reset() noexcept {
  mass_ = mass_nominal_;
  damping_ = damping_nominal_;
  force_previous_.setZero();
  force_rate_.setZero();
  has_previous_ = false;
}

void VariableAdmittance::update(double dt, const Vec3& force_base, const Vec3& velocity,
                                const Vec3& acceleration) noexcept {
  switch (law_) {
    case AdmittanceLaw::Constant:
      // m0 and c0, which change only live (a mass the tank held is asked for again).
      mass_ = mass_nominal_;
      damping_ = damping_nominal_;
      return;
    case AdmittanceLaw::Duchaine: {
      // f' by a backward difference, low-passed with the exact discretisation of a first-order lag
      // (gain 1 - e^{-dt/T}): the operator force is already low-passed once, but its difference is not.
      if (has_previous_ && dt > 0.0) {
        const Vec3 raw = (force_base - force_previous_) / dt;
        const double k = 1.0 - std::exp(-dt / duchaine_.force_rate_time_constant);
        force_rate_ += k * (raw - force_rate_);
        if (!force_rate_.allFinite()) force_rate_.setZero();
      }
      force_previous_ = force_base;
      has_previous_ = true;
      for (int i = 0; i < 3; ++i)
        damping_[i] = duchaine_damping(duchaine_, damping_nominal_[i], force_rate_[i], velocity[i]);
      return;
    }
    case AdmittanceLaw::Lecours: {
      for (int i = 0; i < 3; ++i) {
        damping_[i] = lecours_damping(lecours_, damping_nominal_[i], velocity[i], acceleration[i]);
        mass_[i] = lecours_.scale_mass ? mass_nominal_[i] * damping_[i] / damping_nominal_[i] : mass_nominal_[i];
      }
      return;
    }
  }
}

}  // namespace sharc
