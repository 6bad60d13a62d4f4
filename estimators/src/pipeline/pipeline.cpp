#include "tcestd/estimators/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tcestd::est {

Pipeline::Pipeline(const Params& p)
    : p_(p),
      tire_(p.tire),
      accel_(p.accel),
      radius_comp_(p.radius_comp),
      speed_(p.speed),
      clutch_(p.clutch),
      slip_comp_(p.slip_comp),
      ctm1_(p.ctm1),
      ekf_(p.ekf),
      touchpoint_(p.touchpoint),
      mu_(p.friction.direct),
      table_(p.friction.table),
      fusion_([&p] {
        TorqueFusionParams f = p.friction.fusion;
        f.min_normal_force_n = p.friction.direct.min_normal_force_n;
        return f;
      }()) {}

void Pipeline::reset() {
  tire_.reset();
  accel_.reset();
  radius_comp_.reset();
  speed_.reset();
  clutch_.reset();
  slip_comp_.reset();
  ctm1_.reset();
  ekf_.reset();
  last_clutch_ = ClutchState::kUnknown;
  touchpoint_cam_v_ = kNan;
  touchpoint_.reset();
  mu_.reset();
  table_.reset();
  fusion_.reset();
  engagements_ = 0;
  learned_this_phase_ = false;
  ball_valid_ = false;
}

PipelineLearnedState Pipeline::learned_state() const {
  return PipelineLearnedState{touchpoint_.learned_state(),
                              table_.state(),
                              engagements_,
                              fusion_.mean_square_disagreement(),
                              touchpoint_.backstepping_learned_state(),
                              true};
}

bool Pipeline::set_learned_state(const PipelineLearnedState& s) {
  // Check everything before changing anything: never a partial restore.
  AdaptiveTable probe(p_.friction.table);
  if (s.has_table && !probe.set_state(s.table)) return false;
  const bool fusion_saved = !std::isnan(s.fusion_mean_square_nm2);  // NaN: a schema-1 file
  TorqueFusion fusion_probe(fusion_.params());
  if (fusion_saved && !fusion_probe.set_mean_square_disagreement(s.fusion_mean_square_nm2))
    return false;
  const bool backstepping_saved = s.has_touchpoint && s.has_backstepping;
  if (p_.touchpoint.scheme == TouchpointScheme::kAdaptive && s.has_touchpoint &&
      !touchpoint_.set_learned_state(s.touchpoint))
    return false;
  if (p_.touchpoint.scheme == TouchpointScheme::kBackstepping && backstepping_saved) {
    DeadbeatBackstepping probe_bs(TouchpointStage::backstepping_params(p_.touchpoint));
    if (!probe_bs.set_learned_state(s.backstepping)) return false;
  }
  if (s.has_table)
    table_.set_state(s.table);
  else
    table_.reset();  // the configured prior
  if (p_.touchpoint.scheme == TouchpointScheme::kBackstepping && backstepping_saved)
    touchpoint_.set_backstepping_learned_state(s.backstepping);
  if (fusion_saved)
    fusion_.set_mean_square_disagreement(s.fusion_mean_square_nm2);
  else
    fusion_.reset();  // the fusion's configured prior
  engagements_ = s.has_table ? s.engagements : 0;
  return true;
}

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
    const double w_t = turbine.valid ? turbine.value : w_r * p_.clutch.rear_diff_ratio * gear_ratio;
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

