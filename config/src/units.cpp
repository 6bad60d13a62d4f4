#include "tcestd/config/units.hpp"

#include <array>
#include <numbers>

namespace tcestd::config {
namespace {

struct Entry {
  std::string_view name;
  UnitConversion conv;
};

constexpr double kPi = std::numbers::pi;

// Written out rather than parsed: the set of units seen in real DBC files is small, and an
// explicit table makes a typo an error instead of a silent misreading.
constexpr std::array kUnits = {
    Entry{"", {Dimension::kDimensionless, 1.0, 0.0}},
    Entry{"1", {Dimension::kDimensionless, 1.0, 0.0}},
    Entry{"-", {Dimension::kDimensionless, 1.0, 0.0}},
    Entry{"ratio", {Dimension::kDimensionless, 1.0, 0.0}},
    Entry{"%", {Dimension::kDimensionless, 0.01, 0.0}},
    Entry{"rad/s", {Dimension::kAngularVelocity, 1.0, 0.0}},
    Entry{"rpm", {Dimension::kAngularVelocity, 2.0 * kPi / 60.0, 0.0}},
    Entry{"1/min", {Dimension::kAngularVelocity, 2.0 * kPi / 60.0, 0.0}},
    Entry{"deg/s", {Dimension::kAngularVelocity, kPi / 180.0, 0.0}},
    Entry{"m/s^2", {Dimension::kAcceleration, 1.0, 0.0}},
    Entry{"m/s2", {Dimension::kAcceleration, 1.0, 0.0}},
    Entry{"m/s\xC2\xB2", {Dimension::kAcceleration, 1.0, 0.0}},  // m/s²
    Entry{"g", {Dimension::kAcceleration, 9.80665, 0.0}},
    Entry{"Nm", {Dimension::kTorque, 1.0, 0.0}},
    Entry{"N.m", {Dimension::kTorque, 1.0, 0.0}},
    Entry{"N*m", {Dimension::kTorque, 1.0, 0.0}},
    Entry{"N\xC2\xB7m", {Dimension::kTorque, 1.0, 0.0}},  // N·m
    Entry{"kNm", {Dimension::kTorque, 1000.0, 0.0}},
    Entry{"V", {Dimension::kVoltage, 1.0, 0.0}},
    Entry{"mV", {Dimension::kVoltage, 1e-3, 0.0}},
    Entry{"Pa", {Dimension::kPressure, 1.0, 0.0}},
    Entry{"kPa", {Dimension::kPressure, 1e3, 0.0}},
    Entry{"mbar", {Dimension::kPressure, 100.0, 0.0}},
    Entry{"bar", {Dimension::kPressure, 1e5, 0.0}},
    Entry{"psi", {Dimension::kPressure, 6894.757293168, 0.0}},
    Entry{"rad", {Dimension::kAngle, 1.0, 0.0}},
    Entry{"deg", {Dimension::kAngle, kPi / 180.0, 0.0}},
    Entry{"\xC2\xB0", {Dimension::kAngle, kPi / 180.0, 0.0}},  // °
    Entry{"m/s", {Dimension::kSpeed, 1.0, 0.0}},
    Entry{"km/h", {Dimension::kSpeed, 1.0 / 3.6, 0.0}},
    Entry{"kph", {Dimension::kSpeed, 1.0 / 3.6, 0.0}},
    Entry{"mph", {Dimension::kSpeed, 0.44704, 0.0}},
    Entry{"m", {Dimension::kLength, 1.0, 0.0}},
    Entry{"mm", {Dimension::kLength, 1e-3, 0.0}},
    Entry{"um", {Dimension::kLength, 1e-6, 0.0}},
    Entry{"\xC2\xB5m", {Dimension::kLength, 1e-6, 0.0}},  // µm
};

}  // namespace

std::optional<UnitConversion> lookup_unit(std::string_view unit) {
  for (const Entry& e : kUnits)
    if (e.name == unit) return e.conv;
  return std::nullopt;
}

std::string_view dimension_name(Dimension d) {
  switch (d) {
    case Dimension::kDimensionless:
      return "dimensionless (\"1\", \"\", \"%\")";
    case Dimension::kAngularVelocity:
      return "angular velocity (rad/s, rpm, deg/s)";
    case Dimension::kAcceleration:
      return "acceleration (m/s^2, g)";
    case Dimension::kTorque:
      return "torque (Nm, kNm)";
    case Dimension::kVoltage:
      return "voltage (V, mV)";
    case Dimension::kPressure:
      return "pressure (Pa, kPa, bar, psi)";
    case Dimension::kAngle:
      return "angle (rad, deg)";
    case Dimension::kSpeed:
      return "speed (m/s, km/h, mph)";
    case Dimension::kLength:
      return "length (m, mm, um)";
  }
  return "?";
}

}  // namespace tcestd::config
