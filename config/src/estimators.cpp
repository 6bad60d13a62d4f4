#include <cmath>

#include "sections.hpp"

namespace tcestd::config::detail {

void parse_estimators(MapView& e, const est::ActuatorParams& actuator, est::PipelineParams& p) {
  MapView speed(e.ctx(), e.take("vehicle_speed"), "estimators.vehicle_speed");
  number(speed, "min_tire_speed_mps", p.speed.min_tire_speed_mps, kSpeedMps);
  number(speed, "wheel_speed_lag_s", p.speed.wheel_speed_lag_s, non_negative(0.2));
  speed.finish();
  MapView cs(e.ctx(), e.take("clutch_state"), "estimators.clutch_state");
  number(cs, "slip_threshold_rpm", p.clutch.slip_threshold_rpm, positive(100'000.0));
  number(cs, "hysteresis_rpm", p.clutch.hysteresis_rpm, kSlipRpm);
  number(cs, "open_below_cam_v", p.clutch.open_below_cam_v, kVoltageV);
  boolean(cs, "open_follows_touchpoint", p.clutch.open_follows_touchpoint);
  number(cs, "open_margin_v", p.clutch.open_margin_v, non_negative(1000.0));
  if (p.clutch.hysteresis_rpm >= p.clutch.slip_threshold_rpm)
    e.ctx().error(cs.mark(),
                  "'estimators.clutch_state.hysteresis_rpm' must be below "
                  "'slip_threshold_rpm'");
  cs.finish();
  MapView c1(e.ctx(), e.take("ctm1"), "estimators.ctm1");
  number(c1, "min_speed_mps", p.ctm.min_speed_mps, kSpeedMps);
  number(c1, "accel_filter_tau_s", p.ctm.accel_filter_tau_s, kTimeConstantS);
  number(c1, "max_dt_s", p.ctm.max_dt_s, kPositiveTimeS);
  c1.finish();

  MapView tq(e.ctx(), e.take("torque"), "estimators.torque");
  std::string model;
  if (string(tq, "model", model)) {
    bool found = false;
    std::string names;
    for (std::size_t i = 0; i < est::kTorqueModelNames.size(); ++i) {
      names += (names.empty() ? "" : " | ") + std::string(est::kTorqueModelNames[i]);
      if (model == est::kTorqueModelNames[i]) {
        p.torque.model = static_cast<est::TorqueModel>(i);
        found = true;
      }
    }
    if (!found)
      e.ctx().error(tq.node()["model"].Mark(), "unknown torque model '" + model +
                                                   "' for 'estimators.torque.model' (expected " +
                                                   names + ")");
  }
  number(tq, "ekf_min_speed_mps", p.torque.ekf_min_speed_mps, kSpeedMps);
  tq.finish();

  MapView ap(e.ctx(), e.take("acceleration_phase"), "estimators.acceleration_phase");
  number(ap, "on_mps2", p.accel.on_mps2, closed(-100.0, 100.0));
  number(ap, "off_mps2", p.accel.off_mps2, closed(-100.0, 100.0));
  number(ap, "filter_tau_s", p.accel.filter_tau_s, kTimeConstantS);
  number(ap, "max_dt_s", p.accel.max_dt_s, kPositiveTimeS);
  if (p.accel.off_mps2 > p.accel.on_mps2)
    e.ctx().error(ap.mark(), "'estimators.acceleration_phase.off_mps2' must not exceed 'on_mps2'");
  ap.finish();

  MapView rc(e.ctx(), e.take("radius_compensation"), "estimators.radius_compensation");
  number(rc, "n_f1_s4_per_m", p.radius_comp.n_f1_s4_per_m, kAny);  // free in sign
  number(rc, "n_f2_s2", p.radius_comp.n_f2_s2, kAny);
  number(rc, "n_f3_m", p.radius_comp.n_f3_m, kAny);
  number(rc, "n_r1_s4_per_m", p.radius_comp.n_r1_s4_per_m, kAny);
  number(rc, "n_r2_s2", p.radius_comp.n_r2_s2, kAny);
  number(rc, "n_r3_m", p.radius_comp.n_r3_m, kAny);
  rc.finish();

  MapView sc(e.ctx(), e.take("slip_compensation"), "estimators.slip_compensation");
  number(sc, "slip_speed_factor", p.slip_comp.slip_speed_factor, non_negative(100.0));
  number(sc, "blend_time_s", p.slip_comp.blend_time_s, kTimeConstantS);
  sc.finish();

  MapView ek(e.ctx(), e.take("ekf_ui"), "estimators.ekf_ui");
  est::EkfUiParams& f = p.ekf;
  choice(ek, "input_model",
         std::array<std::pair<const char*, est::EkfInputModel>, 2>{
             {{"unknown_input", est::EkfInputModel::kUnknownInput},
              {"random_walk", est::EkfInputModel::kRandomWalk}}},
         f.input_model);
  number(ek, "process_sd_w_f_radps", f.process_sd_w_f_radps, kWheelSpeedSdRadps);
  number(ek, "process_sd_w_r_radps", f.process_sd_w_r_radps, kWheelSpeedSdRadps);
  number(ek, "process_sd_v_mps", f.process_sd_v_mps, kSpeedSdMps);
  number(ek, "process_sd_t_f_nm", f.process_sd_t_f_nm, kTorqueSdNm);
  number(ek, "initial_sd_t_f_nm", f.initial_sd_t_f_nm, kTorqueSdNm);
  number(ek, "process_sd_slip", f.process_sd_slip, non_negative(1.0));  // (R.1) lambda'
  number(ek, "initial_sd_slip", f.initial_sd_slip, positive(1.0));
  number(ek, "sd_model_error_rel", f.sd_model_error_rel, kRelative);
  number(ek, "meas_sd_w_f_radps", f.meas_sd_w_f_radps, kWheelSpeedSdRadps);
  number(ek, "meas_sd_v_mps", f.meas_sd_v_mps, kSpeedSdMps);
  number(ek, "initial_sd_w_f_radps", f.initial_sd_w_f_radps, kWheelSpeedSdRadps);
  number(ek, "initial_sd_w_r_radps", f.initial_sd_w_r_radps, kWheelSpeedSdRadps);
  number(ek, "initial_sd_v_mps", f.initial_sd_v_mps, kSpeedSdMps);
  number(ek, "initial_torque_nm", f.initial_torque_nm, closed(-100'000.0, 100'000.0));
  boolean(ek, "init_from_measurement", f.init_from_measurement);
  number(ek, "floor_wheel_radps", f.floor_wheel_radps, kWheelSpeedRadps);
  number(ek, "floor_speed_mps", f.floor_speed_mps, kSpeedMps);
  number(ek, "innovation_gate_sd", f.innovation_gate_sd, positive(1000.0));
  double max_rej = f.max_consecutive_rejections;
  if (number(ek, "max_consecutive_rejections", max_rej, positive())) {
    if (max_rej != std::floor(max_rej) || max_rej > 1e6)
      e.ctx().error(ek.node()["max_consecutive_rejections"].Mark(),
                    "expected a whole number from 1 to 1000000 for "
                    "'estimators.ekf_ui.max_consecutive_rejections'");
    else
      f.max_consecutive_rejections = static_cast<int>(max_rej);
  }
  number(ek, "max_gap_s", f.max_gap_s, kLongTimeS);
  ek.finish();
  MapView tp(e.ctx(), e.take("touchpoint"), "estimators.touchpoint");
  parse_touchpoint(tp, actuator, p.touchpoint);
  MapView fr(e.ctx(), e.take("friction"), "estimators.friction");
  parse_friction(fr, p.friction);
  MapView cr(e.ctx(), e.take("cam_reference"), "estimators.cam_reference");
  parse_cam_reference(cr, p.cam_reference);
  e.finish();
}

}  // namespace tcestd::config::detail