Outputs Pipeline::step(const Snapshot& s) {
  Outputs out;
  out.time_ns = s.time_ns;
  for (std::size_t r = 0; r < kRoleCount; ++r)
    if ((p_.configured_inputs >> r & 1u) && !s.in[r].valid) out.stale_inputs |= 1u << r;
  out.status_bits |= status::kTouchpointNotEstimated | status::kMuNotEstimated;
  // A shift or a traction-control intervention, where the bus says so.
  const auto active = [&s](Role r) { return s[r].valid && s[r].value > 0.5; };
  if (active(Role::kShiftInProgress) || active(Role::kTractionControl))
    out.status_bits |= status::kTorqueDisturbed;
  const TorqueModel model = p_.torque.model;

  // Stage 1: effective tire radii from pressure, eqs. (4.12)-(4.17), an axle's pressure from
  // its wheels' TPMS sensors where the bus has them.
  const Sample p_front =
      axle_pressure(s, Role::kTirePressureFl, Role::kTirePressureFr, Role::kTirePressureFront);
  const Sample p_rear =
      axle_pressure(s, Role::kTirePressureRl, Role::kTirePressureRr, Role::kTirePressureRear);
  const TireRadiusOutput radius =
      tire_.step(TireRadiusInput{p_front.value, p_front.valid, p_rear.value, p_rear.valid});
  if (radius.front_from_nominal || radius.rear_from_nominal)
    out.status_bits |= status::kRadiusFromNominalPressure;

  // Stage 2: acceleration phase, the "accelerating" of (4.18) and the estimators' window.
  const Sample& ax = s[Role::kAccelX];
  if (!ax.valid) out.status_bits |= status::kAccelMissing;
  const Sample& brake = s[Role::kBrakeSwitch];
  const AccelPhaseOutput phase =
      accel_.step(AccelPhaseInput{s.time_ns, ax.value, ax.valid, brake.valid && brake.value > 0.5});
  out.accelerating = phase.accelerating;

  // Stage 3: compensated radii (4.18)-(4.19) for CTM-2, CTM-3 and the EKF-UI's (5.13).
  RadiusCompensationOutput rc{radius.r_ef_m, radius.r_er_m, radius.valid};
  if (model != TorqueModel::kCtm1 && radius.valid)
    rc = radius_comp_.step(radius.r_ef_m, radius.r_er_m, ax.value, phase.accelerating && ax.valid);
  const bool radius_ok = radius.valid && rc.valid;
  if (radius_ok) {
    out.r_ef_m = rc.r_efc_m;
    out.r_er_m = rc.r_erc_m;
    out.valid_bits |= valid::kTireRadius;
  }

  // Stage 4: axle speeds (bicycle model) and clutch state, eqs. (4.20)-(4.21).
  const bool wheels = s[Role::kWheelSpeedFl].valid && s[Role::kWheelSpeedFr].valid &&
                      s[Role::kWheelSpeedRl].valid && s[Role::kWheelSpeedRr].valid;
  if (!wheels) out.status_bits |= status::kWheelSpeedMissing;
  const double w_f = 0.5 * (s[Role::kWheelSpeedFl].value + s[Role::kWheelSpeedFr].value);
  const double w_r = 0.5 * (s[Role::kWheelSpeedRl].value + s[Role::kWheelSpeedRr].value);
  const Sample& cam = s[Role::kCamPosition];
  if (!cam.valid) out.status_bits |= status::kActuatorSignalMissing;
  ClutchStateOutput clutch{};
  if (wheels) {
    clutch = clutch_.step(ClutchStateInput{w_f, w_r, cam.value, cam.valid, touchpoint_cam_v_});
    out.slip_rpm = clutch.slip_rpm;
    out.clutch_state = clutch.state;
    if (std::isfinite(clutch.slip_rpm)) out.valid_bits |= valid::kSlipSpeed;
    if (clutch.state != ClutchState::kUnknown) out.valid_bits |= valid::kClutchState;
  } else {
    clutch_.reset();
  }

  // Stage 5: slip compensation (4.22)-(4.23) for CTM-3 and the EKF-UI's slip variant.
  constexpr double kRpmToRadps = 2.0 * std::numbers::pi / 60.0;
  SlipCompensationOutput slip{};
  if ((model == TorqueModel::kCtm3 || model == TorqueModel::kEkfUi) && wheels)
    slip = slip_comp_.step(
        SlipCompensationInput{s.time_ns, clutch.slip_rpm * kRpmToRadps, rc.r_efc_m, clutch.state});
  else
    slip_comp_.reset();

  // Stage 6: vehicle speed, (4.11), or (4.24) with v_fc = r_efc w_f + Delta v_f (4.23).
  const VehicleSpeedOutput speed =
      speed_.step(VehicleSpeedInput{rc.r_efc_m * w_f + slip.delta_v_f_mps, rc.r_erc_m * w_r,
                                    ax.value, wheels && radius_ok && ax.valid});
  if (speed.valid) {
    out.v_mps = speed.v_current_mps;
    out.valid_bits |= valid::kVehicleSpeed;
  } else if (wheels && ax.valid) {
    out.status_bits |= status::kBelowMinSpeed;
  }

  // Stage 7: front propeller-shaft torque from the selected model.
  const bool engaged =
      clutch.state == ClutchState::kOvertaken || clutch.state == ClutchState::kSlip;
  bool t_to_valid = false;
  bool tr_from_converter = false;
  const bool rear_wheels = s[Role::kWheelSpeedRl].valid && s[Role::kWheelSpeedRr].valid;
  const double t_to =
      transmission_output_torque(s, w_r, rear_wheels, t_to_valid, tr_from_converter);
  if (tr_from_converter) out.status_bits |= status::kConverterFromCharacteristic;
  bool t_f_valid = false;
  double t_f = kNan;
  double t_f_sd = kNan;
  if (model == TorqueModel::kEkfUi) {
    EkfUiInput in;
    in.time_ns = s.time_ns;
    in.w_f_radps = w_f;
    in.w_r_radps = w_r;
    in.v_mps = speed.v_mps;
    in.known = ekf_ui::KnownInputs{t_to, slip.slip_radps, rc.r_efc_m, rc.r_erc_m};
    in.measurements_valid = wheels && radius_ok && speed.valid;
    in.t_to_valid = t_to_valid;
    in.active =
        engaged && phase.accelerating && speed.valid && speed.v_mps >= p_.torque.ekf_min_speed_mps;
    in.reinit = engaged && last_clutch_ == ClutchState::kOpen;
    if (clutch.state == ClutchState::kOpen && wheels) {
      // Fig. 4.3 step 1: an open clutch transmits nothing; the filter restarts on engagement.
      ekf_.reset();
      t_f = 0.0;
      t_f_sd = 0.0;
      t_f_valid = true;
    } else {
      const EkfUiOutput e = ekf_.step(in);
      out.torque_filter_status = e.status;
      out.torque_meas = e.meas;
      if (e.valid) {
        t_f = e.t_f_nm;
        t_f_sd = e.t_f_sd_nm;
        t_f_valid = true;
      }
      if (e.status & ekf_status::kInactive) out.status_bits |= status::kTorqueInactive;
      if (e.status & ekf_status::kSpeedRejected) out.status_bits |= status::kTorqueSpeedRejected;
      if (e.status & ekf_status::kInitialized) out.status_bits |= status::kTorqueReinitialized;
      if (e.status & (ekf_status::kCovarianceClamped | ekf_status::kStateFloored |
                      ekf_status::kNumericalReset | ekf_status::kDtClamped))
        out.status_bits |= status::kTorqueNumericalGuard;
      if (e.status & ekf_status::kNonFiniteInput) out.status_bits |= status::kTorqueNonFiniteInput;
    }
  } else {
    // CTM-1 (4.2)-(4.4); CTM-2 with the radius of (4.18); CTM-3 with (4.22)-(4.26).
    const Ctm1Output torque =
        ctm1_.step(Ctm1Input{s.time_ns, w_f, rc.r_efc_m, speed.v_mps, slip.delta_v_f_mps,
                             wheels && radius_ok && speed.valid, clutch.state});
    if (torque.valid) {
      t_f = torque.t_f_nm;
      t_f_valid = true;
    }
  }
  if (t_f_valid) {
    out.t_f_nm = t_f;
    out.t_f_sd_nm = t_f_sd;
    out.valid_bits |= valid::kFrontTorque;
  }
  last_clutch_ = wheels ? clutch.state : ClutchState::kUnknown;

  // Stage 8: rear propeller-shaft torque from the known transmission output torque, (5.1).
  if (t_to_valid) {
    out.t_to_nm = t_to;
    if (t_f_valid) {
      out.t_r_nm = t_to - t_f;
      out.valid_bits |= valid::kRearTorque;
    }
  } else {
    out.status_bits |= status::kTransmissionTorqueMissing;
  }

  touchpoint_stage(s, out);
  friction_stage(out);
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
  in.position_request = s[Role::kClutchPositionRequest];
  const TouchpointStageOutput tp = touchpoint_.step(in);
  out.command_v = tp.command_v;
  out.command_flags = tp.command_flags;
  if (p_.touchpoint.control && in.position_request.valid)
    out.command_request_m = in.position_request.value;
  ball_m_ = tp.ball_m;
  ball_valid_ = std::isfinite(tp.ball_m) && in.cam_position.valid;
  out.tp_trigger = tp.trigger;
  out.tp_flags = tp.flags;
  const bool prior = (tp.flags & touchpoint_flag::kPrior) != 0;
  if (tp.valid) {
    // Published from the first tick: the prior (flagged, its SD the scheme's) until the
    // scheme first converges, so F_N and mu_c run from the first engagement.
    out.x_ct_m = tp.x_ct_m;
    out.x_0_m = tp.x_0_m;
    out.x_ct_v = tp.x_ct_v;
    out.x_ct_sd_m = tp.sd_m;
    out.valid_bits |= valid::kTouchpoint;
    if (!prior) out.status_bits &= static_cast<std::uint16_t>(~status::kTouchpointNotEstimated);
  }
  // The clutch state's open threshold at the next tick follows an estimate, not the prior:
  // until convergence the configured open_below_cam_v is the better-founded value.
  touchpoint_cam_v_ = tp.valid && !prior ? tp.x_ct_v : kNan;
}

