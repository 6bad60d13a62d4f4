// The truth rows: the plant's state sampled every 10 ms, and its CSV form.
#include "tcestd/tcsim/truth_row.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "simulator_impl.hpp"

namespace tcestd::sim {

void Simulator::Impl::emit_truth(Sink& sink) {
  TruthRow r;
  r.time_ns = kLogEpochNs + steps * static_cast<std::int64_t>(std::llround(dt * 1e9));
  r.x_ct_m = act.touchpoint();
  r.x_0_m = r.x_ct_m - x_c0_nominal;
  r.x_ct_linear_m = r.x_ct_m + p.actuator.spring_knee_m;
  r.f_n_n = act.normal_force();
  r.t_f_nm = veh.front_shaft_torque();
  r.t_c_nm = veh.clutch_torque();
  r.t_r_nm = veh.rear_shaft_torque();
  r.t_to_nm = veh.transmission_output_torque();
  r.mu_c = r.f_n_n > 0.0 ? veh.clutch_mu() : std::numeric_limits<double>::quiet_NaN();
  r.v_mps = veh.speed();
  r.a_mps2 = veh.accel();
  r.r_ef_m = 0.5 * (veh.effective_radius(0) + veh.effective_radius(1));
  r.r_er_m = 0.5 * (veh.effective_radius(2) + veh.effective_radius(3));
  r.slip_rpm = veh.clutch_slip_radps() * kRpmPerRadps;
  r.clutch_state = r.f_n_n <= 0.0 ? 1 : veh.clutch_locked() ? 2 : 3;
  r.gear = veh.gear();
  for (int k = 0; k < 4; ++k) r.wheel_radps[k] = veh.wheel_speed(k);
  r.x_b_m = act.ball_position();
  r.theta2_rad = act.theta2();
  r.cam_v = cam_volts_true();
  r.motor_v = act.applied_voltage();
  r.current_a = act.state().current_a;
  r.motor_brake = act.state().brake_engaged;
  r.clutch_temp_c = veh.clutch_temperature();
  r.engine_nm = veh.engine_torque();
  r.engine_rpm = veh.engine_speed() * kRpmPerRadps;
  r.pedal = in.pedal;
  r.brake = in.brake;
  r.grade_rad = veh.grade();
  r.road_mu = in.road_mu;
  r.fz_front_n = veh.normal_load(0) + veh.normal_load(1);
  r.fz_rear_n = veh.normal_load(2) + veh.normal_load(3);
  r.kappa_front = 0.5 * (veh.slip_ratio(0) + veh.slip_ratio(1));
  r.kappa_rear = 0.5 * (veh.slip_ratio(2) + veh.slip_ratio(3));
  r.engagements = act.engagements();
  sink.on_truth(r);
}

std::string truth_csv_header() {
  return "t_s,x_ct_mm,x_0_mm,t_f_nm,t_c_nm,t_r_nm,t_to_nm,mu_c,f_n_n,v_mps,a_mps2,r_ef_m,r_er_m,"
         "slip_rpm,clutch_state,gear,x_ct_lin_mm,w_fl_radps,w_fr_radps,w_rl_radps,w_rr_radps,"
         "x_b_mm,theta2_rad,cam_v,motor_v,current_a,motor_brake,clutch_temp_c,engine_nm,"
         "engine_rpm,pedal,brake,grade_rad,road_mu,fz_front_n,fz_rear_n,kappa_front,kappa_rear,"
         "engagements";
}

std::size_t format_truth_row(char* buf, std::size_t size, const TruthRow& r) {
  const std::int64_t t = r.time_ns;
  char mu[32];
  if (std::isfinite(r.mu_c))
    std::snprintf(mu, sizeof mu, "%.5f", r.mu_c);
  else
    std::snprintf(mu, sizeof mu, "nan");
  const int n = std::snprintf(
      buf, size,
      "%lld.%06lld,%.5f,%.5f,%.2f,%.2f,%.2f,%.2f,%s,%.1f,%.4f,%.4f,%.5f,%.5f,%.3f,%d,%d,%.5f,"
      "%.3f,%.3f,%.3f,%.3f,%.5f,%.5f,%.4f,%.3f,%.2f,%d,%.2f,%.1f,%.0f,%.3f,%.3f,%.5f,%.2f,%.0f,"
      "%.0f,%.5f,%.5f,%u\n",
      static_cast<long long>(t / 1'000'000'000), static_cast<long long>(t % 1'000'000'000 / 1000),
      r.x_ct_m * 1e3, r.x_0_m * 1e3, r.t_f_nm, r.t_c_nm, r.t_r_nm, r.t_to_nm, mu, r.f_n_n, r.v_mps,
      r.a_mps2, r.r_ef_m, r.r_er_m, r.slip_rpm, r.clutch_state, r.gear, r.x_ct_linear_m * 1e3,
      r.wheel_radps[0], r.wheel_radps[1], r.wheel_radps[2], r.wheel_radps[3], r.x_b_m * 1e3,
      r.theta2_rad, r.cam_v, r.motor_v, r.current_a, r.motor_brake ? 1 : 0, r.clutch_temp_c,
      r.engine_nm, r.engine_rpm, r.pedal, r.brake, r.grade_rad, r.road_mu, r.fz_front_n,
      r.fz_rear_n, r.kappa_front, r.kappa_rear, r.engagements);
  return n < 0 ? 0 : std::min(static_cast<std::size_t>(n), size - 1);
}

}  // namespace tcestd::sim
