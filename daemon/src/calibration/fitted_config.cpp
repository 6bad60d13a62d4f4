#include "fitted_config.hpp"

namespace tcestd::daemon::calibration {
namespace {

// Set a fitted key in a configuration, with every copy the loader makes of it
// (config/src/shared_parameters.cpp, est::share_vehicle), so that a replay runs with it.
void apply(config::Config& c, const std::string& key, double v) {
  est::PipelineParams& p = c.pipeline;
  if (key == "tires.undeformed_radius_front_m")
    p.tire.undeformed_radius_front_m = v;
  else if (key == "tires.undeformed_radius_rear_m")
    p.tire.undeformed_radius_rear_m = v;
  // The speed (4.11) follows the torque pair unless it has a pair of its own, as the loader
  // reads them (a pair of its own differs from the torque pair, or is applied after it).
  else if (key == "tires.longitudinal_stiffness_front_n") {
    if (p.speed.stiffness_front_n == p.vehicle.stiffness_front_n) p.speed.stiffness_front_n = v;
    p.vehicle.stiffness_front_n = v;
  } else if (key == "tires.longitudinal_stiffness_rear_n") {
    if (p.speed.stiffness_rear_n == p.vehicle.stiffness_rear_n) p.speed.stiffness_rear_n = v;
    p.vehicle.stiffness_rear_n = v;
  } else if (key == "tires.speed_stiffness_front_n")
    p.speed.stiffness_front_n = v;
  else if (key == "tires.speed_stiffness_rear_n")
    p.speed.stiffness_rear_n = v;
  else if (key == "tires.relaxation_length_front_m")
    p.vehicle.relaxation_length_front_m = v;
  else if (key == "tires.relaxation_length_rear_m")
    p.vehicle.relaxation_length_rear_m = v;
  else if (key == "estimators.vehicle_speed.wheel_speed_lag_s")
    p.speed.wheel_speed_lag_s = v;
  else if (key == "vehicle.front_inertia_kgm2")
    p.vehicle.front_inertia_kgm2 = v;
  else if (key == "vehicle.rear_inertia_kgm2")
    p.vehicle.rear_inertia_kgm2 = v;
  else if (key == "vehicle.engine_torque_scale")
    p.driveline.engine_torque_scale = v;
  else if (key == "estimators.radius_compensation.n_f1_s4_per_m")
    p.radius_comp.n_f1_s4_per_m = v;
  else if (key == "estimators.radius_compensation.n_f2_s2")
    p.radius_comp.n_f2_s2 = v;
  else if (key == "estimators.radius_compensation.n_f3_m")
    p.radius_comp.n_f3_m = v;
  else if (key == "estimators.radius_compensation.n_r1_s4_per_m")
    p.radius_comp.n_r1_s4_per_m = v;
  else if (key == "estimators.radius_compensation.n_r2_s2")
    p.radius_comp.n_r2_s2 = v;
  else if (key == "estimators.radius_compensation.n_r3_m")
    p.radius_comp.n_r3_m = v;
  else if (key == "estimators.ekf_ui.meas_sd_w_f_radps")
    p.ekf.meas_sd_w_f_radps = v;
  else if (key == "estimators.ekf_ui.meas_sd_v_mps")
    p.ekf.meas_sd_v_mps = v;
  else if (key == "estimators.ekf_ui.process_sd_w_f_radps")
    p.ekf.process_sd_w_f_radps = v;
  else if (key == "estimators.ekf_ui.process_sd_w_r_radps")
    p.ekf.process_sd_w_r_radps = v;
  else if (key == "estimators.ekf_ui.process_sd_t_f_nm")
    p.ekf.process_sd_t_f_nm = v;
  else if (key == "estimators.ekf_ui.process_sd_v_mps")
    p.ekf.process_sd_v_mps = v;
  else if (key == "estimators.ekf_ui.sd_model_error_rel")
    p.ekf.sd_model_error_rel = v;
  else if (key == "estimators.ekf_ui.input_model")
    p.ekf.input_model =
        v > 0.5 ? est::EkfInputModel::kRandomWalk : est::EkfInputModel::kUnknownInput;
  est::share_vehicle(p);
}

}  // namespace

bool speed_pair_key(const std::string& key) {
  return key.rfind("tires.speed_stiffness", 0) == 0;
}

config::Config with_fits(const config::Config& c, const std::vector<FitResult>& fits) {
  config::Config out = c;
  // The speed pair last, so that it stays the speed's whatever the torque pair is.
  for (const FitResult& f : fits)
    if (f.fitted && !speed_pair_key(f.key)) apply(out, f.key, f.value);
  for (const FitResult& f : fits)
    if (f.fitted && speed_pair_key(f.key)) apply(out, f.key, f.value);
  return out;
}

}  // namespace tcestd::daemon::calibration
