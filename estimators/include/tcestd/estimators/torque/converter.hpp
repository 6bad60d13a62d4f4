// The torque converter's characteristic (docs/torque.md, "The converter characteristic"):
// the torque ratio TR = turbine torque / pump torque against the speed ratio
// SR = turbine speed / engine speed, as the converter's maker draws it. With the gear's ratio it
// gives the transmission's torque ratio where the bus has no torque-ratio signal.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace tcestd::est {

inline constexpr std::size_t kMaxConverterPoints = 16;

/// vehicle.converter: TR at increasing SR in [0, 1], each TR >= 1; points == 0: no converter
/// characteristic is configured.
struct ConverterParams {
  std::array<double, kMaxConverterPoints> speed_ratio{};
  std::array<double, kMaxConverterPoints> torque_ratio{};
  std::uint8_t points = 0;
  /// (rad/s) below this engine speed the engine is not running (no torque to multiply) and the
  /// speed ratio is undefined: TR = 1
  double min_engine_speed_radps = 10.0;
};

/// TR(SR) by linear interpolation between the points, clamped to the first and last point's
/// TR outside them; 1 at SR >= 1 (the turbine drives the pump: a fluid coupling).
double converter_torque_ratio(const ConverterParams& p, double speed_ratio);

/// TR from the engine and turbine speeds (rad/s), 1 when the lock-up clutch is engaged or the
/// engine is below min_engine_speed_radps.
double converter_torque_ratio(const ConverterParams& p, double engine_radps, double turbine_radps,
                              bool locked);

}  // namespace tcestd::est
