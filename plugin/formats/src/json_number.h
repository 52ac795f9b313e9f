#pragma once
// Internal to the formats library: how every JSON it writes spells a number.

#include <cmath>
#include <nlohmann/json.hpp>

namespace bigrasp::plugin::internal {

/// `v`, or null when it is NaN or infinite: JSON has neither.
inline nlohmann::ordered_json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace bigrasp::plugin::internal
