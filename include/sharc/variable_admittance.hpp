#pragma once
//! Variable admittance: the damping (and mass) of Eq. 6 varied online from what the operator's force
//! and motion say about the operator's intention. These are the field's simpler answers to the question
//! the paper's intention estimation answers, kept here as selectable baselines (admittance.law):
//!
//! - Duchaine & Gosselin 2007 (WHC'07, "General model of human-robot cooperation using a novel velocity
//!   based variable impedance control"): the force derivative is the intention. A force growing in the
//!   direction of motion means "faster", so the damping drops; a force falling means "slower":
//!     c = c0 - alpha f' sgn(x'),   clamped to [damping_min, damping_max],
//!   per base axis, with f' the derivative of the operator force (low-passed) and x' the compliant
//!   velocity X_c'.
//! - Lecours, Mayer-St-Onge & Gosselin 2012 (ICRA'12, "Variable admittance control of a four-degree-of-
//!   freedom intelligent assist device"): the admittance model's own velocity and acceleration are the
//!   intention. Accelerating (x' x'' > 0) lowers the damping, decelerating raises it:
//!     c = c0 - alpha |x''|  if x' x'' > 0,   c = c0 + alpha |x''|  otherwise,   clamped,
//!   and optionally the mass follows the damping, m = m0 c / c0, so the time constant m / c of the
//!   response stays the one of the nominal admittance.
//!
//! c0 and m0 are admittance.damping and admittance.mass. The papers' experiments ran on their own
//! devices (a parallel manipulator, a 4-DOF overhead assist device); the constants here are chosen for
//! this system by the rules given with each parameter (docs/SIMULATION.md), and kept fixed: the
//! baselines are not tuned against the case-study metrics.

#include "sharc/parameters.hpp"
#include "sharc/types.hpp"

#include <cstdint>
#include <string_view>

namespace sharc {

//! Which admittance law drives Eq. 6.
enum class AdmittanceLaw : std::uint8_t {
  Constant,  //!< fixed M and D (the paper's Eq. 6)
  Duchaine,  //!< damping from the force derivative (Duchaine & Gosselin 2007)
  Lecours,   //!< damping (and mass) from the admittance's velocity and acceleration (Lecours et al. 2012)
};
[[nodiscard]] std::string_view to_string(AdmittanceLaw law) noexcept;
[[nodiscard]] bool admittance_law_from_string(std::string_view name, AdmittanceLaw& out) noexcept;

// name, type, default, unit, bounds, description
#define SHARC_DUCHAINE_PARAMETERS(P)                                                                        \
  P(alpha, double, 4.0, "s^2/m", at_least(0.0),                                                            \
    "c = c0 - alpha f' sgn(x'); 4 = (c0 - damping_min) / 50 N/s: a brisk push (10 N in 0.2 s) reaches the floor") \
  P(damping_min, double, 51.0, "N s/m", above(0.0),                                                        \
    "lower clamp of c; 51 = c0 / 5: a 10 N push then moves at 0.2 m/s, under the 0.25 m/s speed limit")    \
  P(damping_max, double, 510.0, "N s/m", above(0.0), "upper clamp of c; 510 = 2 c0: braking halves the speed") \
  P(force_rate_time_constant, double, 0.05, "s", above(0.0),                                               \
    "first-order low-pass on f' (corner 3 Hz: voluntary force changes pass, tremor at 8-12 Hz does not)")

struct DuchaineConfig {
  SHARC_PARAMETERS(SHARC_DUCHAINE_PARAMETERS)
};

// name, type, default, unit, bounds, description
#define SHARC_LECOURS_PARAMETERS(P)                                                                         \
  P(alpha, double, 200.0, "N s^3/m^2", at_least(0.0),                                                      \
    "c = c0 -/+ alpha |x''|; 200 ~ (c0 - damping_min) / 1 m/s^2, the autonomy's own acceleration limit")   \
  P(damping_min, double, 51.0, "N s/m", above(0.0), "lower clamp of c (c0 / 5, as for duchaine)")          \
  P(damping_max, double, 510.0, "N s/m", above(0.0), "upper clamp of c (2 c0, as for duchaine)")            \
  P(scale_mass, bool, true, "", finite(), "the mass follows the damping, m = m0 c / c0 (the paper's option)")

struct LecoursConfig {
  SHARC_PARAMETERS(SHARC_LECOURS_PARAMETERS)
};

//! Duchaine & Gosselin 2007 on one axis: c0 - alpha f' sgn(x'), clamped. `force_rate` [N/s] is the
//! (filtered) derivative of the operator force, `velocity` [m/s] the compliant velocity.
[[nodiscard]] double duchaine_damping(const DuchaineConfig& config, double c0, double force_rate,
                                      double velocity) noexcept;
//! Lecours et al. 2012 on one axis: c0 - alpha |x''| when accelerating (x' x'' > 0), else c0 + alpha |x''|,
//! clamped. `velocity` [m/s] and `acceleration` [m/s^2] are the admittance model's X_c' and X_c''.
[[nodiscard]] double lecours_damping(const LecoursConfig& config, double c0, double velocity,
                                     double acceleration) noexcept;

//! The per-cycle state of the selected law: the damping and mass Eq. 6 uses this cycle. Constant law:
//! always c0 and m0. noexcept and allocation-free after construction.
class VariableAdmittance {
 public:
  //! `mass`, `damping`: m0 and c0 per base axis (validated by AdmittanceConfig::validate).
  VariableAdmittance(AdmittanceLaw law, const DuchaineConfig& duchaine, const LecoursConfig& lecours,
                     const Vec3& mass, const Vec3& damping) noexcept;