// Friction stage (Ch. 6): F_N from the touchpoint side, T_c from the torque side, mu_c by
// (6.3), the table (6.10) learning from it, and the table's torque (6.1) fused with T_f.
void Pipeline::friction_stage(Outputs& out) {
  const ClutchFrictionParams& fp = p_.friction;
  if (!fp.enabled) return;
  // F_N = k_c e (1 + k_c2 e), e = x_b - x_ct: (2.11) with a progressive spring's k_c2 (0 in
  // the text); zero while the ball is short of the touchpoint.
  const bool tp_valid = (out.valid_bits & valid::kTouchpoint) != 0;
  const double kc = p_.touchpoint.actuator.clutch_stiffness_n_per_m;
  const double kc2 = p_.touchpoint.actuator.clutch_spring_progression_per_m;
  double f_n = kNan;
  if (tp_valid && ball_valid_) {
    const double e = std::max(0.0, ball_m_ - out.x_ct_m);
    f_n = kc * e * (1.0 + kc2 * e);
    out.f_n_n = f_n;
    out.valid_bits |= valid::kNormalForce;
  }
  const bool f_n_valid = (out.valid_bits & valid::kNormalForce) != 0;
  const bool slipping = out.clutch_state == ClutchState::kSlip;

  // (6.3) from the estimated T_f (the EKF-UI's or a CTM's), never from the fused or table
  // torque: the table must not learn from a torque that it produced itself.
  const bool t_f_valid = (out.valid_bits & valid::kFrontTorque) != 0;
  const MuDirectOutput mu = mu_.step(
      MuDirectInput{out.time_ns, out.t_f_nm, t_f_valid, f_n, f_n_valid, out.slip_rpm, slipping});
  out.mu_flags = mu.flags;
  if (mu.valid) {
    out.mu_c = mu.mu;
    out.valid_bits |= valid::kMuDirect;
    out.status_bits &= static_cast<std::uint16_t>(~status::kMuNotEstimated);
  }

  // The table (6.10): learns from each fresh mu_c at |Delta rpm|, queried at the same slip,
  // but not from a mu_c whose F_N rests on the prior touchpoint: the prior's error is one bias
  // shared by every sample until convergence (0.1 mm is k_c 1e-4 m of F_N), which no
  // weighting averages out, and the table would keep it long after x_ct converges.
  const bool slip_valid = (out.valid_bits & valid::kSlipSpeed) != 0;
  if (!slip_valid) return;
  const bool tp_prior = (out.tp_flags & touchpoint_flag::kPrior) != 0;
  // Nor from a mu_c whose T_f a shift or traction control disturbs (status::kTorqueDisturbed):
  // its error is the transmission torque's, not the clutch's.
  const bool disturbed = (out.status_bits & status::kTorqueDisturbed) != 0;
  const AdaptiveTableOutput t = table_.step(
      AdaptiveTableInput{std::fabs(out.slip_rpm), mu.mu, mu.fresh && !tp_prior && !disturbed});
  out.table_flags = t.flags;
  if (t.flags & table_flag::kUpdated) learned_this_phase_ = true;
  if (!slipping && learned_this_phase_) {
    ++engagements_;  // a slip phase that taught the table has ended
    learned_this_phase_ = false;
  }
  if (!t.valid) return;
  out.mu_table = t.value;
  out.mu_table_sd = t.sd;
  out.valid_bits |= valid::kMuTable;
  if (!f_n_valid) return;
  // Table torque n_c mu F_N R_ceff (6.1); its SD from the table's and from F_N's
  // (k_c SD(x_ct), with a floor for the unmodelled ball-position error).
  const double arm = fp.direct.geometry.torque_arm_m();
  const double sd_f = std::hypot(kc * (std::isfinite(out.x_ct_sd_m) ? out.x_ct_sd_m : 0.0),
                                 fp.normal_force_sd_floor_n);
  out.t_c_table_nm = arm * t.value * f_n;
  out.t_c_table_sd_nm = arm * std::hypot(t.sd * f_n, t.value * sd_f);
  out.valid_bits |= valid::kTableTorque;
  // Fused (F.1)-(F.2): the table torque as a second measurement of the tire-side T_f. Its
  // output goes nowhere but t_c_fused: the loop guard (the table learned from T_f above).
  // A table torque on the prior touchpoint is not given to it: its F_N bias would enter the
  // mean square disagreement of (F.2), which outlives the prior (and the learned state keeps).
  if (!fp.fuse) return;
  const TorqueFusionOutput fu = fusion_.step(
      TorqueFusionInput{out.time_ns, out.t_f_nm, out.t_f_sd_nm, t_f_valid, out.t_c_table_nm,
                        out.t_c_table_sd_nm, !tp_prior && !disturbed, f_n, out.slip_rpm});
  if (!fu.valid) return;
  if (!tp_prior) out.t_c_table_sd_nm = fu.table_sd_nm;  // with the bias term: the fusion's SD
  out.t_c_fused_nm = fu.value_nm;
  out.t_c_fused_sd_nm = fu.sd_nm;
  out.valid_bits |= valid::kFusedTorque;
}

}  // namespace tcestd::est
