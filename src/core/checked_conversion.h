// Checked conversion of floating-point values to integers.
//
// static_cast from a double that is NaN, infinite or outside the target type is undefined
// behaviour (in practice INT64_MIN: "need at least 2 samples, got -9223372036854775807"). Every
// double -> integer conversion of a computed count (samples, points, grid sizes) goes through
// IntegerInRange, and the caller turns nullopt into an InputError naming the key or a
// ContractError.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "core/input_error.h"

namespace frlq {

/// `value` as an integer when it is finite, integral (round or floor it first) and within
/// [lowest, highest]; nullopt otherwise. Never undefined behaviour.
inline std::optional<std::int64_t> IntegerInRange(double value, std::int64_t lowest,
                                                  std::int64_t highest) {
  // Comparisons in double: every |int64| <= 2^53 is exact, and the bounds used for counts are
  // far below that; values beyond +-2^63 fail the test before any cast.
  if (!std::isfinite(value) || value != std::floor(value)) return std::nullopt;
  if (value < static_cast<double>(lowest) || value > static_cast<double>(highest)) {
    return std::nullopt;
  }
  if (value >= 9.2233720368547758e18 || value < -9.2233720368547758e18) return std::nullopt;
  return static_cast<std::int64_t>(value);
}

/// IntegerInRange for counts whose inputs were validated earlier (a config loader names the key):
/// throws ContractError naming `what` and the value instead of casting out of range.
inline std::int64_t CheckedInteger(double value, std::int64_t lowest, std::int64_t highest,
                                   const std::string& what) {
  const std::optional<std::int64_t> result = IntegerInRange(value, lowest, highest);
  if (!result) {
    throw ContractError(what + " = " + std::to_string(value) + ": expected an integer in [" +
                        std::to_string(lowest) + ", " + std::to_string(highest) + "]");
  }
  return *result;
}

}  // namespace frlq
