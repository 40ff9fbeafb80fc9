#pragma once
//! Passivity guard on the autonomous motion: an energy tank (Ferraguti et al., ICRA 2013 and IJRR 2015;
//! for time-varying admittance parameters Ferraguti et al. 2019 and Benzi & Secchi).
//!
//! Eq. 6 moves a virtual mass M under three forces: M X_c'' = F + F_a - D X_c', the operator's F, the
//! autonomy's F_a = M X_d'' + D X_d' - K (X_c - X_d) (what the motion generator and the Eq. 7 blends add
//! through X_d), and the damper; the safety envelope may then limit the result, which can only take
//! energy out. With S = 1/2 X_c'^T M X_c' the kinetic energy of the virtual mass and P_d >= 0 what the
//! damper and the envelope remove,
//!     S' = F.X_c' + F_a.X_c' - P_d + 1/2 X_c'^T M' X_c',
//! so the autonomy's work F_a.X_c' and a growing mass (M' > 0, the Lecours law) are the only sources of
//! energy. The tank pays for both and keeps a share sigma of the dissipation:
//!     T' = sigma P_d - F_a.X_c' - 1/2 X_c'^T M' X_c',
//! and (S + T)' = F.X_c' - (1 - sigma) P_d <= F.X_c': seen from the hand the controller is passive, it
//! never gives back more energy than it received plus the tank's initial level. Discretely the same
//! holds exactly with the step's mean velocity v_bar = (v_k + v_{k+1}) / 2 in place of X_c'
//! (1/2 M (v_{k+1}^2 - v_k^2) = dt M a_k . v_bar), P_d being whatever of M a_k . v_bar the hand and the
//! autonomy do not explain: the tank books the step that really happened, after the envelope.
//!
//! Once the tank is at or below fade_level the autonomy fades to passive through the Eq. 7 blend, and
//! stays passive until the tank is back above resume_level and the operator no longer pushes (the
//! operator's own motion refills it through the damping; resuming under a resisting hand would only
//! start the same push again). While depleted, the share of the autonomy's acceleration that the level
//! cannot pay for is cut, a last resort should the fade need more than the reserve; a mass increase the
//! level cannot pay for is refused (the mass is held). docs/SAFETY.md says what this guarantees and what
//! it does not.

#include "sharc/admittance.hpp"
#include "sharc/parameters.hpp"
#include "sharc/safety.hpp"
#include "sharc/types.hpp"
#include "sharc/variable_admittance.hpp"

#include <cstdint>

namespace sharc {

// name, type, default, unit, bounds, description
#define SHARC_TANK_PARAMETERS(P)                                                                             \
  P(enabled, bool, true, "", finite(),                                                                      \
    "fade the autonomy to passive when the tank is empty; false: only measured (docs/SAFETY.md)") \
  P(capacity, double, 6.25, "J", above(0.0),                                                                \
    "largest level; 6.25 = 1 s of the strongest guidance push (shared.yield_full 25 N) at the 0.25 m/s speed limit") \
  P(initial, double, 6.25, "J", at_least(0.0), "level at start and after reset()")                          \
  P(fade_level, double, 1.25, "J", at_least(0.0),                                                           \
    "at or below: depleted, the autonomy fades to passive; 1.25 = that push over one Eq. 7 fade (0.2 s)")   \
  P(resume_level, double, 2.5, "J", at_least(0.0), "a depleted tank lets the autonomy resume above this level ...") \
  P(resume_force, double, 2.0, "N", above(0.0),                                                            \
    "... once the operator's force is at most this (as safety.release_force): a person still resisting is not pushed again") \
  P(harvest, double, 1.0, "", in(0.0, 1.0), "share sigma of the admittance's dissipated power stored in the tank; 0 = a fixed budget that only a falling mass refills")

struct TankConfig {
  SHARC_PARAMETERS(SHARC_TANK_PARAMETERS)

  //! Bounds, and fade_level < resume_level <= capacity, initial <= capacity.
  void validate() const;
};

//! The tank's bookkeeping. noexcept and allocation-free after construction. The controller computes
//! each step's flows (dissipation, its own work, mass work) and books them once the step is taken.
class EnergyTank {
 public:
  explicit EnergyTank(const TankConfig& config) noexcept;

  //! Back to the initial level; depletion counts and the energy totals are kept (see reset_counters).
  void reset() noexcept;
  void reset_counters() noexcept;

  //! The flows of one step from v_k to v_{k+1}, with v_bar = (v_k + v_{k+1}) / 2.
  struct Flows {
    double dissipation = 0.0;  //!< -(M a - F - F_a) . v_bar [W]: what the damper (and the envelope) took out
    double control = 0.0;      //!< F_a . v_bar [W]: the autonomy's work on the virtual mass
    double mass_work = 0.0;    //!< 1/2 v_k^T (M_k - M_{k-1}) v_k [J]: energy a mass change creates
  };
  //! The level after one step's flows, before the capacity limit [J]. A share sigma of a positive
  //! dissipation is kept; should the damper and the envelope together have added energy, all of it is paid.
  [[nodiscard]] double level_after(double dt, const Flows& f) const noexcept {
    const double kept = f.dissipation > 0.0 ? config_.harvest * f.dissipation : f.dissipation;
    return level_ + dt * (kept - f.control) - f.mass_work;
  }
  //! Adds one cycle's flows; the level stays at most `capacity` (the excess is dissipated). Updates the
  //! depletion state (enabled tanks only): depleted at or below fade_level, until the level is above
  //! resume_level while `operator_force` [N] is at most resume_force.
  void integrate(double dt, const Flows& f, double operator_force) noexcept;

