// Units a configuration or DBC file may state, and their conversion to SI.
#pragma once

#include <optional>
#include <string_view>

namespace tcestd::config {

enum class Dimension {
  kDimensionless,
  kAngularVelocity,
  kAcceleration,
  kTorque,
  kVoltage,
  kPressure,
  kAngle,
  kSpeed,
  kLength
};

struct UnitConversion {
  Dimension dimension;
  double scale;  ///< si = value * scale + offset
  double offset;
};

/// Conversion of a unit name such as "rad/s", "rpm", "m/s^2", "Nm", "kPa", "psi", "deg".
std::optional<UnitConversion> lookup_unit(std::string_view unit);

std::string_view dimension_name(Dimension d);

}  // namespace tcestd::config
