#pragma once
//! The one exception the core throws, only while a configuration or model is validated.

#include <stdexcept>
#include <string>

namespace sharc {

//! A configuration or model value is invalid. `field()` names it as a dotted path
//! (`admittance.mass[1]`) so adapters can point the user at the offending key.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(std::string field, const std::string& what)
      : std::invalid_argument(field + ": " + what), field_(std::move(field)) {}
  [[nodiscard]] const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

}  // namespace sharc
