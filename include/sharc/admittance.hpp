#pragma once
//! Admittance (Eq. 2, discretised as Eq. 6): the compliant pose X_c follows the desired motion X_d
//! and yields to the operator force through a virtual mass-damper(-spring).

#include "sharc/parameters.hpp"
#include "sharc/types.hpp"
#include "sharc/variable_admittance.hpp"

namespace sharc {

// name, type, default, unit, bounds, description
#define SHARC_ADMITTANCE_PARAMETERS(P)                                                                   \
  P(mass, Vec3, (Vec3(10.0, 10.0, 10.0)), "kg", above(0.0), "virtual mass M per base axis (authors: 10)") \
  P(damping, Vec3, (Vec3(255.0, 255.0, 255.0)), "N s/m", above(0.0),                                    \
    "virtual damping D per base axis (authors: 255); free-motion speed = F / D; 0 would leave a released robot coasting") \
  P(stiffness, Vec3, Vec3::Zero(), "N/m", at_least(0.0), "virtual stiffness K per base axis; 0 for co-manipulation (Sec. 3)") \
  P(rotation_enabled, AxisFlags, (AxisFlags{false, false, false}), "", finite(),                          \
    "rotational admittance per tool axis, driven by the measured torque; a disabled axis holds")        \
  P(rotational_inertia, Vec3, (Vec3(1.0, 1.0, 1.0)), "kg m^2", above(0.0), "rotational inertia per tool axis (authors: 1)") \
  P(rotational_damping, Vec3, (Vec3(50.0, 50.0, 50.0)), "N m s/rad", at_least(0.0),                      \
    "rotational damping per tool axis (authors: 50)")                                                  \
  P(law, AdmittanceLaw, AdmittanceLaw::Constant, "", finite(),                                            \
    "constant: M and D fixed (Eq. 6); duchaine / lecours: the variable-admittance baselines (docs/SIMULATION.md)")

struct AdmittanceConfig {
  SHARC_PARAMETERS(SHARC_ADMITTANCE_PARAMETERS)
  DuchaineConfig duchaine{};
  LecoursConfig lecours{};

  template <class Self, class Visitor>
  static void visit_sections(Self& self, Visitor&& visitor) {
    visitor.section(SectionInfo{"duchaine", "law duchaine: damping from the force derivative (Duchaine & Gosselin 2007)"},
                    self.duchaine);
    visitor.section(SectionInfo{"lecours", "law lecours: damping and mass from velocity and acceleration (Lecours et al. 2012)"},
                    self.lecours);
  }

  //! Bounds, and the discretisation's limit D tau / M < 1 at the control period `period` [s], for every
  //! damping and mass the selected law can reach.
  void validate(double period) const;
};

//! Desired motion fed to the admittance at one cycle (output of the motion generator, Eq. 3-5).
struct DesiredMotion {
  Vec3 position{Vec3::Zero()};      //!< X_d [m]
  Vec3 velocity{Vec3::Zero()};      //!< X_d' [m/s]
  Vec3 acceleration{Vec3::Zero()};  //!< X_d'' [m/s^2]
};

//! Compliant state X_c, X_c', X_c'' (translation) and the orientation with its angular velocity.
struct CompliantState {
  Vec3 position{Vec3::Zero()};
  Vec3 velocity{Vec3::Zero()};
  Vec3 acceleration{Vec3::Zero()};
  Quat orientation{Quat::Identity()};
  Vec3 angular_velocity{Vec3::Zero()};  //!< base frame [rad/s]
};

//! Eq. 6 (with the optional stiffness of Eq. 2): X_c'' = X_d'' + (F - D (X_c' - X_d') - K (X_c - X_d)) / M.
//! Pure: returns the acceleration the law asks for; the caller limits and integrates it.
[[nodiscard]] Vec3 admittance_acceleration(const AdmittanceConfig& config, const CompliantState& state,
                                           const DesiredMotion& desired, const Vec3& force_base) noexcept;
//! The same with this cycle's mass [kg] and damping [N s/m] per axis (a variable-admittance law's).
[[nodiscard]] Vec3 admittance_acceleration(const Vec3& mass, const Vec3& damping, const Vec3& stiffness,
                                           const CompliantState& state, const DesiredMotion& desired,
                                           const Vec3& force_base) noexcept;

//! Rotational admittance J w' + D_o w = tau per enabled tool axis; returns the angular acceleration in
//! the base frame. Disabled axes get the acceleration that brings their velocity to zero this cycle.
[[nodiscard]] Vec3 rotational_acceleration(const AdmittanceConfig& config, const CompliantState& state,
                                           const Vec3& torque_base, double dt) noexcept;

//! Integrates the orientation by the base-frame angular velocity over dt (exponential map).
[[nodiscard]] Quat integrate_orientation(const Quat& q, const Vec3& omega_base, double dt) noexcept;

}  // namespace sharc
