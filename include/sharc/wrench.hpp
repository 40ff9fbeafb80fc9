#pragma once
//! Wrench preprocessing: sensor frame -> base frame, taring, tool gravity compensation, low-pass,
//! deadband. The order follows the physics: bias and tool weight are properties of the sensor reading,
//! so they are removed in the sensor frame; filtering and deadband act on the operator's force.

#include "sharc/types.hpp"

namespace sharc {

struct WrenchConfig {
  //! Rotation from the sensor frame to the end-effector (flange/tool) frame, as a unit quaternion.
  Quat sensor_to_tool{Quat::Identity()};
  //! Tool mass below the sensor (handle, gripper) [kg]; 0 disables gravity compensation.
  double tool_mass = 0.0;
  //! Tool centre of gravity in the sensor frame [m].
  Vec3 tool_cog_sensor{Vec3::Zero()};
  //! Gravity in the base frame [m/s^2].
  Vec3 gravity_base{0.0, 0.0, -9.81};
  //! Samples averaged to estimate the sensor bias at start (and on request); 0 disables taring.
  int tare_samples = 0;
  //! Cutoff of the first-order low-pass on force and torque [Hz]; 0 disables it.
  double lowpass_cutoff = 0.0;
  //! Radial deadband on the force [N] and on the torque [N m].
  double force_deadband = 0.0;
  double torque_deadband = 0.0;

  //! Throws ConfigError naming the bad field.
  void validate() const;
};

//! Stateful preprocessing stage. `update()` is noexcept and allocation-free.
class WrenchPreprocessor {
 public:
  explicit WrenchPreprocessor(const WrenchConfig& config);

  //! Processes one raw sensor reading. `orientation_base_tool` is the measured end-effector orientation.
  //! Returns the operator wrench in the base frame (after deadband). While taring, returns zero.
  Wrench update(double dt, const Wrench& wrench_sensor, const Quat& orientation_base_tool) noexcept;

  //! Starts a new bias estimate over the next `tare_samples` readings.
  void request_tare() noexcept;
  [[nodiscard]] bool taring() const noexcept { return tare_count_ < config_.tare_samples; }
  //! Force after bias and gravity removal and low-pass, before the deadband, base frame [N].
  [[nodiscard]] const Vec3& force_filtered_base() const noexcept { return force_filtered_base_; }
  [[nodiscard]] const Wrench& bias_sensor() const noexcept { return bias_sensor_; }
  void reset() noexcept;

 private:
  WrenchConfig config_;
  Wrench bias_sensor_{};
  Wrench tare_sum_{};
  int tare_count_ = 0;
  bool filter_primed_ = false;
  Vec3 force_filtered_base_{Vec3::Zero()};
  Vec3 torque_filtered_base_{Vec3::Zero()};
};

}  // namespace sharc
