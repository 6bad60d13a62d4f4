// The plant of vehicle n (family.hpp draw_vehicle): body, tires, powertrain, driveline,
// clutch and cam, motor, controller and sensors, each drawn from its own stream over the
// ranges of docs/tcsim.md "Drawn quantities" and "Structural variants".
#include "tcestd/tcsim/family.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "family_draw.hpp"

namespace tcestd::sim {

using namespace family;

namespace {

double pick(Rng& r, double lo, double hi) {
  return r.uniform(lo, hi);
}
// Log-uniform: for quantities whose plausible range spans a factor of several.
double pick_log(Rng& r, double lo, double hi) {
  return std::exp(r.uniform(std::log(lo), std::log(hi)));
}
int pick_int(Rng& r, int lo, int hi) {  // [lo, hi]
  return lo + static_cast<int>(r.next() % static_cast<std::uint64_t>(hi - lo + 1));
}
template <class T, std::size_t N>
T pick_of(Rng& r, const T (&xs)[N]) {
  return xs[r.next() % N];
}

// Normalized cam shape G(u) = a1 u + a2 u^2 + a3 u^3 on u = theta / theta_max, G(1) = 1.
struct CamShape {
  double a1, a2, a3;
  double g(double u) const { return ((a3 * u + a2) * u + a1) * u; }
  double slope(double u) const { return (3.0 * a3 * u + 2.0 * a2) * u + a1; }
  double min_slope() const {
    double m = std::min(slope(0.0), slope(1.0));
    if (a3 > 0.0) {
      const double u = -a2 / (3.0 * a3);
      if (u > 0.0 && u < 1.0) m = std::min(m, slope(u));
    }
    return m;
  }
};

void draw_body(std::uint64_t n, PlantParams& p) {
  Rng r = vstream(n, kBody);
  TireBodyTruth& t = p.tire;
  t.mass_kg = pick(r, 1750.0, 3300.0);
  const double wheelbase = pick(r, 2.60, 3.70);
  const double front_share = pick(r, 0.50, 0.60);  // static load on the front axle
  t.cg_to_front_axle_m = (1.0 - front_share) * wheelbase;
  t.cg_to_rear_axle_m = front_share * wheelbase;
  t.sprung_fraction = pick(r, 0.82, 0.90);
  t.sprung_cg_height_m = pick(r, 0.55, 0.90);
  t.unsprung_cg_height_m = pick(r, 0.30, 0.42);
  const double ms = t.sprung_fraction * t.mass_kg;
  const double gyration = pick(r, 0.34, 0.42) * wheelbase;
  t.pitch_inertia_kgm2 = ms * gyration * gyration;
  const double w_pitch = 2.0 * kPi * pick(r, 1.0, 1.6);
  const double zeta = pick(r, 0.30, 0.50);
  t.pitch_stiffness_nm_per_rad = t.pitch_inertia_kgm2 * w_pitch * w_pitch;
  t.pitch_damping_nms_per_rad = 2.0 * zeta * t.pitch_inertia_kgm2 * w_pitch;
  t.drag_product_kg_per_m = pick(r, 0.60, 1.50);
  t.rolling_f0 = pick(r, 0.008, 0.015);
  t.rolling_f2_s2_per_m2 = pick(r, 3.0e-7, 8.0e-7);
}

void draw_tires(std::uint64_t n, PlantParams& p) {
  Rng r = vstream(n, kTires);
  TireBodyTruth& t = p.tire;
  const double r0 = pick(r, 0.330, 0.420);                             // 215/65R16 to 285/70R17
  for (double& x : t.unloaded_radius_m) x = r0 - pick(r, 0.0, 0.003);  // tread wear per corner
  t.radius_growth_coeff = pick(r, 0.5e-3, 2.0e-3);
  t.stiffness_a = pick(r, 3.8e-4, 5.0e-4);
  t.stiffness_b = pick(r, 3.0, 4.2);
  t.stiffness_progressive_m = pick(r, 0.05, 0.12);
  t.effective_radius_factor = pick(r, 0.28, 0.34);
  const double placard_kpa = pick(r, 210.0, 290.0);
  for (double& x : t.cold_pressure_kpa) x = tol(r, placard_kpa, 0.03);
  t.hot_pressure_rise = pick(r, 0.05, 0.09);
  t.tire_warmup_s = pick(r, 600.0, 1200.0);
  t.mf_c = pick(r, 1.45, 1.75);
  t.mf_e = pick(r, -0.20, 0.40);
  t.mf_mu_peak = pick(r, 0.95, 1.15);
  t.mf_mu_load_sens = pick(r, -0.12, -0.04);
  t.slip_stiffness_per_load = pick(r, 13.0, 22.0);
  t.slip_stiffness_load_sens = pick(r, -0.20, -0.05);
  t.nominal_load_n = t.mass_kg * kGravity / 4.0 * pick(r, 0.90, 1.00);
  t.relaxation_length_m = pick(r, 0.20, 0.50);
  t.low_speed_damping_n_s_per_m = 8000.0 * t.mass_kg / 2985.0;
}

void draw_powertrain(std::uint64_t n, PlantParams& p) {
  Rng r = vstream(n, kPowertrain);
  PowertrainTruth& pt = p.powertrain;
  const PowertrainTruth ref{};
  const double peak_nm = p.tire.mass_kg * pick(r, 0.14, 0.21);
  const double rpm_scale = pick(r, 0.80, 1.10);  // diesel (low) to petrol (high)
  const double ref_peak = *std::max_element(ref.full_load_nm.begin(), ref.full_load_nm.end());
  for (std::size_t k = 0; k < pt.full_load_rpm.size(); ++k) {
    pt.full_load_rpm[k] = ref.full_load_rpm[k] * rpm_scale;
    pt.full_load_nm[k] = ref.full_load_nm[k] * peak_nm / ref_peak;
  }
  pt.idle_rpm = 700.0 * std::max(rpm_scale, 0.9);
  pt.full_load_rpm[0] = std::min(pt.full_load_rpm[0], pt.idle_rpm - 50.0);
  pt.rev_limit_rpm = pt.full_load_rpm.back() + 100.0;
  pt.engine_inertia_kgm2 = pick(r, 0.12, 0.30);
  pt.friction_nm = 18.0 * peak_nm / ref_peak;
  pt.friction_nm_per_krpm = 9.0 * peak_nm / ref_peak;
  pt.torque_lag_s = pick(r, 0.05, 0.15);
  // Converter: capacity matched to the engine (stall speed 0.85-1.1 of the example's),
  // stall torque ratio 1.8-2.4.
  const double stall = pick(r, 0.85, 1.10);
  const double stall_ratio = pick(r, 1.8, 2.4);
  for (std::size_t k = 0; k < pt.tc_capacity.size(); ++k) {
    pt.tc_capacity[k] =
        ref.tc_capacity[k] * peak_nm / ref_peak / (stall * stall * rpm_scale * rpm_scale);
    pt.tc_ratio[k] = 1.0 + (ref.tc_ratio[k] - 1.0) * (stall_ratio - 1.0) / (ref.tc_ratio[0] - 1.0);
  }
  pt.turbine_inertia_kgm2 = pick(r, 0.04, 0.09);
  pt.lockup_capacity_nm = 1.7 * peak_nm;
  pt.output_inertia_kgm2 = pick(r, 0.03, 0.07);
  // Gear set: 6 or 8 speeds, first 3.5-5.0, top 0.62-0.87 (overdrive), progressive steps.
  const int gears = pick_int(r, 0, 1) ? 8 : 6;
  pt.gear_count = gears;
  const double first = pick(r, 3.5, 5.0), top = pick(r, 0.62, 0.87);
  const double progression = pick(r, 0.0, 0.10);
  pt.gear_ratios.fill(0.0);
  double sum = 0.0;
  std::array<double, 8> step{};
  for (int k = 0; k < gears - 1; ++k) sum += (step[k] = 1.0 + progression * (gears - 2 - k));
  double lr = std::log(first);
  for (int k = 1; k <= gears; ++k) {
    pt.gear_ratios[k] = std::exp(lr);
    if (k < gears) lr -= std::log(first / top) * step[k - 1] / sum;
  }
  pt.lockup_min_gear = gears / 2;
  pt.lockup_min_speed_mps = pick(r, 12.0, 16.0);
  pt.spin_loss_nm = pick(r, 2.0, 4.5);
  pt.spin_loss_nm_per_radps = pick(r, 0.01, 0.03);
  pt.shift_pedal_gain = pick(r, 0.7, 1.1);
  pt.downshift_fraction = pick(r, 0.55, 0.70);
  pt.shift_inertia_phase_s = pick(r, 0.25, 0.40);
  pt.shift_torque_reduction = pick(r, 0.35, 0.55);
}

void draw_driveline(std::uint64_t n, PlantParams& p) {
  Rng r = vstream(n, kDriveline);
  DrivelineTruth& d = p.driveline;
  PowertrainTruth& pt = p.powertrain;
  const double r0 = p.tire.unloaded_radius_m[0];
  // Axle ratio (2.5-5.0) for 1,700-2,400 rpm at 30 m/s in top gear; front and rear equal, as a
  // transfer case with a 1:1 chain needs.
  const double cruise_rpm = pick(r, 1700.0, 2400.0);
  const double ratio =
      cruise_rpm * (2.0 * kPi / 60.0) * r0 / (30.0 * pt.gear_ratios[pt.gear_count]);
  d.front_diff_ratio = d.rear_diff_ratio = std::round(100.0 * std::clamp(ratio, 2.5, 5.0)) / 100.0;
  d.front_shaft_inertia_kgm2 = pick(r, 0.015, 0.045);
  d.wheel_inertia_kgm2 = 1.15 * std::pow(r0 / 0.407, 3.0) * pick(r, 0.85, 1.15);
  const double brake_scale = p.tire.mass_kg / 2985.0 * r0 / 0.407 * pick(r, 0.9, 1.1);
  d.brake_nm_max_front = 4200.0 * brake_scale;
  d.brake_nm_max_rear = 2300.0 * brake_scale;
  d.brake_lag_s = pick(r, 0.08, 0.16);
  // The TCM's light-pedal upshifts at 1,350-1,800 turbine rpm (a little later in the higher
  // gears); the top gear never upshifts.
  const double up_rpm = pick(r, 1350.0, 1800.0);
  for (int k = 0; k < 8; ++k) {
    if (k + 1 >= pt.gear_count) {
      pt.upshift_speed_mps[k] = 1e9;
      continue;
    }
    const double w = up_rpm * (1.0 + 0.03 * k) * 2.0 * kPi / 60.0;
    pt.upshift_speed_mps[k] = w * r0 / (pt.gear_ratios[k + 1] * d.rear_diff_ratio);
  }
}

// Clutch pack, friction curve, cam, lever, ball ramp and springs: drawn together so that the
// touchpoint lies inside the cam's working range and the end stop loads the pack beyond a lock.
void draw_clutch_and_cam(std::uint64_t n, PlantParams& p) {
  Rng rc = vstream(n, kClutch);
  ClutchTruth& c = p.clutch;
  c.surfaces = pick_of(rc, {8, 10, 12, 14, 16});
  c.inner_radius_m = pick(rc, 0.045, 0.065);
  c.outer_radius_m = c.inner_radius_m + pick(rc, 0.012, 0.022);
  c.mu0 = pick(rc, 0.080, 0.120);
  c.mu1 = c.mu0 + pick(rc, 0.010, 0.040);
  c.mu_s0_rpm = pick(rc, 3.0, 10.0);
  c.mu_per_rpm = pick(rc, 0.0, 2.0e-4);
  c.mu_temp_coeff_per_k = pick(rc, 0.5e-3, 2.5e-3);
  c.mu_static = c.mu0 + pick(rc, 0.0, 0.015);
  c.drag_nm_per_radps = pick(rc, 0.01, 0.04);
  c.heat_capacity_j_per_k = pick(rc, 1000.0, 2200.0);
  c.cooling_w_per_k = pick(rc, 10.0, 25.0);
  c.oil_temp_c = c.initial_temp_c = pick(rc, 40.0, 70.0);

  Rng r = vstream(n, kCam);
  ActuatorTruth& a = p.actuator;
  a.clutch_stiffness_n_per_m = pick(r, 1.2e7, 3.0e7);
  a.spring_knee_m = pick(r, 0.01e-3, 0.08e-3);
  a.spring_progression_per_m = pick(r, 0.0, 200.0);  // up to +40 % at 2 mm
  a.return_spring_preload_n = pick(r, 80.0, 200.0);
  a.return_spring_rate_n_per_m = pick(r, 2.0e4, 5.0e4);
  a.touchpoint_initial_m = pick(r, 1.0e-3, 2.2e-3);
  a.ball_ramp_gain = pick(r, 0.15, 0.40);
  a.theta2_min_rad = 0.0;
  a.theta2_max_rad = pick(r, 1.2, 3.2);  // working range of the cam shaft, to well above 2 rad
  CamShape shape{};
  do {  // fast approach, then a flatter force stroke: the slope stays above 30 % of the mean
    shape.a1 = pick(r, 1.1, 1.8);
    shape.a3 = pick(r, 0.1, 0.7);
    shape.a2 = 1.0 - shape.a1 - shape.a3;
  } while (shape.min_slope() < 0.3);
  const double u_tp = pick(r, 0.35, 0.55);  // touchpoint at this fraction of the range
  // Ball travel from the touchpoint to the end stop: the pack carries 1.2-3 times half the
  // gearbox's largest output torque there (first gear, converter at stall).
  const PowertrainTruth& pt = p.powertrain;
  const double peak = *std::max_element(pt.full_load_nm.begin(), pt.full_load_nm.end());
  const double t_cap = pick(r, 1.2, 3.0) * 0.5 * peak * pt.gear_ratios[1] * pt.tc_ratio[0];
  const double per_metre = c.surfaces * 0.5 * (c.mu0 + c.mu1) * 0.5 *
                           (c.inner_radius_m + c.outer_radius_m) * a.clutch_stiffness_n_per_m;
  const double e_max = std::clamp(t_cap / per_metre, 1.2e-3, 3.0e-3);
  const double stroke = e_max / (a.ball_ramp_gain * (1.0 - shape.g(u_tp)));
  const double tm = a.theta2_max_rad;
  a.cam_h0 = 0.0;
  a.cam_h1 = stroke * shape.a1 / tm;
  a.cam_h2 = stroke * shape.a2 / (tm * tm);
  a.cam_h3 = stroke * shape.a3 / (tm * tm * tm);
  a.ball_ramp_offset_m = a.touchpoint_initial_m - a.ball_ramp_gain * stroke * shape.g(u_tp);
  // Ball-ramp friction levels and the efficiencies of the gear train (0.4-0.8).
  const double fr = pick_log(r, 0.5, 2.0);
  a.friction_coulomb_n = 40.0 * fr;
  a.friction_stiction_n = 60.0 * fr;
  a.friction_coulomb_per_load = 0.015 * pick(r, 0.6, 1.5);
  a.friction_stiction_per_load = a.friction_coulomb_per_load * pick(r, 1.2, 1.7);
  a.viscous_n_s_per_m = pick(r, 1000.0, 4000.0);
  a.efficiency_forward = pick(r, 0.55, 0.80);
  a.efficiency_backward = pick(r, 0.40, a.efficiency_forward - 0.02);
  a.wear_per_engagement_m = pick(r, 0.2e-6, 0.8e-6);
  a.wear_per_kj_m = pick(r, 0.02e-6, 0.10e-6);
  a.touchpoint_temp_coeff_m_per_k = pick(r, -0.40e-6, -0.10e-6);
  a.reference_temp_c = 60.0;
}

// The fraction of the working range where the balls reach the touchpoint.
double u_tp_of(const ActuatorTruth& a) {
  const auto xb = [&](double t) { return ball_at(a, t); };
  return invert(xb, a.touchpoint_initial_m, a.theta2_min_rad, a.theta2_max_rad) / a.theta2_max_rad;
}

// The motor: a datasheet value per constant (the maker's) and the unit's own within its
// tolerance; the reduction ratio gives the stall torque a margin over the end-stop load.
void draw_motor(std::uint64_t n, PlantParams& p) {
  Rng r = vstream(n, kMotor);
  ActuatorTruth& a = p.actuator;
  a.supply_voltage_v = 12.0;
  const double r_sheet = pick(r, 0.15, 0.40);
  const double i_r = std::round(pick(r, 30.0, 150.0));
  const double margin = pick(r, 1.3, 2.0);
  a.motor_inductance_h = tol(r, r_sheet * pick(r, 1.4e-3, 2.4e-3), 0.10);
  a.motor_inertia_kgm2 = tol(r, pick(r, 4.0e-5, 1.2e-4), 0.10);
  a.motor_damping_nms = tol(r, pick(r, 0.8e-3, 1.8e-3), 0.15);
  // Load at 60 % of the way from the touchpoint to the end stop (spring, return spring and
  // 2 kN of friction through cam and ramp), reflected to the motor: the stall torque
  // K_t U / R is 1.3-2.0 times it there.
  double worst = 0.0;
  const int steps = 64;
  const double t_tp = a.theta2_max_rad * u_tp_of(a);
  const double t_hi = t_tp + 0.6 * (a.theta2_max_rad - t_tp);
  for (int k = 0; k <= steps; ++k) {
    const double t = t_hi * k / steps;
    const double slope = (3.0 * a.cam_h3 * t + 2.0 * a.cam_h2) * t + a.cam_h1;
    const double xb =
        a.ball_ramp_gain * (((a.cam_h3 * t + a.cam_h2) * t + a.cam_h1) * t) + a.ball_ramp_offset_m;
    const double e = std::max(0.0, xb - a.touchpoint_initial_m);
    const double fn = a.clutch_stiffness_n_per_m * e * (1.0 + e * a.spring_progression_per_m);
    worst = std::max(worst, (fn + a.return_spring_preload_n + 2000.0) * a.ball_ramp_gain * slope);
  }
  // The motor's K_t (0.015-0.08 N m/A) for that margin at the drawn ratio, the ratio moved
  // where K_t reaches its limits.
  const double kt = std::clamp(
      margin * worst * r_sheet / (i_r * a.efficiency_forward * a.supply_voltage_v), 0.015, 0.08);
  a.reduction_ratio =
      std::ceil(margin * worst * r_sheet / (kt * a.efficiency_forward * a.supply_voltage_v));
  a.torque_constant_nm_per_a = a.back_emf_v_s_per_rad = tol(r, kt, 0.05);
  a.motor_resistance_ohm = tol(r, r_sheet, 0.07);
  // Cam sensor: the span of the working range 3.0-4.2 V from an offset of 0.3-0.7 V.
  Rng rs = vstream(n, kCamSensor);
  a.cam_sensor_offset_v = pick(rs, 0.3, 0.7);
  a.cam_sensor_gain_v_per_rad = pick(rs, 3.0, 4.2) / a.theta2_max_rad;
}

// The controller follows the drawn mechanism: its nominal model is the cam's tangent at the
// touchpoint, its standby angle a gap below the touchpoint, its gains scaled to the motor
// and gear so the loop's crossover is as the example's.
void draw_controller(std::uint64_t n, PlantParams& p) {
  Rng r = vstream(n, kController);
  Rng rs = vstream(n, kStructure);
  const ActuatorTruth& a = p.actuator;
  ControllerTruth& c = p.controller;
  const auto xb = [&](double t) { return ball_at(a, t); };
  const double t_tp = invert(xb, a.touchpoint_initial_m, a.theta2_min_rad, a.theta2_max_rad);
  const double gap = pick(r, 0.35e-3, 0.60e-3);
  c.standby_theta2_rad = invert(xb, a.touchpoint_initial_m - gap, a.theta2_min_rad, t_tp);
  c.nominal_ball_gain_m_per_rad = a.ball_ramp_gain * cam_slope_at(a, t_tp);
  c.nominal_ball_offset_m = a.touchpoint_initial_m - c.nominal_ball_gain_m_per_rad * t_tp;
  c.nominal_surfaces = p.clutch.surfaces;
  c.nominal_radius_m = 0.5 * (p.clutch.inner_radius_m + p.clutch.outer_radius_m);
  c.nominal_mu = 0.5 * (p.clutch.mu0 + p.clutch.mu1);
  c.nominal_stiffness_n_per_m = p.actuator.clutch_stiffness_n_per_m * pick(r, 0.9, 1.1);
  c.touchpoint_belief_error_m = pick(r, -40e-6, 20e-6);
  c.max_theta2_rad = a.theta2_max_rad - 0.05;
  // Lock request: 45-75 % of what the controller's own model says the pack takes at its
  // largest angle.
  const double xb_max = c.nominal_ball_gain_m_per_rad * c.max_theta2_rad + c.nominal_ball_offset_m;
  const double t_max = c.nominal_surfaces * c.nominal_mu * c.nominal_radius_m *
                       c.nominal_stiffness_n_per_m * (xb_max - a.touchpoint_initial_m);
  c.lock_request_nm = std::round(t_max * pick(r, 0.45, 0.75) / 10.0) * 10.0;
  // Position loop: crossover kp / (K_e i_r) of 25-45 rad/s (the example's is 34).
  const double wc = pick(r, 25.0, 45.0);
  c.kp_v_per_rad = wc * a.back_emf_v_s_per_rad * a.reduction_ratio;
  c.ki_v_per_rad_s = c.kp_v_per_rad * pick(r, 4.0, 9.0);
  c.kd_v_s_per_rad = c.kp_v_per_rad * pick(r, 0.008, 0.020);
  c.derivative_tau_s = pick(r, 0.002, 0.005);
  c.rate_hz = pick_of(r, {500.0, 1000.0, 2000.0});
  c.request_rate_hz = pick_of(r, {10.0, 20.0, 50.0});
  c.brake_hold_band_rad = 0.030 / a.cam_sensor_gain_v_per_rad;  // 30 mV of cam sensor
  c.brake_settle_s = pick(r, 0.15, 0.35);
  // Engage and release profiles.
  if (pick_int(rs, 0, 1)) {
    c.profile = ReferenceProfile::kRateLimited;
    c.engage_rate_rad_per_s = pick(r, 4.0, 12.0) * a.theta2_max_rad / 1.45;
    c.release_rate_rad_per_s = c.engage_rate_rad_per_s * pick(r, 0.5, 2.0);
  } else {
    c.profile = ReferenceProfile::kLowPass;
    c.reference_tau_s = pick(r, 0.03, 0.08);
  }
  c.home_at_start = true;  // the end-stop learn at key-on (not drawn: no draw moves)
  if (pick_int(rs, 0, 2) == 0) {
    c.release = ReleaseStrategy::kSpringReturn;
    c.spring_return_band_rad = 0.5 * (t_tp - c.standby_theta2_rad);
  }
}

void draw_sensors(std::uint64_t n, PlantParams& p) {
  Rng r = vstream(n, kSensors);
  Rng rs = vstream(n, kSensorStructure);
  SensorTruth& s = p.sensors;
  s.tone_wheel_teeth = pick_of(r, {44, 47, 48, 50, 54, 60, 80, 96, 100});
  s.tooth_pitch_error_sd = pick(r, 0.0005, 0.003);
  s.runout_amplitude = pick(r, 0.005, 0.06);
  s.edge_timer_resolution_s = pick_of(r, {0.5e-6, 1.0e-6, 2.0e-6, 4.0e-6});
  s.edge_jitter_sd_s = pick(r, 0.5e-6, 3.0e-6);
  s.abs_zero_speed_timeout_s = pick(r, 0.15, 0.35);
  s.abs_method = pick_int(rs, 0, 1) ? AbsSpeedMethod::kCountingWindow : AbsSpeedMethod::kEdgePeriod;
  s.abs_filter_tau_s = pick_int(rs, 0, 1) ? pick(r, 0.002, 0.015) : 0.0;
  s.accel_bias_mps2 = pick(r, 0.01, 0.08);
  s.accel_noise_sd_mps2 = pick(r, 0.01, 0.04);
  s.accel_vibration_sd_per_mps = pick(r, 0.0005, 0.003);
  s.accel_tau_s = pick(r, 0.005, 0.025);
  s.engine_torque_gain_error = pick(r, -0.06, 0.06);
  s.engine_torque_offset_nm = pick(r, -8.0, 8.0);
  s.engine_torque_noise_nm = pick(r, 0.5, 3.0);
  s.engine_torque_shift_error = pick(r, 0.10, 0.60);
  s.cam_noise_sd_v = pick(r, 0.001, 0.005);
  s.cam_adc_step_v = 5.0 / (pick_int(r, 0, 1) ? 4096.0 : 1024.0);  // 12- or 10-bit
  s.voltage_noise_sd_v = pick(r, 0.01, 0.04);
  s.pressure_error_kpa = pick(r, 0.5, 3.0);
  s.clock_drift_ppm = pick(r, 20.0, 60.0);
  // The tire law is a structural variant too.
  p.tire.law = pick_int(rs, 0, 1) ? TireLaw::kExponential : TireLaw::kMagicFormula;
}

}  // namespace

PlantParams draw_vehicle(std::uint64_t n) {
  PlantParams p{};
  if (n == 0) return p;
  draw_body(n, p);
  draw_tires(n, p);
  draw_powertrain(n, p);
  draw_driveline(n, p);
  draw_clutch_and_cam(n, p);
  draw_motor(n, p);
  draw_controller(n, p);
  draw_sensors(n, p);
  return p;
}

}  // namespace tcestd::sim
