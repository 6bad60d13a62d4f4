#include "tcestd/estimators/pipeline.hpp"

#include <cmath>

namespace tcestd::est {

Pipeline::Pipeline(const Params& p)
    : p_(p), tire_(p.tire), speed_(p.speed), clutch_(p.clutch), ctm1_(p.ctm1),
      touchpoint_(p.touchpoint) {}

void Pipeline::reset() {
  tire_.reset();
  speed_.reset();
  clutch_.reset();
  ctm1_.reset();
  touchpoint_.reset();
}

double Pipeline::transmission_output_torque(const Snapshot& s, bool& valid) const {
  valid = false;
  const Sample& te = s[Role::kEngineTorque];
  if (!te.valid) return kNan;
  // Prefer a reported torque ratio; otherwise the engaged gear through the configured table.
  const Sample& ratio = s[Role::kTorqueRatio];
  if (ratio.valid) {
    valid = true;
    return te.value * ratio.value;
  }
  const Sample& gear = s[Role::kGear];
  if (gear.valid) {
    const long g = std::lround(gear.value);
    if (g >= 1 && g <= p_.driveline.gear_count) {
      valid = true;
      return te.value * p_.driveline.gear_ratios[static_cast<std::size_t>(g)];
    }
  }
  return kNan;
}

Outputs Pipeline::step(const Snapshot& s) {
  Outputs out;
  out.time_ns = s.time_ns;
  for (std::size_t r = 0; r < kRoleCount; ++r)
    if ((p_.configured_inputs >> r & 1u) && !s.in[r].valid) out.stale_inputs |= 1u << r;
  out.status_bits |= status::kTouchpointNotEstimated | status::kMuNotEstimated;

  // Stage 1: effective tire radii from pressure, eqs. (4.12)-(4.17).
  const TireRadiusOutput radius = tire_.step(
      TireRadiusInput{s[Role::kTirePressureFront].value, s[Role::kTirePressureFront].valid,
                      s[Role::kTirePressureRear].value, s[Role::kTirePressureRear].valid});
  if (radius.front_from_nominal || radius.rear_from_nominal)
    out.status_bits |= status::kRadiusFromNominalPressure;
  if (radius.valid) {
    out.r_ef_m = radius.r_ef_m;
    out.r_er_m = radius.r_er_m;
    out.valid_bits |= valid::kTireRadius;
  }

  // Stage 2: axle speeds (bicycle model) and vehicle speed, eq. (4.11).
  const bool wheels = s[Role::kWheelSpeedFl].valid && s[Role::kWheelSpeedFr].valid &&
                      s[Role::kWheelSpeedRl].valid && s[Role::kWheelSpeedRr].valid;
  if (!wheels) out.status_bits |= status::kWheelSpeedMissing;
  if (!s[Role::kAccelX].valid) out.status_bits |= status::kAccelMissing;
  const double w_f = 0.5 * (s[Role::kWheelSpeedFl].value + s[Role::kWheelSpeedFr].value);
  const double w_r = 0.5 * (s[Role::kWheelSpeedRl].value + s[Role::kWheelSpeedRr].value);
  const VehicleSpeedOutput speed = speed_.step(
      VehicleSpeedInput{radius.r_ef_m * w_f, radius.r_er_m * w_r, s[Role::kAccelX].value,
                        wheels && radius.valid && s[Role::kAccelX].valid});
  if (speed.valid) {
    out.v_mps = speed.v_mps;
    out.valid_bits |= valid::kVehicleSpeed;
  } else if (wheels && s[Role::kAccelX].valid) {
    out.status_bits |= status::kBelowMinSpeed;
  }

  // Stage 3: clutch state, eqs. (4.20)-(4.21).
  const Sample& cam = s[Role::kCamPosition];
  if (!cam.valid) out.status_bits |= status::kActuatorSignalMissing;
  ClutchStateOutput clutch{};
  if (wheels) {
    clutch = clutch_.step(ClutchStateInput{w_f, w_r, cam.value, cam.valid});
    out.slip_rpm = clutch.slip_rpm;
    out.clutch_state = clutch.state;
    if (std::isfinite(clutch.slip_rpm)) out.valid_bits |= valid::kSlipSpeed;
    if (clutch.state != ClutchState::kUnknown) out.valid_bits |= valid::kClutchState;
  } else {
    clutch_.reset();
  }

  // Stage 4: front propeller-shaft torque, CTM-1 (4.2)-(4.4).
  const Ctm1Output torque = ctm1_.step(Ctm1Input{s.time_ns, w_f, radius.r_ef_m, speed.v_mps,
                                                 wheels && radius.valid && speed.valid,
                                                 clutch.state});
  if (torque.valid) {
    out.t_f_nm = torque.t_f_nm;
    out.valid_bits |= valid::kFrontTorque;
  }

  // Stage 5: rear propeller-shaft torque from the known transmission output torque.
  bool t_to_valid = false;
  const double t_to = transmission_output_torque(s, t_to_valid);
  if (t_to_valid) {
    out.t_to_nm = t_to;
    if (torque.valid) {
      out.t_r_nm = t_to - torque.t_f_nm;
      out.valid_bits |= valid::kRearTorque;
    }
  } else {
    out.status_bits |= status::kTransmissionTorqueMissing;
  }

  touchpoint_stage(s, out);
  return out;
}

// Touchpoint stage (Ch. 2-3): runs after the driveline stages because Table 2.1 reads the
// vehicle speed and the clutch slip speed they publish.
void Pipeline::touchpoint_stage(const Snapshot& s, Outputs& out) {
  const auto configured = [this](Role r) {
    return (p_.configured_inputs >> static_cast<unsigned>(r) & 1u) != 0;
  };
  TouchpointStageInput in;
  in.time_ns = s.time_ns;
  in.motor_voltage = s[Role::kMotorVoltage];
  in.cam_position = s[Role::kCamPosition];
  in.motor_brake = s[Role::kMotorBrake];
  in.motor_brake_configured = configured(Role::kMotorBrake);
  in.steering_angle = s[Role::kSteeringAngle];
  in.steering_configured = configured(Role::kSteeringAngle);
  in.brake_switch = s[Role::kBrakeSwitch];
  in.brake_configured = configured(Role::kBrakeSwitch);
  in.vehicle_speed_mps = out.v_mps;
  in.vehicle_speed_valid = (out.valid_bits & valid::kVehicleSpeed) != 0;
  in.slip_rpm = out.slip_rpm;
  in.slip_valid = (out.valid_bits & valid::kSlipSpeed) != 0;
  const TouchpointStageOutput tp = touchpoint_.step(in);
  out.tp_trigger = tp.trigger;
  out.tp_flags = tp.flags;
  if (tp.valid) {
    out.x_ct_m = tp.x_ct_m;
    out.x_0_m = tp.x_0_m;
    out.x_ct_v = tp.x_ct_v;
    out.x_ct_sd_m = tp.sd_m;
    out.valid_bits |= valid::kTouchpoint;
    out.status_bits &= static_cast<std::uint16_t>(~status::kTouchpointNotEstimated);
  }
}

}  // namespace tcestd::est
