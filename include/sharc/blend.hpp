#pragma once
//! Eq. 7, smooth switching: after a switch at t = 0 the velocity command is
//! v(t) = v_new(t) + e^{-t/gamma} (v_old(0) - v_new(0)). The paper prints e^{1/gamma}; the decaying form
//! is the one of its source (Lippiello et al. 2016) and the only one that ends the transition.

#include "sharc/types.hpp"

#include <cmath>

namespace sharc {

class SwitchBlender {
 public:
  explicit SwitchBlender(double gamma) noexcept : gamma_(gamma) {}

  //! Starts a transition: `v_command_before` is the last velocity commanded, `v_new` the new mode's
  //! velocity at this instant. Called on every mode switch, including during a transition.
  void start(const Vec3& v_command_before, const Vec3& v_new) noexcept {
    offset_ = v_command_before - v_new;
    elapsed_ = 0.0;
  }

  //! Adds the vanishing term to the new mode's velocity and its derivative to the acceleration.
  void apply(double dt, Vec3& velocity, Vec3& acceleration) noexcept {
    if (gamma_ <= 0.0) return;
    const double decay = std::exp(-elapsed_ / gamma_);
    velocity += decay * offset_;
    acceleration -= (decay / gamma_) * offset_;
    elapsed_ += dt;
  }

  void reset() noexcept { offset_.setZero(); elapsed_ = 0.0; }
  [[nodiscard]] double gamma() const noexcept { return gamma_; }

 private:
  double gamma_;
  Vec3 offset_{Vec3::Zero()};
  double elapsed_ = 0.0;
};

}  // namespace sharc
