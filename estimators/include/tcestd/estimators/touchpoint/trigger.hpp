// The touchpoint estimation trigger of Table 2.1: estimation is enabled only while every
// condition holds; outside it the last estimate is held (and marked held, not invalid).
// Two readings of the table (docs/touchpoint.md "Where the trigger fires"): the table as
// written (kTable, the baseline), and the release slip (kReleaseSlip): the ball moving back
// faster than a threshold, and beyond the current estimate rather than the nominal x_c0.
#pragma once

#include <cstdint>
#include <limits>

namespace tcestd::est {

/// Bits of TriggerOutput::conditions, a state rather than health: one per row of Table 2.1,
/// set while it holds, and two conditions beyond the table (kActuatorInputs, kDwell).
namespace trigger_condition {
inline constexpr std::uint16_t kVehicleSpeed = 1u << 0;    ///< v > v_0
inline constexpr std::uint16_t kMotorVoltage = 1u << 1;    ///< u in [u_0, 0]
inline constexpr std::uint16_t kBallVelocity = 1u << 2;    ///< v_b in [v_b0, 0] (release: < -v_r)
inline constexpr std::uint16_t kBallPosition = 1u << 3;    ///< x_p > x_c0 (release: > x_ct_hat)
inline constexpr std::uint16_t kMotorBrake = 1u << 4;      ///< B_m = 0
inline constexpr std::uint16_t kCornering = 1u << 5;       ///< C_v < w_0
inline constexpr std::uint16_t kVehicleBrake = 1u << 6;    ///< B_v = 0
inline constexpr std::uint16_t kSlipSpeed = 1u << 7;       ///< Delta_l < Delta rpm < Delta_u
inline constexpr std::uint16_t kActuatorInputs = 1u << 8;  ///< motor voltage and cam valid
inline constexpr std::uint16_t kDwell = 1u << 9;           ///< all of the above for min_dwell_s
inline constexpr std::uint16_t kAll = (1u << 10) - 1u;
}  // namespace trigger_condition

/// Which reading of Table 2.1 the trigger applies.
enum class TriggerMode : std::uint8_t {
  kTable,        ///< the rows as written: v_b in [v_b0, 0] (a still ball admitted), x_p > x_c0
  kReleaseSlip,  ///< v_b in [v_b0, -v_r] (the ball moving back), x_p > x_ct_hat + margin
};

struct TriggerParams {
  TriggerMode mode = TriggerMode::kTable;  ///< the text's table unless configured
  double min_vehicle_speed_mps = 2.0;      ///< (m/s) v_0 of Table 2.1; assumed
  double motor_voltage_min_v = -12.0;      ///< (V) u_0 of Table 2.1; assumed
  double motor_voltage_max_v = 0.0;        ///< (V) upper end, 0 in Table 2.1
  double ball_velocity_min_mps = -5.0e-3;  ///< (m/s) v_b0 of Table 2.1; assumed
  double ball_velocity_max_mps = 0.0;      ///< (m/s) upper end, 0 in Table 2.1
  double ball_beyond_nominal_m = 0.0;      ///< (m) x_p > x_c0 + this; 0 in Table 2.1
  double max_steering_angle_deg = 10.0;    ///< (deg) w_0 of Table 2.1; assumed
  double slip_min_rpm = 5.0;               ///< (rpm) Delta_l of Table 2.1; assumed
  double slip_max_rpm = 300.0;             ///< (rpm) Delta_u of Table 2.1; assumed
  double min_dwell_s = 0.05;  ///< (s) all conditions held this long first; not in Table 2.1
  /// (m/s) release slip: the ball moves back faster than this (v_b <= -this); below it the
  /// cam is still and the load says nothing about x_ct (a hold under stiction). Assumed.
  double min_release_speed_mps = 2.0e-5;
  /// (m) release slip: x_p > x_ct_hat + this, x_ct_hat the scheme's current estimate. Assumed.
  double ball_beyond_estimate_m = 0.0;
};

struct TriggerInput {
  double vehicle_speed_mps = 0.0;
  bool vehicle_speed_valid = false;
  double motor_voltage_v = 0.0;
  double ball_velocity_mps = 0.0;
  double ball_m = 0.0;
  bool actuator_valid = false;  ///< motor voltage and cam position valid
  double nominal_touchpoint_m = 0.0;
  /// (m) the scheme's current estimate x_ct_hat (release slip; NaN: x_c0 is used)
  double touchpoint_estimate_m = std::numeric_limits<double>::quiet_NaN();
  bool motor_brake = false;       ///< engaged
  bool motor_brake_known = true;  ///< false: configured but stale (condition fails)
  double steering_angle_rad = 0.0;
  bool steering_known = true;  ///< false: configured but stale (condition fails)
  bool vehicle_brake = false;
  bool vehicle_brake_known = true;
  double slip_rpm = 0.0;
  bool slip_valid = false;
  double dt_s = 0.01;  ///< tick period
};

struct TriggerOutput {
  std::uint16_t conditions = 0;  ///< trigger_condition set for each that holds
  bool active = false;           ///< every condition holds (estimation enabled)
};

class TouchpointTrigger {
 public:
  using Params = TriggerParams;
  explicit TouchpointTrigger(const Params& p) : p_(p) {}
  TriggerOutput step(const TriggerInput& in);
  void reset() { held_s_ = 0.0; }
  const Params& params() const { return p_; }

 private:
  Params p_;
  double held_s_ = 0.0;
};

}  // namespace tcestd::est
