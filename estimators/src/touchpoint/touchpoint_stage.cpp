#include "tcestd/estimators/touchpoint/touchpoint_stage.hpp"

#include <cmath>

namespace tcestd::est {

namespace {

// The values both schemes take from the stage's Params, configured once (the actuator, its
// friction, the period and the touchpoint's bounds and start).
template <class SchemeParams>
SchemeParams with_stage_values(SchemeParams s, const TouchpointParams& p) {
  s.actuator = p.actuator;
  s.friction = p.friction;
  s.period_s = p.period_s;
  s.touchpoint_min_m = p.touchpoint_min_m;
  s.touchpoint_max_m = p.touchpoint_max_m;
  s.initial_touchpoint_m = p.initial_touchpoint_m;
  return s;
}

}  // namespace

AdaptiveParams TouchpointStage::adaptive_params(const Params& p) {
  return with_stage_values(p.adaptive, p);
}

BacksteppingParams TouchpointStage::backstepping_params(const Params& p) {
  return with_stage_values(p.backstepping, p);
}

double TouchpointStage::start_touchpoint_m(const Params& p) {
  return std::isfinite(p.initial_touchpoint_m) ? p.initial_touchpoint_m
                                               : p.actuator.nominal_touchpoint_m;
}

DirectParams TouchpointStage::direct_params(const Params& p) {
  DirectParams d = p.direct;
  d.nominal_touchpoint_m = start_touchpoint_m(p);
  d.period_s = p.period_s;
  return d;
}

TouchpointStage::TouchpointStage(const Params& p)
    : p_(p),
      model_(p.actuator),
      trigger_(p.trigger),
      adaptive_(adaptive_params(p)),
      backstepping_(backstepping_params(p)),
      direct_(direct_params(p)),
      clock_(p.period_s) {
  estimate_m_ = start_touchpoint_m(p);
  vel_alpha_ =
      p.velocity_filter_tau_s > 0.0 ? 1.0 - std::exp(-p.period_s / p.velocity_filter_tau_s) : 1.0;
}

void TouchpointStage::reset() {
  trigger_.reset();
  adaptive_.reset();
  backstepping_.reset();
  direct_.reset();
  clock_.reset();
  ball_vel_ = 0.0;
  estimate_m_ = start_touchpoint_m(p_);
}

void TouchpointStage::control_step(const TouchpointStageInput& in, double theta1, bool inputs_ok,
                                   bool adapted, TouchpointStageOutput& out) {
  // Control mode, Ch. 3: the law (3.15)-(3.16) computes the voltage for the next period from
  // x_1 (the cam angle through the reduction), x_2 by the same difference the Euler model (3.5)
  // uses, x_3 from the scheme's current observer, and the reference r: the position request
  // through the inverse cam (2.7) and the reduction, low-pass filtered (3.4.1) because it is
  // the present request, not a three-step preview. theta-hat is the one step() just adapted
  // (under Table 2.1), so the law itself does not adapt a second time.
  if (!inputs_ok) out.command_health |= command_health::kActuatorStale;
  const bool request_ok = in.position_request.valid && std::isfinite(in.position_request.value);
  if (!request_ok) out.command_health |= command_health::kRequestStale;
  if (adapted) out.command_health |= command_health::kAdapting;
  // inputs_ok includes "contiguous": then theta1_prev_ is the previous tick's angle.
  const double x2 = (theta1 - theta1_prev_) / p_.period_s;
  theta1_prev_ = theta1;
  if (!inputs_ok || !request_ok) {
    // A clear refusal: no command from stale inputs (and the law's own history restarts).
    BacksteppingControlInput refuse;
    refuse.adapt = false;  // step() adapts; the law only computes
    backstepping_.control(refuse);
    return;
  }
  const double r = model_.motor_angle_rad(model_.cam_angle_at_ball_rad(in.position_request.value));
  const BacksteppingControlOutput c = backstepping_.control(BacksteppingControlInput{
      in.time_ns, theta1, x2, backstepping_.x3_at_last_step(), r, false, false, true});
  if (c.refused || !std::isfinite(c.u_v)) {
    out.command_health |= command_health::kNotFinite;
    return;
  }
  out.command_v = c.u_v;
  out.command_health |= command_health::kIssued;
  if (c.saturated) out.command_health |= command_health::kSaturated;
}

TouchpointStageOutput TouchpointStage::step(const TouchpointStageInput& in) {
  TouchpointStageOutput out;
  if (p_.scheme == TouchpointScheme::kOff) return out;

  // Cam volts to angles and ball position, eqs. (2.3), (2.6)-(2.7); the calibration is
  // configuration (actuator.cam_sensor_*).
  const bool actuator_ok = in.motor_voltage.valid && in.cam_position.valid &&
                           std::isfinite(in.motor_voltage.value) &&
                           std::isfinite(in.cam_position.value);
  const double theta2 = model_.cam_angle_rad(in.cam_position.value);
  const double theta1 = model_.motor_angle_rad(theta2);
  const double ball = model_.ball_m(theta2);
  // A tick not one period after the last valid one (a gap, an early tick, the first) restarts
  // the velocity filter, and the schemes' filters at the next tick (docs/touchpoint.md
  // "Ticks and gaps").
  TickSpacing spacing = TickSpacing::kFirst;
  if (actuator_ok) {
    spacing = clock_.step(in.time_ns);
    if (spacing == TickSpacing::kPeriod) {
      ball_vel_ += vel_alpha_ * ((ball - ball_prev_) / p_.period_s - ball_vel_);
    } else {
      ball_vel_ = 0.0;
    }
    ball_prev_ = ball;
  } else {
    clock_.reset();
  }
  const bool contiguous = spacing == TickSpacing::kPeriod;
  if (spacing == TickSpacing::kGap) out.health |= touchpoint_health::kGap;
  const bool inputs_ok = actuator_ok && contiguous;
  out.ball_m = actuator_ok ? ball : out.ball_m;
  out.ball_velocity_mps = inputs_ok ? ball_vel_ : out.ball_velocity_mps;

  // Table 2.1.
  TriggerInput ti;
  ti.vehicle_speed_mps = in.vehicle_speed_mps;
  ti.vehicle_speed_valid = in.vehicle_speed_valid;
  ti.motor_voltage_v = in.motor_voltage.value;
  ti.ball_velocity_mps = ball_vel_;
  ti.ball_m = ball;
  ti.actuator_valid = inputs_ok;
  ti.nominal_touchpoint_m = p_.actuator.nominal_touchpoint_m;
  ti.touchpoint_estimate_m = estimate_m_;
  // A role the vehicle does not provide drops its condition; one provided but stale fails it.
  ti.motor_brake = in.motor_brake_configured && in.motor_brake.value > 0.5;
  ti.motor_brake_known = !in.motor_brake_configured || in.motor_brake.valid;
  ti.steering_angle_rad = in.steering_configured ? in.steering_angle.value : 0.0;
  ti.steering_known = !in.steering_configured || in.steering_angle.valid;
  ti.vehicle_brake = in.brake_configured && in.brake_switch.value > 0.5;
  ti.vehicle_brake_known = !in.brake_configured || in.brake_switch.valid;
  ti.slip_rpm = in.slip_rpm;
  ti.slip_valid = in.slip_valid;
  ti.dt_s = p_.period_s;
  const TriggerOutput trig = trigger_.step(ti);
  out.trigger_conditions = trig.conditions;

  bool valid = false, converged = false, at_bound = false;
  double x_ct = std::numeric_limits<double>::quiet_NaN(),
         sd = std::numeric_limits<double>::quiet_NaN();
  const double motor_speed = ball_vel_ / model_.ball_per_motor_rad_at_m(theta2);
  switch (p_.scheme) {
    case TouchpointScheme::kAdaptive: {
      const AdaptiveOutput a =
          adaptive_.step(AdaptiveInput{in.time_ns, in.motor_voltage.value, theta1, motor_speed,
                                       ball, ball_vel_, trig.active, inputs_ok});
      valid = a.valid;
      converged = a.converged;
      at_bound = a.at_bound;
      x_ct = a.x_ct_m;
      sd = a.sd_m;
      break;
    }
    case TouchpointScheme::kBackstepping: {
      const BacksteppingOutput b = backstepping_.step(BacksteppingInput{
          in.time_ns, in.motor_voltage.value, theta1, ball, trig.active, inputs_ok});
      valid = b.valid;
      converged = b.converged;
      at_bound = b.at_bound;
      x_ct = b.x_ct_m;
      sd = b.sd_m;
      if (p_.control) control_step(in, theta1, inputs_ok, b.adapted, out);
      break;
    }
    case TouchpointScheme::kDirect: {
      const DirectOutput d =
          direct_.step(DirectInput{in.time_ns, ball, ball_vel_, inputs_ok, in.slip_rpm,
                                   in.slip_valid, in.vehicle_speed_mps, in.vehicle_speed_valid});
      valid = d.valid;
      converged = d.valid;
      x_ct = d.x_ct_m;
      break;
    }
    case TouchpointScheme::kOff:
      break;
  }
  // The direct method has its own window instead of Table 2.1: "active" is its search.
  const bool active = p_.scheme == TouchpointScheme::kDirect ? false : trig.active;
  if (active) out.health |= touchpoint_health::kActive;
  if (valid && !active) out.health |= touchpoint_health::kHeld;
  if (converged) out.health |= touchpoint_health::kConverged;
  if (at_bound) out.health |= touchpoint_health::kAtBound;
  if (!inputs_ok) out.health |= touchpoint_health::kRejectedInput;
  if (!valid && std::isfinite(x_ct)) {
    // No convergence yet: the scheme's own value is published as the prior, flagged. It is the
    // start value (initial_touchpoint_m, x_c0, or the learned state's) moved by whatever
    // updates were made, with the SD the scheme reports for it: the bound range / sqrt(12)
    // shrinking with the updates (docs/touchpoint.md "Health"). The direct method reports no
    // SD; its prior, x_c0 until the first detection, gets the same bound range / sqrt(12).
    out.health |= touchpoint_health::kPrior;
    if (!std::isfinite(sd)) sd = (p_.touchpoint_max_m - p_.touchpoint_min_m) / std::sqrt(12.0);
    valid = true;
  }
  out.valid = valid;
  if (std::isfinite(x_ct)) estimate_m_ = x_ct;
  if (valid) {
    out.x_ct_m = x_ct;
    out.x_0_m = x_ct - p_.actuator.nominal_touchpoint_m;  // eq. (2.8)
    out.x_ct_v = model_.cam_volts(model_.cam_angle_at_ball_rad(x_ct));
    out.sd_m = sd;
  }
  return out;
}

}  // namespace tcestd::est
