// The driveline stages of the Pipeline (Chapters 4-5): tire radii, acceleration phase, radius
// compensation (CTM-2), clutch state, slip compensation (CTM-3), vehicle speed, the
// transmission output torque and the propeller-shaft torques from the selected model.
#include "tcestd/estimators/pipeline.hpp"

#include <cmath>
#include <numbers>

namespace tcestd::est {

double Pipeline::transmission_output_torque(const Snapshot& s, double w_r, bool rear_wheels,
                                            bool& valid, bool& from_converter) const {
  valid = false;
  from_converter = false;
  const Sample& te = s[Role::kEngineTorque];
  if (!te.valid) return kNan;
  const DrivelineParams& d = p_.driveline;
  // Prefer a reported torque ratio; otherwise the engaged gear through the configured table,
  // times the converter's TR(SR) where the characteristic is configured and SR is known.
  const Sample& ratio = s[Role::kTorqueRatio];
  if (ratio.valid) {
    valid = true;
    return d.engine_torque_scale * te.value * ratio.value;
  }
  const Sample& gear = s[Role::kGear];
  if (!gear.valid) return kNan;
  const long g = std::lround(gear.value);
  if (g < 1 || g > d.gear_count) return kNan;
  const double gear_ratio = d.gear_ratios[static_cast<std::size_t>(g)];
  valid = true;
  double tr = 1.0;
  if (d.converter.points > 0) {
    const Sample& locked = s[Role::kConverterLocked];
    const Sample& engine = s[Role::kEngineSpeed];
    const Sample& turbine = s[Role::kTurbineSpeed];
    // The turbine speed from the bus, else from the transmission output: the rear propeller
    // shaft (w_r i_rd) times the gear's ratio.
    const bool turbine_known = turbine.valid || rear_wheels;
    const double w_t =
        turbine.valid ? turbine.value : w_r * p_.vehicle.rear_diff_ratio * gear_ratio;
    if (locked.valid && locked.value > 0.5) {
      from_converter = true;
    } else if (engine.valid && turbine_known) {
      tr = converter_torque_ratio(d.converter, engine.value, w_t, false);
      from_converter = true;
    }
  }
  return d.engine_torque_scale * te.value * tr * gear_ratio;
}

// One axle's tire pressure for (4.16): the mean of its two wheels' sensors when both are
// valid, the one valid wheel's when the other is missing (a sensor fault or a wheel without a
// TPMS frame yet; the two tires of an axle run at about the same pressure), else the axle's
// own signal (tire_pressure_front/_rear), whose invalidity sends (4.16) to the nominal value.
Sample Pipeline::axle_pressure(const Snapshot& s, Role left, Role right, Role axle) {
  const Sample& l = s[left];
  const Sample& r = s[right];
  if (l.valid && r.valid) return Sample{0.5 * (l.value + r.value), true};
  if (l.valid) return l;
  if (r.valid) return r;
  return s[axle];
}

void Pipeline::tire_radius_stage(const Snapshot& s, DrivelineTick& d, Outputs& out) {
  // An axle's pressure from its wheels' TPMS sensors where the bus has them.
  const Sample p_front =
      axle_pressure(s, Role::kTirePressureFl, Role::kTirePressureFr, Role::kTirePressureFront);
  const Sample p_rear =
      axle_pressure(s, Role::kTirePressureRl, Role::kTirePressureRr, Role::kTirePressureRear);
  d.radius = tire_.step(TireRadiusInput{p_front.value, p_front.valid, p_rear.value, p_rear.valid});
  if (d.radius.front_from_nominal || d.radius.rear_from_nominal)
    out.health |= output_health::kRadiusFromNominalPressure;
}

void Pipeline::acceleration_phase_stage(const Snapshot& s, DrivelineTick& d, Outputs& out) {
  const Sample& ax = s[Role::kAccelX];
  if (!ax.valid) out.health |= output_health::kAccelMissing;
  const Sample& brake = s[Role::kBrakeSwitch];
  d.phase =
      accel_.step(AccelPhaseInput{s.time_ns, ax.value, ax.valid, brake.valid && brake.value > 0.5});
  out.accelerating = d.phase.accelerating;
}

void Pipeline::radius_compensation_stage(const Snapshot& s, DrivelineTick& d, Outputs& out) {
  const Sample& ax = s[Role::kAccelX];
  d.rc = RadiusCompensationOutput{d.radius.r_ef_m, d.radius.r_er_m, d.radius.valid};
  if (p_.torque.model != TorqueModel::kCtm1 && d.radius.valid)
    d.rc = radius_comp_.step(d.radius.r_ef_m, d.radius.r_er_m, ax.value,
                             d.phase.accelerating && d.phase.valid);
  d.radius_ok = d.radius.valid && d.rc.valid;
  if (d.radius_ok) {
    out.r_ef_m = d.rc.r_efc_m;
    out.r_er_m = d.rc.r_erc_m;
    out.valid_bits |= output_valid::kTireRadius;
  }
}

void Pipeline::clutch_state_stage(const Snapshot& s, DrivelineTick& d, Outputs& out) {
  d.wheels = s[Role::kWheelSpeedFl].valid && s[Role::kWheelSpeedFr].valid &&
             s[Role::kWheelSpeedRl].valid && s[Role::kWheelSpeedRr].valid;
  if (!d.wheels) out.health |= output_health::kWheelSpeedMissing;
  d.w_f = 0.5 * (s[Role::kWheelSpeedFl].value + s[Role::kWheelSpeedFr].value);
  d.w_r = 0.5 * (s[Role::kWheelSpeedRl].value + s[Role::kWheelSpeedRr].value);
  const Sample& cam = s[Role::kCamPosition];
  if (!cam.valid) out.health |= output_health::kActuatorSignalMissing;
  if (d.wheels) {
    d.clutch =
        clutch_.step(ClutchStateInput{d.w_f, d.w_r, cam.value, cam.valid, touchpoint_cam_v_});
    out.slip_rpm = d.clutch.slip_rpm;
    out.clutch_state = d.clutch.state;
    if (d.clutch.valid) out.valid_bits |= output_valid::kSlipSpeed | output_valid::kClutchState;
  } else {
    clutch_.reset();
  }
}

void Pipeline::slip_compensation_stage(const Snapshot& s, DrivelineTick& d) {
  constexpr double kRpmToRadps = 2.0 * std::numbers::pi / 60.0;
  const TorqueModel model = p_.torque.model;
  if ((model == TorqueModel::kCtm3 || model == TorqueModel::kEkfUi) && d.wheels)
    d.slip = slip_comp_.step(SlipCompensationInput{s.time_ns, d.clutch.slip_rpm * kRpmToRadps,
                                                   d.rc.r_efc_m, d.clutch.state});
  else
    slip_comp_.reset();
}

void Pipeline::vehicle_speed_stage(const Snapshot& s, DrivelineTick& d, Outputs& out) {
  const Sample& ax = s[Role::kAccelX];
  d.speed = speed_.step(VehicleSpeedInput{d.rc.r_efc_m * d.w_f + d.slip.delta_v_f_mps,
                                          d.rc.r_erc_m * d.w_r, ax.value,
                                          d.wheels && d.radius_ok && ax.valid, s.time_ns});
  if (d.speed.valid) {
    out.v_mps = d.speed.v_current_mps;
    out.valid_bits |= output_valid::kVehicleSpeed;
  } else if (d.wheels && ax.valid) {
    out.health |= output_health::kBelowMinSpeed;
  }
}

void Pipeline::transmission_torque_stage(const Snapshot& s, DrivelineTick& d, Outputs& out) const {
  bool tr_from_converter = false;
  const bool rear_wheels = s[Role::kWheelSpeedRl].valid && s[Role::kWheelSpeedRr].valid;
  d.t_to = transmission_output_torque(s, d.w_r, rear_wheels, d.t_to_valid, tr_from_converter);
  if (tr_from_converter) out.health |= output_health::kConverterFromCharacteristic;
}

void Pipeline::front_torque_stage(const Snapshot& s, DrivelineTick& d, Outputs& out) {
  if (p_.torque.model == TorqueModel::kEkfUi)
    ekf_ui_torque(s, d, out);
  else
    ctm_torque(s, d);
  if (d.t_f_valid) {
    out.t_f_nm = d.t_f;
    out.t_f_sd_nm = d.t_f_sd;
    out.valid_bits |= output_valid::kFrontTorque;
  }
  last_clutch_ = d.wheels ? d.clutch.state : ClutchState::kUnknown;
}

void Pipeline::ekf_ui_torque(const Snapshot& s, DrivelineTick& d, Outputs& out) {
  const bool engaged =
      d.clutch.state == ClutchState::kOvertaken || d.clutch.state == ClutchState::kSlip;
  EkfUiInput in;
  in.time_ns = s.time_ns;
  in.w_f_radps = d.w_f;
  in.w_r_radps = d.w_r;
  in.v_mps = d.speed.v_mps;
  in.known = ekf_ui::KnownInputs{d.t_to, d.slip.slip_radps, d.rc.r_efc_m, d.rc.r_erc_m};
  in.measurements_valid = d.wheels && d.radius_ok && d.speed.valid;
  in.t_to_valid = d.t_to_valid;
  in.active = engaged && d.phase.accelerating && d.speed.valid &&
              d.speed.v_mps >= p_.torque.ekf_min_speed_mps;
  in.reinit = engaged && last_clutch_ == ClutchState::kOpen;
  if (d.clutch.state == ClutchState::kOpen && d.wheels) {
    // Fig. 4.3 step 1: an open clutch transmits nothing; the filter restarts on engagement.
    ekf_.reset();
    d.t_f = 0.0;
    d.t_f_sd = 0.0;
    d.t_f_valid = true;
    return;
  }
  const EkfUiOutput e = ekf_.step(in);
  out.ekf_ui_health = e.health;
  out.torque_meas = e.meas;
  if (e.valid) {
    d.t_f = e.t_f_nm;
    d.t_f_sd = e.t_f_sd_nm;
    d.t_f_valid = true;
  }
  if (e.health & ekf_ui_health::kInactive) out.health |= output_health::kTorqueInactive;
  if (e.health & ekf_ui_health::kSpeedRejected) out.health |= output_health::kTorqueSpeedRejected;
  if (e.health & ekf_ui_health::kInitialized) out.health |= output_health::kTorqueReinitialized;
  if (e.health & (ekf_ui_health::kCovarianceClamped | ekf_ui_health::kStateFloored |
                  ekf_ui_health::kNumericalReset))
    out.health |= output_health::kTorqueNumericalGuard;
  if (e.health & ekf_ui_health::kRejectedInput) out.health |= output_health::kTorqueRejectedInput;
}

// CTM-1 (4.2)-(4.4); CTM-2 with the radius of (4.18); CTM-3 with (4.22)-(4.26).
void Pipeline::ctm_torque(const Snapshot& s, DrivelineTick& d) {
  const CtmOutput torque =
      ctm_.step(CtmInput{s.time_ns, d.w_f, d.rc.r_efc_m, d.speed.v_mps, d.slip.delta_v_f_mps,
                         d.wheels && d.radius_ok && d.speed.valid, d.clutch.state});
  if (torque.valid) {
    d.t_f = torque.t_f_nm;
    d.t_f_valid = true;
  }
}

void Pipeline::rear_torque_stage(const DrivelineTick& d, Outputs& out) {
  if (d.t_to_valid) {
    out.t_to_nm = d.t_to;
    if (d.t_f_valid) {
      out.t_r_nm = d.t_to - d.t_f;
      out.valid_bits |= output_valid::kRearTorque;
    }
  } else {
    out.health |= output_health::kTransmissionTorqueMissing;
  }
}

}  // namespace tcestd::est