  //! Back to c0, m0 and no force history (after a hold: the force the law saw is gone).
  void reset() noexcept;
  //! One cycle: the operator force F_t [N] and the compliant velocity X_c' [m/s] and acceleration
  //! X_c'' [m/s^2] of the previous step give this cycle's damping and mass.
  void update(double dt, const Vec3& force_base, const Vec3& velocity, const Vec3& acceleration) noexcept;
  //! Live change of m0 and c0 (validated by the caller); the constant law follows at its next update.
  void set_nominal(const Vec3& mass, const Vec3& damping) noexcept {
    mass_nominal_ = mass;
    damping_nominal_ = damping;
  }
  //! Live change of the laws' gains and clamps (validated by the caller).
  void set_gains(const DuchaineConfig& duchaine, const LecoursConfig& lecours) noexcept {
    duchaine_ = duchaine;
    lecours_ = lecours;
  }
  [[nodiscard]] const DuchaineConfig& duchaine() const noexcept { return duchaine_; }
  [[nodiscard]] const LecoursConfig& lecours() const noexcept { return lecours_; }
  [[nodiscard]] const Vec3& mass_nominal() const noexcept { return mass_nominal_; }
  [[nodiscard]] const Vec3& damping_nominal() const noexcept { return damping_nominal_; }
  //! Holds the mass of axis `i` at `mass` [kg] this cycle (the energy tank refusing an increase).
  void hold_mass(int i, double mass) noexcept { mass_[i] = mass; }

  [[nodiscard]] AdmittanceLaw law() const noexcept { return law_; }
  [[nodiscard]] const Vec3& damping() const noexcept { return damping_; }
  [[nodiscard]] const Vec3& mass() const noexcept { return mass_; }
  //! Filtered force derivative f' [N/s] (Duchaine), zero for the other laws.
  [[nodiscard]] const Vec3& force_rate() const noexcept { return force_rate_; }

 private:
  AdmittanceLaw law_;
  DuchaineConfig duchaine_;
  LecoursConfig lecours_;
  Vec3 mass_nominal_;
  Vec3 damping_nominal_;
  Vec3 mass_;
  Vec3 damping_;
  Vec3 force_previous_{Vec3::Zero()};
  Vec3 force_rate_{Vec3::Zero()};
  bool has_previous_ = false;
};

}  // namespace sharc