  [[nodiscard]] bool enabled() const noexcept { return config_.enabled; }
  [[nodiscard]] double level() const noexcept { return level_; }
  [[nodiscard]] bool depleted() const noexcept { return depleted_; }
  //! Transitions into the depleted state since construction or reset_counters().
  [[nodiscard]] std::uint64_t depletions() const noexcept { return depletions_; }
  //! Net work the controller did on the virtual mass, sum of F_c . v_bar dt [J].
  [[nodiscard]] double control_work() const noexcept { return control_work_; }
  //! Energy that did not fit below the capacity [J].
  [[nodiscard]] double spilled() const noexcept { return spilled_; }
  [[nodiscard]] const TankConfig& config() const noexcept { return config_; }

 private:
  TankConfig config_;
  double level_ = 0.0;
  bool depleted_ = false;
  std::uint64_t depletions_ = 0;
  double control_work_ = 0.0;
  double spilled_ = 0.0;
};

//! The controller's passivity stage around the tank: it admits what the level can pay for before the
//! step (a mass increase, the autonomy's share of the acceleration) and books the step the envelope
//! took. noexcept and allocation-free after construction.
class PassivityGuard {
 public:
  PassivityGuard(const TankConfig& config, const Vec3& nominal_mass) noexcept
      : tank_(config), mass_previous_(nominal_mass) {}

  //! Back to the initial level and the nominal mass; counters and port energy are kept.
  void reset(const Vec3& nominal_mass) noexcept {
    tank_.reset();
    mass_previous_ = nominal_mass;
  }
  void reset_counters() noexcept {
    tank_.reset_counters();
    port_energy_ = 0.0;
  }
  //! A hold: the law starts again from the nominal mass, which creates no energy.
  void forget_mass(const Vec3& nominal_mass) noexcept { mass_previous_ = nominal_mass; }

  //! Admit, before Eq. 6: refuses a mass increase of `law` the level cannot pay for (the mass is held).
  //! Returns the work of the mass change let through [J], at least 0 (0 without the tank).
  [[nodiscard]] double admit_mass(VariableAdmittance& law, const Vec3& velocity) noexcept;

  struct Admitted {
    Vec3 acceleration{Vec3::Zero()};    //!< the request, with the autonomy cut to its admitted share
    Vec3 autonomy_force{Vec3::Zero()};  //!< F_a = M X_d'' + D X_d' - K (X_c - X_d), times that share [N]
  };
  //! Admit, after Eq. 6: of `request` (for the mass `mass`, `mass_work` already admitted), the share of
  //! `autonomy` (the acceleration X_d adds, F_a / M) the level can pay for over the envelope's step.
  [[nodiscard]] Admitted admit_autonomy(const SafetyConfig& safety, const CompliantState& state, const Vec3& mass,
                                        double mass_work, const Vec3& request, const Vec3& autonomy,
                                        const Vec3& force_base, double dt) const noexcept;
  //! Book: the flows of the step the envelope took from `velocity_before` to `after`.
  void book(double dt, const Vec3& velocity_before, const CompliantState& after, const Vec3& mass,
            const Vec3& force_base, const Vec3& autonomy_force) noexcept;

  [[nodiscard]] const EnergyTank& tank() const noexcept { return tank_; }
  //! Net energy the robot gave the operator's hand since reset_counters(), -sum F . v_bar dt [J].
  [[nodiscard]] double port_energy() const noexcept { return port_energy_; }

 private:
  //! The flows of the step from `v_before` to `v_after` with acceleration `a` under `force_base`, the
  //! autonomy having asked for `autonomy_force`.
  [[nodiscard]] EnergyTank::Flows step_flows(const Vec3& mass, const Vec3& v_before, const Vec3& v_after,
                                             const Vec3& a, const Vec3& force_base,
                                             const Vec3& autonomy_force) const noexcept;
  //! While depleted: the share in [0, 1] of `autonomy` that keeps the level non-negative over this step,
  //! given the rest of the request `operator_part`.
  [[nodiscard]] double admissible_share(const SafetyConfig& safety, const CompliantState& state, const Vec3& mass,
                                        const Vec3& operator_part, const Vec3& autonomy, const Vec3& force_base,
                                        double dt) const noexcept;

  EnergyTank tank_;
  Vec3 mass_previous_{Vec3::Zero()};  //!< M of the previous booked step, for the energy a mass change creates
  double port_energy_ = 0.0;
};

}  // namespace sharc
