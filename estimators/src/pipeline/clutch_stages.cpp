// The clutch's own stages of the Pipeline: the touchpoint (Ch. 2-3) and the friction
// coefficient, its table and the fused torque (Ch. 6).
#include "tcestd/estimators/pipeline.hpp"
#include "tcestd/estimators/touchpoint/clutch_spring.hpp"

#include <algorithm>
#include <cmath>

namespace tcestd::est {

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
  in.vehicle_speed_valid = (out.valid_bits & output_valid::kVehicleSpeed) != 0;
  in.slip_rpm = out.slip_rpm;
  in.slip_valid = (out.valid_bits & output_valid::kSlipSpeed) != 0;
  in.position_request = s[Role::kClutchPositionRequest];
  cam_reference_stage(in, out);
  const TouchpointStageOutput tp = touchpoint_.step(in);
  out.command_v = tp.command_v;
  out.command_health = tp.command_health;
  if (p_.touchpoint.control && in.position_request.valid)
    out.command_request_m = in.position_request.value;
  ball_m_ = tp.ball_m;
  ball_valid_ = std::isfinite(tp.ball_m) && in.cam_position.valid;
  out.trigger_conditions = tp.trigger_conditions;
  out.touchpoint_health = tp.health;
  const bool prior = (tp.health & touchpoint_health::kPrior) != 0;
  if (tp.valid) {
    // Published from the first tick: the prior (flagged, its SD the scheme's) until the
    // scheme first converges, so F_N and mu_c run from the first engagement.
    out.x_ct_m = tp.x_ct_m;
    out.x_0_m = tp.x_0_m;
    out.x_ct_v = tp.x_ct_v;
    out.x_ct_sd_m = tp.sd_m;
    out.valid_bits |= output_valid::kTouchpoint;
    if (!prior) out.health &= static_cast<std::uint16_t>(~output_health::kTouchpointNotEstimated);
  }
  // The clutch state's open threshold at the next tick follows an estimate, not the prior:
  // until convergence the configured open_below_cam_v is the better-founded value.
  touchpoint_cam_v_ = tp.valid && !prior ? tp.x_ct_v : kNan;
}

// The cam sensor at the home stop (docs/touchpoint.md "Cam sensor drift"): its offset flagged
// in the health bits and, when configured, taken off the reading the touchpoint stage sees.
void Pipeline::cam_reference_stage(TouchpointStageInput& in, Outputs& out) {
  const CamReferenceOutput c =
      cam_ref_.step(CamReferenceInput{in.time_ns, in.cam_position.value, in.motor_voltage.value,
                                      in.cam_position.valid && in.motor_voltage.valid});
  out.cam_offset_v = c.offset_v;
  out.cam_reference_health = c.health;
  if (c.health & cam_reference_health::kDrift) out.health |= output_health::kCamSensorDrift;
  in.cam_position.value -= c.correction_v;
}

// Friction stage (Ch. 6): F_N from the touchpoint side, T_c from the torque side, mu_c by
// (6.3), the table (6.10) learning from it, and the table's torque (6.1) fused with T_f.
void Pipeline::friction_stage(Outputs& out) {
  const ClutchFrictionParams& fp = p_.friction;
  if (!fp.enabled) return;
  // F_N of the pack's spring at e = x_b - x_ct: (2.11) with the knee and the progression
  // (clutch_spring.hpp; both 0 in the text); zero while the ball is short of the touchpoint.
  const bool tp_valid = (out.valid_bits & output_valid::kTouchpoint) != 0;
  double f_n = kNan;
  if (tp_valid && ball_valid_) {
    f_n = clutch_normal_force_n(p_.touchpoint.actuator, ball_m_ - out.x_ct_m);
    out.f_n_n = f_n;
    out.valid_bits |= output_valid::kNormalForce;
  }
  const bool f_n_valid = (out.valid_bits & output_valid::kNormalForce) != 0;
  const bool slipping = out.clutch_state == ClutchState::kSlip;

  // (6.3) from the estimated T_f (the EKF-UI's or a CTM's), never from the fused or table
  // torque: the table must not learn from a torque that it produced itself.
  const bool t_f_valid = (out.valid_bits & output_valid::kFrontTorque) != 0;
  const MuDirectOutput mu = mu_.step(
      MuDirectInput{out.time_ns, out.t_f_nm, t_f_valid, f_n, f_n_valid, out.slip_rpm, slipping});
  out.mu_direct_health = mu.health;
  if (mu.valid) {
    out.mu_c = mu.mu;
    out.valid_bits |= output_valid::kMuDirect;
    out.health &= static_cast<std::uint16_t>(~output_health::kMuNotEstimated);
  }

  // The table (6.10): learns from each fresh mu_c at |Delta rpm|, queried at the same slip,
  // but not from a mu_c whose F_N rests on the prior touchpoint: the prior's error is one bias
  // shared by every sample until convergence (0.1 mm is k_c 1e-4 m of F_N), which no
  // weighting averages out, and the table would keep it long after x_ct converges.
  const bool slip_valid = (out.valid_bits & output_valid::kSlipSpeed) != 0;
  if (!slip_valid) return;
  const bool tp_prior = (out.touchpoint_health & touchpoint_health::kPrior) != 0;
  // Nor from a mu_c whose T_f a shift or traction control disturbs
  // (output_health::kTorqueDisturbed): its error is the transmission torque's, not the clutch's.
  const bool disturbed = (out.health & output_health::kTorqueDisturbed) != 0;
  const AdaptiveTableOutput t = table_.step(
      AdaptiveTableInput{std::fabs(out.slip_rpm), mu.mu, mu.fresh && !tp_prior && !disturbed});
  out.adaptive_table_health = t.health;
  if (t.health & adaptive_table_health::kUpdated) learned_this_phase_ = true;
  if (!slipping && learned_this_phase_) {
    ++engagements_;  // a slip phase that taught the table has ended
    learned_this_phase_ = false;
  }
  if (!t.valid) return;
  out.mu_table = t.value;
  out.mu_table_sd = t.sd;
  out.valid_bits |= output_valid::kMuTable;
  if (!f_n_valid) return;
  // Table torque n_c mu F_N R_ceff (6.1); its SD from the table's and from F_N's
  // (k_c SD(x_ct), the spring's slope beyond its knee, with a floor for the unmodelled
  // ball-position error).
  const double kc = p_.touchpoint.actuator.clutch_stiffness_n_per_m;
  const double arm = fp.direct.geometry.torque_arm_m();
  const double sd_f = std::hypot(kc * (std::isfinite(out.x_ct_sd_m) ? out.x_ct_sd_m : 0.0),
                                 fp.normal_force_sd_floor_n);
  out.t_c_table_nm = arm * t.value * f_n;
  out.t_c_table_sd_nm = arm * std::hypot(t.sd * f_n, t.value * sd_f);
  out.valid_bits |= output_valid::kTableTorque;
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
  out.valid_bits |= output_valid::kFusedTorque;
}

}  // namespace tcestd::est
