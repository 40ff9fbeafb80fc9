#pragma once
//! The one exception the core throws, only while a configuration or model is validated.

#include <stdexcept>
#include <string>
#include <utility>

namespace sharc {

//! A configuration or model value is invalid. `field()` names it as a dotted path
//! (`admittance.mass[1]`) so adapters can point the user at the offending key.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(std::string field, const std::string& what)
      : std::invalid_argument(field + ": " + what), field_(std::move(field)), message_(what) {}
  [[nodiscard]] const std::string& field() const noexcept { return field_; }
  //! What is wrong with the field ("must be > 0 [N]"); what() is "field: message".
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  std::string field_;
  std::string message_;
};

}  // namespace sharc
