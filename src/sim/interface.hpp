#pragma once
//! The robot's interface between the controller's command and the measured pose, behind any plant: a
//! driver that streams the command to the arm some time later, and a ripple of the arm while it moves.
//! Profile `none` is a direct connection; `iiwa_stack` is the real lab arm's (docs/SIMULATION.md).

#include "sharc/parameters.hpp"
#include "sim/plant.hpp"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace sharc::sim {

// name, type, default, unit, bounds, description
#define SHARC_INTERFACE_PARAMETERS(P)                                                                        \
  P(profile, std::string, "none", "", finite(),                                                             \
    "none (a direct connection), iiwa_stack (the real lab arm's figures) or custom (the keys below)")       \
  P(delay, double, 0.0, "s", in(0.0, 1.0), "the arm receives each command this much later")                \
  P(ripple_amplitude, Vec3, (Vec3::Zero()), "m", in(0.0, 0.05), "peak of the arm's ripple while it moves, per base axis") \
  P(ripple_frequency, double, 2.9, "Hz", above_to(0.0, 50.0), "of the ripple")                             \
  P(moving_speed, double, 0.005, "m/s", above(0.0), "the ripple runs while the arm's command is faster than this") \
  P(ripple_ramp_time, double, 0.1, "s", above(0.0), "the ripple fades in and out over this long")

struct InterfaceConfig {
  SHARC_PARAMETERS(SHARC_INTERFACE_PARAMETERS)

  //! Bounds, and a known profile name. Throws ConfigError naming the field.
  void validate() const;
  //! No delay and no ripple: the plant sees the command as it is.
  [[nodiscard]] bool direct() const noexcept { return delay == 0.0 && ripple_amplitude.isZero(); }
};

//! The section's name and description in the configuration document.
inline constexpr SectionInfo kInterfaceSection{
    "interface", "the simulated robot's interface between the command and the measured pose (sim only)"};

//! The named profiles, `none` first (also the document's `profile: custom` base).
[[nodiscard]] const std::vector<std::string>& interface_profiles();
//! The values of a named profile; std::invalid_argument listing the known ones otherwise.
[[nodiscard]] InterfaceConfig interface_profile(std::string_view name);

//! A plant behind the interface: commands reach `robot` `delay` later, with the ripple while moving.
//! The delay line is a ring of delay/period + 1 commands allocated once: command() and step() allocate
//! nothing. The delay counts steps of `period` [s], the loop's fixed step; command() holds the newest.
class InterfacePlant final : public Plant {
 public:
  InterfacePlant(std::unique_ptr<Plant> robot, const InterfaceConfig& config, double period);

  void reset(const Pose& start) override;
  void command(const Pose& pose, const Twist& twist) override {
    latest_ = Sample{pose, twist};
  }
  void step(double dt, const Wrench& hand_wrench_base) override;
  [[nodiscard]] Pose pose() const override { return robot_->pose(); }
  [[nodiscard]] Twist twist() const override { return robot_->twist(); }
  [[nodiscard]] Wrench sensed_wrench() const override { return robot_->sensed_wrench(); }
  [[nodiscard]] double time() const override { return robot_->time(); }

  [[nodiscard]] const InterfaceConfig& config() const noexcept { return config_; }
  [[nodiscard]] int delay_steps() const noexcept { return static_cast<int>(ring_.size()) - 1; }

 private:
  struct Sample {
    Pose pose{};
    Twist twist{};
  };
  std::unique_ptr<Plant> robot_;
  InterfaceConfig config_;
  std::vector<Sample> ring_;
  std::size_t next_ = 0;  //!< where the next command goes; it holds the one due now
  Sample latest_{};
  double clock_ = 0.0;    //!< [s] since reset
  double ripple_on_ = 0.0;  //!< the ripple's envelope, 0..1
};

//! `robot` behind `config`'s interface, or `robot` itself when the interface is direct (so a direct
//! interface is bit-identical to none).
[[nodiscard]] std::unique_ptr<Plant> behind_interface(std::unique_ptr<Plant> robot, const InterfaceConfig& config,
                                                      double period);

}  // namespace sharc::sim
