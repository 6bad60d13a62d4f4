#include "tcestd/estimators/touchpoint/trigger.hpp"

#include <cmath>
#include <numbers>

namespace tcestd::est {

TriggerOutput TouchpointTrigger::step(const TriggerInput& in) {
  namespace b = trigger_condition;
  std::uint16_t c = 0;
  const bool release = p_.mode == TriggerMode::kReleaseSlip;
  // Table 2.1, row by row. A NaN compares false, so a bad value never enables estimation.
  if (in.vehicle_speed_valid && in.vehicle_speed_mps > p_.min_vehicle_speed_mps)
    c |= b::kVehicleSpeed;
  if (in.actuator_valid && in.motor_voltage_v >= p_.motor_voltage_min_v &&
      in.motor_voltage_v <= p_.motor_voltage_max_v)
    c |= b::kMotorVoltage;
  if (in.actuator_valid && in.ball_velocity_mps >= p_.ball_velocity_min_mps &&
      in.ball_velocity_mps <= p_.ball_velocity_max_mps &&
      (!release || in.ball_velocity_mps <= -p_.min_release_speed_mps))
    c |= b::kBallVelocity;
  // The release slip tests the ball against the touchpoint the scheme holds now: x_c0 can lie
  // on either side of the real touchpoint, and a ball between the two is not on the spring.
  const bool against_estimate = release && std::isfinite(in.touchpoint_estimate_m);
  const double touchpoint = against_estimate ? in.touchpoint_estimate_m : in.nominal_touchpoint_m;
  const double beyond = release ? p_.ball_beyond_estimate_m : p_.ball_beyond_nominal_m;
  if (in.actuator_valid && in.ball_m > touchpoint + beyond) c |= b::kBallPosition;
  if (in.motor_brake_known && !in.motor_brake) c |= b::kMotorBrake;
  if (in.steering_known &&
      std::fabs(in.steering_angle_rad) * 180.0 / std::numbers::pi < p_.max_steering_angle_deg)
    c |= b::kCornering;
  if (in.vehicle_brake_known && !in.vehicle_brake) c |= b::kVehicleBrake;
  if (in.slip_valid && in.slip_rpm > p_.slip_min_rpm && in.slip_rpm < p_.slip_max_rpm)
    c |= b::kSlipSpeed;
  if (in.actuator_valid) c |= b::kActuatorInputs;
  const std::uint16_t table = b::kAll & ~b::kDwell;
  held_s_ = (c & table) == table ? held_s_ + in.dt_s : 0.0;
  // The dwell keeps the first samples after the conditions come true (the filters' and the
  // velocity estimate's transients) out of the estimate.
  if (held_s_ > p_.min_dwell_s - 1e-9) c |= b::kDwell;
  return TriggerOutput{c, c == b::kAll};
}

}  // namespace tcestd::est
