// What the estimators receive each tick: one sample per input role, already in SI units,
// with its validity. The estimators never read a clock; time comes in with the snapshot.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace tcestd::est {

/// Input signal roles (architecture.md). The numeric value is the bit index in stale masks.
enum class Role : std::uint8_t {
  kWheelSpeedFl,       ///< rad/s
  kWheelSpeedFr,       ///< rad/s
  kWheelSpeedRl,       ///< rad/s
  kWheelSpeedRr,       ///< rad/s
  kAccelX,             ///< m/s^2, measured (includes grade, eq. 4.8)
  kMotorVoltage,       ///< V, clutch actuator motor
  kCamPosition,        ///< V, cam position sensor output
  kEngineTorque,       ///< N*m
  kTorqueRatio,        ///< 1, engine to transmission output (gear * converter)
  kGear,               ///< 1, engaged gear number (ratio from the configured table)
  kTirePressureFront,  ///< Pa
  kTirePressureRear,   ///< Pa
  kBrakeSwitch,        ///< 1 (0 or 1)
  kSteeringAngle,      ///< rad
  kYawRate,            ///< rad/s
  kMotorBrake,         ///< 1 (actuator motor brake engaged)
  /// m, desired ball position x_b (the clutch displacement request of 1.2); control mode only
  kClutchPositionRequest,
  /// Pa, one TPMS sensor per wheel; an axle's pressure is the mean of its valid wheels
  /// (else the axle roles above)
  kTirePressureFl,
  kTirePressureFr,
  kTirePressureRl,
  kTirePressureRr,
  /// 1 while the transmission shifts (the TCM's shift-in-progress bit)
  kShiftInProgress,
  /// 1 while traction control (or stability control) acts on engine or brakes
  kTractionControl,
  /// rad/s, the engine (converter pump) speed
  kEngineSpeed,
  /// rad/s, the converter's turbine speed (the transmission input shaft)
  kTurbineSpeed,
  /// 1 while the converter's lock-up clutch is engaged (TR = 1)
  kConverterLocked,
  kCount
};

inline constexpr std::size_t kRoleCount = static_cast<std::size_t>(Role::kCount);

/// Configuration and CSV name of each role, in Role order.
inline constexpr std::array<std::string_view, kRoleCount> kRoleNames = {"wheel_speed_fl",
                                                                        "wheel_speed_fr",
                                                                        "wheel_speed_rl",
                                                                        "wheel_speed_rr",
                                                                        "accel_x",
                                                                        "motor_voltage",
                                                                        "cam_position",
                                                                        "engine_torque",
                                                                        "torque_ratio",
                                                                        "gear",
                                                                        "tire_pressure_front",
                                                                        "tire_pressure_rear",
                                                                        "brake_switch",
                                                                        "steering_angle",
                                                                        "yaw_rate",
                                                                        "motor_brake",
                                                                        "clutch_position_request",
                                                                        "tire_pressure_fl",
                                                                        "tire_pressure_fr",
                                                                        "tire_pressure_rl",
                                                                        "tire_pressure_rr",
                                                                        "shift_in_progress",
                                                                        "traction_control_active",
                                                                        "engine_speed",
                                                                        "turbine_speed",
                                                                        "converter_locked"};

struct Sample {
  double value = 0.0;  ///< SI unit of the role
  bool valid = false;  ///< received, not older than its timeout, inside its range
};

struct Snapshot {
  std::int64_t time_ns = 0;  ///< tick time (log time in replay, monotonic live)
  std::array<Sample, kRoleCount> in{};

  const Sample& operator[](Role r) const { return in[static_cast<std::size_t>(r)]; }
  Sample& operator[](Role r) { return in[static_cast<std::size_t>(r)]; }
};

}  // namespace tcestd::est
