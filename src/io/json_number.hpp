#pragma once
//! A number for a JSON report: finite values as they are, NaN and infinities as null (JSON has no
//! NaN; a statistic with nothing to compute from reads "null", not a made-up 0).

#include <nlohmann/json.hpp>

#include <cmath>

namespace sharc::io {

[[nodiscard]] inline nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace sharc::io
