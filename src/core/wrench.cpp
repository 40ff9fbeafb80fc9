#include "sharc/wrench.hpp"

#include "sharc/config_error.hpp"
#include "sharc/filters.hpp"

#include <cmath>
#include <string>

namespace sharc {

namespace {
void require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw ConfigError(field, what);
}
}  // namespace

void WrenchConfig::validate() const {
  require(sensor_to_tool.coeffs().allFinite() && std::abs(sensor_to_tool.norm() - 1.0) < 1e-6,
          "wrench.sensor_to_tool", "must be a unit quaternion");
  require(std::isfinite(tool_mass) && tool_mass >= 0.0, "wrench.tool_mass", "must be >= 0 [kg]");
  require(tool_cog_sensor.allFinite(), "wrench.tool_cog", "must be finite [m]");
  require(gravity_base.allFinite(), "wrench.gravity", "must be finite [m/s^2]");
  require(tare_samples >= 0 && tare_samples <= 1000000, "wrench.tare_samples", "must be in [0, 1e6]");
  require(std::isfinite(lowpass_cutoff) && lowpass_cutoff >= 0.0, "wrench.lowpass_cutoff",
          "must be >= 0 [Hz] (0 disables)");
  require(std::isfinite(force_deadband) && force_deadband >= 0.0, "wrench.force_deadband",
          "must be >= 0 [N]");
  require(std::isfinite(torque_deadband) && torque_deadband >= 0.0, "wrench.torque_deadband",
          "must be >= 0 [N m]");
}

WrenchPreprocessor::WrenchPreprocessor(const WrenchConfig& config) : config_(config) {
  config_.validate();
  config_.sensor_to_tool.normalize();
  reset();
}

void WrenchPreprocessor::reset() noexcept {
  bias_sensor_ = Wrench{};
  filter_primed_ = false;
  force_filtered_base_.setZero();
  torque_filtered_base_.setZero();
  request_tare();
}

void WrenchPreprocessor::request_tare() noexcept {
  tare_sum_ = Wrench{};
  tare_count_ = 0;
}

Wrench WrenchPreprocessor::update(double dt, const Wrench& wrench_sensor,
                                  const Quat& orientation_base_tool) noexcept {
  const Mat3 r_base_sensor = (orientation_base_tool * config_.sensor_to_tool).toRotationMatrix();

  // Tool weight seen by the sensor: f = m R^T g, tau = c x f (both in the sensor frame).
  const Vec3 gravity_force_sensor = r_base_sensor.transpose() * (config_.tool_mass * config_.gravity_base);
  Wrench w{wrench_sensor.force - gravity_force_sensor,
           wrench_sensor.torque - config_.tool_cog_sensor.cross(gravity_force_sensor)};

  if (taring()) {
    // The bias is what remains once the tool weight is removed, averaged over the tare window.
    tare_sum_.force += w.force;
    tare_sum_.torque += w.torque;
    ++tare_count_;
    if (!taring()) {
      bias_sensor_.force = tare_sum_.force / tare_count_;
      bias_sensor_.torque = tare_sum_.torque / tare_count_;
      filter_primed_ = false;
    }
    return Wrench{};
  }
  w.force -= bias_sensor_.force;
  w.torque -= bias_sensor_.torque;

  const Vec3 force_base = r_base_sensor * w.force;
  const Vec3 torque_base = r_base_sensor * w.torque;
  if (!filter_primed_) {
    force_filtered_base_ = force_base;
    torque_filtered_base_ = torque_base;
    filter_primed_ = true;
  } else {
    const double k = lowpass_gain(dt, config_.lowpass_cutoff);
    force_filtered_base_ += k * (force_base - force_filtered_base_);
    torque_filtered_base_ += k * (torque_base - torque_filtered_base_);
  }
  return Wrench{deadband(force_filtered_base_, config_.force_deadband),
                deadband(torque_filtered_base_, config_.torque_deadband)};
}

}  // namespace sharc
