#include "tcestd/tcsim/family.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "tcestd/tcsim/rng.hpp"

namespace tcestd::sim {

namespace {

constexpr double kPi = std::numbers::pi;

// The vehicle's streams, one per purpose, keyed by n and salted so that vehicle n's numbers
// are not the drive's of seed n (the simulator's streams use ids 1-6).
enum Purpose : std::uint64_t {
  kBody = 101,
  kTires,
  kPowertrain,
  kDriveline,
  kCam,
  kClutch,
  kMotor,
  kController,
  kSensors,
  kStructure,
  kBus,
  kDesign,
  kCamSensor,
  kSensorStructure,
  kDesignSpring,  // the design spring's progression: a stream of its own, so the other design
                  // values keep their draws
  kTransSpeedsBus,
  kConverterDesign,
  kIntegrity,
};
Rng vstream(std::uint64_t n, Purpose p) {
  return stream(n ^ 0x7C5A3E2D91B04F63ull, p);
}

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
// Symmetric tolerance: v (1 + tol u), u uniform in [-1, 1].
double tol(Rng& r, double v, double rel) {
  return v * (1.0 + rel * r.uniform(-1.0, 1.0));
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

// The angle in [lo, hi] where the increasing f reaches y (bisection).
template <class F>
double invert(F f, double y, double lo, double hi) {
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < y ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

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

double ball_at(const ActuatorTruth& a, double t) {
  return a.ball_ramp_gain * (((a.cam_h3 * t + a.cam_h2) * t + a.cam_h1) * t + a.cam_h0) +
         a.ball_ramp_offset_m;
}

double cam_slope_at(const ActuatorTruth& a, double t) {
  return (3.0 * a.cam_h3 * t + 2.0 * a.cam_h2) * t + a.cam_h1;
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

// ---------------------------------------------------------------------------------------
// The bus.

double BusSignal::minimum() const {
  const double raw = is_signed ? -std::ldexp(1.0, bits - 1) : 0.0;
  return raw * factor + offset;
}
double BusSignal::maximum() const {
  const double raw = is_signed ? std::ldexp(1.0, bits - 1) - 1.0 : std::ldexp(1.0, bits) - 1.0;
  return raw * factor + offset;
}

namespace {

struct Encoding {
  const char* unit;
  int bits;
  bool is_signed;
  double factor;
  double offset;
};

BusSignal make_signal(const char* name, const char* role, const Encoding& e) {
  BusSignal s;
  s.name = name;
  s.role = role;
  s.unit = e.unit;
  s.bits = e.bits;
  s.is_signed = e.is_signed;
  s.factor = e.factor;
  s.offset = e.offset;
  return s;
}

BusMessage message(const char* name, const char* sender) {
  BusMessage m;
  m.name = name;
  m.sender = sender;
  return m;
}

// Start bits: each signal in whole bytes, in order; Intel's start bit is the LSB (bit 0 of
// its first byte), Motorola's the MSB of its first byte with the LSB at bit 0 of its last.
void place(BusMessage& m) {
  int byte = 0;
  for (BusSignal& s : m.signals) {
    const int nbytes = (s.bits + 7) / 8;
    s.start_bit = m.motorola ? 8 * byte + (s.bits - 1) - 8 * (nbytes - 1) : 8 * byte;
    byte += nbytes;
  }
}

// Counters and checksums, as production ECUs protect their frames (docs/tcsim.md "The
// vehicle family"): drawn per input message from a stream of their own, in the bytes its
// signals leave free, so that the signals and every other draw stay as they were. A counter
// of 4 bits in the first free byte, a checksum in the last byte: Toyota's kind of sum (a
// per-message constant, the identifier and the length), an XOR, or one of the CRC-8s.
void draw_integrity(std::uint64_t n, BusLayout& bus) {
  Rng r = vstream(n, kIntegrity);
  for (BusMessage& m : bus.messages) {
    int used = 0;
    for (const BusSignal& s : m.signals) {
      if (s.role.rfind("ref:", 0) == 0) used = 8;  // a reference instrument: left plain
      used += (s.bits + 7) / 8;
    }
    const int free = 8 - used;
    if (free < 1) continue;
    const bool counter = r.uniform() < 0.7;
    const bool checksum = r.uniform() < 0.6 && (!counter || free >= 2);
    if (counter) {
      BusSignal c = make_signal("COUNTER", "integrity:counter", {"", 4, false, 1.0, 0.0});
      c.start_bit = m.motorola ? 8 * used + 3 : 8 * used;
      m.signals.push_back(c);
    }
    if (!checksum) continue;
    static constexpr const char* kAlgorithms[] = {"sum", "xor", "crc8_sae_j1850", "crc8_h2f"};
    m.checksum = kAlgorithms[r.next() % 4];
    if (m.checksum == std::string("sum")) {
      m.checksum_init = static_cast<int>(r.next() % 256);
      m.checksum_id_length = r.uniform() < 0.5;
    }
    BusSignal k = make_signal("CHECKSUM", "integrity:checksum", {"", 8, false, 1.0, 0.0});
    k.start_bit = m.motorola ? 63 : 56;
    m.signals.push_back(k);
  }
}

}  // namespace

BusLayout draw_bus(std::uint64_t n, const PlantParams& p) {
  Rng r = vstream(n, kBus);
  BusLayout bus;
  const bool vary = n != 0;
  // The example's encodings first in each list: vehicle 0 takes them.
  const auto choose = [&](std::initializer_list<Encoding> xs) {
    const std::size_t k = vary ? r.next() % xs.size() : 0;
    return *(xs.begin() + k);
  };
  const auto period = [&](std::initializer_list<int> xs) {
    const std::size_t k = vary ? r.next() % xs.size() : 0;
    return *(xs.begin() + k);
  };
  // Identifiers: each message in its own band of the 11-bit space (the outputs' 0x6A0-0x6A6
  // are outside every band), or a 29-bit id with probability 0.3.
  const auto ident = [&](BusMessage& m, std::uint32_t std_id, std::uint32_t band_lo,
                         std::uint32_t band_hi) {
    if (!vary) {
      m.id = std_id;
      return;
    }
    m.extended = r.uniform() < 0.3;
    m.id = m.extended ? 0x18000000u + static_cast<std::uint32_t>(r.next() % 0x00FFFFFFu)
                      : band_lo + static_cast<std::uint32_t>(r.next() % (band_hi - band_lo));
  };
  const auto order = [&](BusMessage& m, bool example) {
    m.motorola = vary ? r.uniform() < 0.5 : example;
  };

  // The front shaft's torque can reach 60 % of the gearbox output's largest (first gear,
  // converter at stall): the torque sensor's scale covers it.
  const PowertrainTruth& pt = p.powertrain;
  const double peak_nm = *std::max_element(pt.full_load_nm.begin(), pt.full_load_nm.end());
  const double t_f_max = 0.6 * peak_nm * pt.gear_ratios[1] * pt.tc_ratio[0];

  BusMessage ws = message("WHEEL_SPEEDS", "ABS");
  ident(ws, 176, 0x080, 0x100);
  order(ws, false);
  ws.period_ms = period({10, 20});
  const Encoding wse = choose({{"rad/s", 16, false, 0.01, 0.0},
                               {"rad/s", 16, false, 0.005, 0.0},
                               {"rpm", 16, false, 0.1, 0.0},
                               {"deg/s", 16, false, 0.5, 0.0}});
  ws.signals = {make_signal("WHL_SPD_FL", "wheel_speed_fl", wse),
                make_signal("WHL_SPD_FR", "wheel_speed_fr", wse),
                make_signal("WHL_SPD_RL", "wheel_speed_rl", wse),
                make_signal("WHL_SPD_RR", "wheel_speed_rr", wse)};

  BusMessage vd = message("VEH_DYNAMICS", "ABS");
  ident(vd, 192, 0x100, 0x180);
  order(vd, false);
  vd.period_ms = period({10, 20});
  vd.signals = {
      make_signal("LONG_ACCEL", "accel_x",
                  choose({{"m/s^2", 16, true, 0.001, 0.0},
                          {"g", 16, true, 0.0001, 0.0},
                          {"m/s^2", 12, true, 0.01, 0.0}})),
      make_signal("YAW_RATE", "yaw_rate",
                  choose({{"rad/s", 16, true, 0.0001, 0.0}, {"deg/s", 16, true, 0.01, 0.0}})),
      make_signal("STEER_ANGLE", "steering_angle",
                  choose({{"rad", 16, true, 0.001, 0.0}, {"deg", 16, true, 0.1, 0.0}})),
      make_signal("BRAKE_SW", "brake_switch", {"", 1, false, 1.0, 0.0})};

  BusMessage en = message("ENGINE", "ECM");
  ident(en, 416, 0x180, 0x280);
  order(en, false);
  en.period_ms = period({20, 10, 25});
  en.signals = {make_signal("ENG_TORQUE", "engine_torque",
                            choose({{"Nm", 16, true, 0.1, 0.0},
                                    {"Nm", 12, false, 1.0, -500.0},
                                    {"Nm", 16, true, 0.25, 0.0}})),
                make_signal("TORQUE_RATIO", "torque_ratio",
                            choose({{"", 16, false, 0.001, 0.0}, {"", 12, false, 0.01, 0.0}})),
                make_signal("GEAR", "gear", {"", 4, false, 1.0, 0.0})};

  BusMessage ac = message("TC_ACTUATOR", "TCCM");
  ident(ac, 704, 0x280, 0x380);
  order(ac, true);
  ac.period_ms = period({10, 5});
  ac.signals = {make_signal("MOTOR_VOLTAGE", "motor_voltage",
                            choose({{"V", 16, true, 0.001, 0.0}, {"mV", 16, true, 1.0, 0.0}})),
                make_signal("CAM_POSITION", "cam_position",
                            choose({{"V", 16, false, 0.0001, 0.0},
                                    {"mV", 13, false, 1.0, 0.0},
                                    {"V", 12, false, 0.00125, 0.0}})),
                make_signal("MOTOR_BRAKE", "motor_brake", {"", 1, false, 1.0, 0.0})};

  BusMessage tp = message("TIRE_PRESSURE", "TPMS");
  ident(tp, 992, 0x380, 0x480);
  order(tp, false);
  tp.period_ms = period({1000, 500});
  const Encoding tpe = choose({{"kPa", 16, false, 0.1, 0.0},
                               {"bar", 16, false, 0.001, 0.0},
                               {"psi", 16, false, 0.05, 0.0}});
  tp.signals = {make_signal("TP_FRONT", "tire_pressure_front", tpe),
                make_signal("TP_REAR", "tire_pressure_rear", tpe)};

  BusMessage tq = message("TC_TORQUE_SENSOR", "TQSENS");
  ident(tq, 712, 0x480, 0x580);
  order(tq, false);
  tq.period_ms = 10;
  const Encoding tqe = t_f_max < 3000.0
                           ? choose({{"Nm", 16, true, 0.1, 0.0}, {"Nm", 16, true, 0.2, 0.0}})
                           : choose({{"Nm", 16, true, 0.2, 0.0}, {"Nm", 16, true, 0.5, 0.0}});
  tq.signals = {make_signal("FRONT_SHAFT_TORQUE", "ref:torque", tqe)};

  BusMessage gn = message("GNSS_REF", "GNSS");
  ident(gn, 768, 0x580, 0x690);
  order(gn, false);
  gn.period_ms = 10;
  gn.signals = {
      make_signal("GNSS_SPEED", "ref:speed",
                  choose({{"m/s", 16, false, 0.002, 0.0}, {"m/s", 16, false, 0.005, 0.0}}))};

  bus.messages = {ws, vd, en, ac, tp, tq, gn};
  for (BusMessage& m : bus.messages) {
    if (vary)  // the order of the signals in the frame, drawn too
      for (std::size_t k = m.signals.size(); k > 1; --k)
        std::swap(m.signals[k - 1], m.signals[r.next() % k]);
    place(m);
  }
  if (vary) draw_integrity(n, bus);

  // The engine and turbine speeds and the lock-up bit (vehicle.converter's inputs) in a
  // message of their own from their own stream, so the messages above keep their draws.
  Rng rt = vstream(n, kTransSpeedsBus);
  BusMessage ts = message("TRANS_SPEEDS", "TCM");
  ts.id = 420;
  if (vary) {
    const auto taken = [&bus](const BusMessage& x) {
      return std::any_of(bus.messages.begin(), bus.messages.end(), [&x](const BusMessage& m) {
        return m.id == x.id && m.extended == x.extended;
      });
    };
    do {
      ts.extended = rt.uniform() < 0.3;
      ts.id = ts.extended ? 0x18000000u + static_cast<std::uint32_t>(rt.next() % 0x00FFFFFFu)
                          : 0x180u + static_cast<std::uint32_t>(rt.next() % 0x100u);
    } while (taken(ts));
    ts.motorola = rt.uniform() < 0.5;
  }
  const std::initializer_list<Encoding> speeds = {{"rpm", 16, false, 0.25, 0.0},
                                                  {"rpm", 16, false, 0.5, 0.0},
                                                  {"rad/s", 16, false, 0.025, 0.0}};
  const Encoding se = *(speeds.begin() + (vary ? rt.next() % speeds.size() : 0));
  ts.period_ms = vary ? (rt.uniform() < 0.5 ? 20 : 10) : 20;
  ts.signals = {make_signal("ENG_SPEED", "engine_speed", se),
                make_signal("TURBINE_SPEED", "turbine_speed", se),
                make_signal("TCC_LOCKED", "converter_locked", {"", 1, false, 1.0, 0.0})};
  if (vary)
    for (std::size_t k = ts.signals.size(); k > 1; --k)
      std::swap(ts.signals[k - 1], ts.signals[rt.next() % k]);
  place(ts);
  bus.messages.push_back(ts);
  return bus;
}

std::string write_dbc(std::uint64_t n, const BusLayout& bus) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "VERSION \"tcsim vehicle %llu\"\n\n",
                static_cast<unsigned long long>(n));
  out += line;
  out += "NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\nBS_:\n\n";
  out += "BU_: ABS ECM TCM TCCM TPMS TCESTD TQSENS GNSS\n";
  const auto dbc_id = [](const BusMessage& m) {
    return static_cast<unsigned long long>(m.extended ? (m.id | 0x80000000u) : m.id);
  };
  for (const BusMessage& m : bus.messages) {
    std::snprintf(line, sizeof line, "\nBO_ %llu %s: 8 %s\n", dbc_id(m), m.name.c_str(),
                  m.sender.c_str());
    out += line;
    for (const BusSignal& s : m.signals) {
      std::snprintf(
          line, sizeof line, " SG_ %s : %d|%d@%c%c (%.10g,%.10g) [%.10g|%.10g] \"%s\" TCESTD\n",
          s.name.c_str(), s.start_bit, s.bits, m.motorola ? '0' : '1', s.is_signed ? '-' : '+',
          s.factor, s.offset, s.minimum(), s.maximum(), s.unit.c_str());
      out += line;
    }
  }
  std::snprintf(line, sizeof line,
                "\nCM_ \"tcsim vehicle %llu: drawn by tcsim --vehicle %llu (docs/tcsim.md, The "
                "vehicle family).\";\n",
                static_cast<unsigned long long>(n), static_cast<unsigned long long>(n));
  out += line;
  for (const BusMessage& m : bus.messages) {
    if (m.name == "TC_TORQUE_SENSOR" || m.name == "GNSS_REF") {
      std::snprintf(line, sizeof line,
                    "CM_ BO_ %llu \"Reference instrument of a calibration car. Not an estimator "
                    "input.\";\n",
                    dbc_id(m));
      out += line;
    }
  }
  out += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n";
  out += "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n";
  for (const BusMessage& m : bus.messages) {
    std::snprintf(line, sizeof line, "BA_ \"GenMsgCycleTime\" BO_ %llu %d;\n", dbc_id(m),
                  m.period_ms);
    out += line;
  }
  for (const BusMessage& m : bus.messages)
    if (m.name == "ENGINE") {
      std::snprintf(line, sizeof line, "VAL_ %llu GEAR 0 \"neutral\" 15 \"invalid\" ;\n",
                    dbc_id(m));
      out += line;
    }
  return out;
}

std::string describe_vehicle(std::uint64_t n, const PlantParams& p, const BusLayout& bus) {
  char b[512];
  const auto& a = p.actuator;
  const auto& c = p.controller;
  std::snprintf(
      b, sizeof b,
      "vehicle %llu: %.0f kg, wheelbase %.2f m, tire r0 %.3f m, %d gears, axle %.2f, %d teeth, "
      "ABS %s%s, tire law %s, cam 0-%.2f rad (touchpoint at %.2f rad, standby %.2f), i_r %.0f, "
      "%s reference, %s release, lock request %.0f N*m; ids",
      static_cast<unsigned long long>(n), p.tire.mass_kg,
      p.tire.cg_to_front_axle_m + p.tire.cg_to_rear_axle_m, p.tire.unloaded_radius_m[0],
      p.powertrain.gear_count, p.driveline.front_diff_ratio, p.sensors.tone_wheel_teeth,
      p.sensors.abs_method == AbsSpeedMethod::kCountingWindow ? "counting window" : "edge period",
      p.sensors.abs_filter_tau_s > 0.0 ? " + low-pass" : "",
      p.tire.law == TireLaw::kExponential ? "exponential" : "magic formula", a.theta2_max_rad,
      invert([&](double t) { return ball_at(a, t); }, a.touchpoint_initial_m, a.theta2_min_rad,
             a.theta2_max_rad),
      c.standby_theta2_rad, a.reduction_ratio,
      c.profile == ReferenceProfile::kRateLimited ? "rate-limited" : "low-pass",
      c.release == ReleaseStrategy::kSpringReturn ? "spring-return" : "position-controlled",
      c.lock_request_nm);
  std::string out = b;
  for (const BusMessage& m : bus.messages) {
    std::snprintf(b, sizeof b, " %s 0x%X%s%s", m.name.c_str(), m.id, m.extended ? "x" : "",
                  m.motorola ? "(M)" : "");
    out += b;
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// The maker's design data.

namespace {

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

void set(YAML::Node parent, const char* key, const std::string& value, const std::string& where) {
  if (!parent[key]) throw std::runtime_error("example configuration has no " + where + "." + key);
  parent[key] = value;
}

// The bus's counters and checksums as the configuration's `integrity` list; not a sequence when
// the bus has none.
YAML::Node design_integrity(const BusLayout& bus) {
  YAML::Node list;
  for (const BusMessage& m : bus.messages) {
    YAML::Node e(YAML::NodeType::Map);
    for (const BusSignal& s : m.signals) {
      YAML::Node field(YAML::NodeType::Map);
      field.SetStyle(YAML::EmitterStyle::Flow);
      if (s.role == "integrity:counter") {
        field["signal"] = s.name;
        e["counter"] = field;
      } else if (s.role == "integrity:checksum") {
        field["algorithm"] = m.checksum;
        field["signal"] = s.name;
        if (m.checksum_init != 0) field["init"] = m.checksum_init;
        if (m.checksum_id_length) {
          field["include_id"] = true;
          field["include_length"] = true;
        }
        e["checksum"] = field;
      }
    }
    if (e.size() == 0) continue;
    YAML::Node entry(YAML::NodeType::Map);
    entry["message"] = m.name;
    for (const char* k : {"counter", "checksum"})
      if (e[k]) entry[k] = e[k];
    list.push_back(entry);
  }
  return list;
}

}  // namespace

std::string write_design_yaml(std::uint64_t n, const PlantParams& p, const BusLayout& bus,
                              const std::string& example_yaml, const std::string& dbc_file) {
  YAML::Node root = YAML::Load(example_yaml);
  for (const char* k : {"vehicle", "tires", "actuator", "inputs", "estimators"})
    if (!root[k] || !root[k].IsMap())
      throw std::runtime_error(std::string("example configuration has no '") + k + "' mapping");
  Rng r = vstream(n, kDesign);
  root["dbc"] = dbc_file;

  // Inputs: every role by the DBC's message and signal (period from GenMsgCycleTime), but
  // TRANS_SPEEDS's: the bus has a torque ratio, and the drive's frames stay those of a bus
  // without them (docs/tcsim.md, "The vehicle family").
  YAML::Node inputs(YAML::NodeType::Map);
  for (const BusMessage& m : bus.messages)
    for (const BusSignal& s : m.signals) {
      if (s.role.rfind("ref:", 0) == 0 || s.role.rfind("integrity:", 0) == 0 ||
          m.name == "TRANS_SPEEDS")
        continue;
      YAML::Node e(YAML::NodeType::Map);
      e.SetStyle(YAML::EmitterStyle::Flow);
      e["message"] = m.name;
      e["signal"] = s.name;
      if (s.role == "accel_x") e["timeout_ms"] = 5 * m.period_ms;
      if (s.role == "tire_pressure_front" || s.role == "tire_pressure_rear")
        e["timeout_ms"] = 3 * m.period_ms;
      inputs[s.role] = e;
    }
  root["inputs"] = inputs;
  if (const YAML::Node integrity = design_integrity(bus); integrity.IsSequence())
    root["integrity"] = integrity;

  // Vehicle: design values within their drawing tolerance of the plant's.
  const TireBodyTruth& tb = p.tire;
  YAML::Node v = root["vehicle"];
  char name[64];
  std::snprintf(name, sizeof name, "tcsim-vehicle-%llu", static_cast<unsigned long long>(n));
  set(v, "name", name, "vehicle");
  set(v, "mass_kg", num(tol(r, tb.mass_kg, 0.03)), "vehicle");
  const double wb = tb.cg_to_front_axle_m + tb.cg_to_rear_axle_m;
  const double lf = tol(r, tb.cg_to_front_axle_m, 0.03);
  set(v, "cg_to_front_axle_m", num(lf), "vehicle");
  set(v, "cg_to_rear_axle_m", num(wb - lf), "vehicle");  // the wheelbase is exact
  set(v, "front_diff_ratio", num(p.driveline.front_diff_ratio), "vehicle");
  set(v, "rear_diff_ratio", num(p.driveline.rear_diff_ratio), "vehicle");
  // J_f of (4.2) per axle: both wheels with the shaft behind the differential.
  const double jf = 2.0 * p.driveline.wheel_inertia_kgm2;
  set(v, "front_inertia_kgm2", num(tol(r, jf, 0.10)), "vehicle");
  set(v, "rear_inertia_kgm2", num(tol(r, jf, 0.10)), "vehicle");
  set(v, "drag_product_kg_per_m", num(tol(r, tb.drag_product_kg_per_m, 0.05)), "vehicle");
  set(v, "rolling_a", num(tol(r, tb.rolling_f0, 0.10)), "vehicle");
  set(v, "rolling_b_s2_per_m2", num(tol(r, tb.rolling_f2_s2_per_m2, 0.10)), "vehicle");
  // A tire's rolling resistance is a moment at its wheel (the plant's M_y): physics the maker
  // states, not a value with a tolerance. The differentials are lossless in the plant, so
  // their efficiencies stay the example's 1.
  set(v, "rolling_resistance", "wheels", "vehicle");
  YAML::Node gears(YAML::NodeType::Sequence);
  gears.SetStyle(YAML::EmitterStyle::Flow);
  for (int k = 1; k <= p.powertrain.gear_count; ++k)
    gears.push_back(num(p.powertrain.gear_ratios[k]));
  v["gear_ratios"] = gears;
  // The converter's characteristic as its maker draws it: the speed ratios exact, TR - 1
  // within 5 % of the plant's (one factor for the whole curve), from a stream of its own.
  Rng rc = vstream(n, kConverterDesign);
  const double tr_scale = tol(rc, 1.0, 0.05);
  YAML::Node conv(YAML::NodeType::Map), sr(YAML::NodeType::Sequence), tr(YAML::NodeType::Sequence);
  sr.SetStyle(YAML::EmitterStyle::Flow);
  tr.SetStyle(YAML::EmitterStyle::Flow);
  for (std::size_t k = 0; k < p.powertrain.tc_sr.size(); ++k) {
    sr.push_back(num(p.powertrain.tc_sr[k]));
    tr.push_back(num(1.0 + (p.powertrain.tc_ratio[k] - 1.0) * tr_scale));
  }
  conv["speed_ratio"] = sr;
  conv["torque_ratio"] = tr;
  v["converter"] = conv;

  // Tires: the size's radius (unworn), (4.16)'s coefficients, the placard pressure.
  YAML::Node t = root["tires"];
  double r_new = 0.0, p_cold = 0.0;
  for (int k = 0; k < 4; ++k) {
    r_new = std::max(r_new, tb.unloaded_radius_m[k]);
    p_cold += 0.25 * tb.cold_pressure_kpa[k];
  }
  r_new = tol(r, r_new + 0.0015, 0.005);
  set(t, "undeformed_radius_front_m", num(r_new), "tires");
  set(t, "undeformed_radius_rear_m", num(r_new), "tires");
  const double a_f = tol(r, tb.stiffness_a, 0.05), b_f = tol(r, tb.stiffness_b, 0.05);
  set(t, "stiffness_a_front", num(a_f), "tires");
  set(t, "stiffness_b_front", num(b_f), "tires");
  set(t, "stiffness_a_rear", num(a_f), "tires");
  set(t, "stiffness_b_rear", num(b_f), "tires");
  const double placard = std::round(tol(r, p_cold, 0.03));
  set(t, "nominal_pressure_front_kpa", num(placard), "tires");
  set(t, "nominal_pressure_rear_kpa", num(placard), "tires");
  // C_f, C_r: the tire's slip stiffness at the static axle loads, +-15 %.
  const double fz_f = tb.mass_kg * kGravity * tb.cg_to_rear_axle_m / wb;
  const double fz_r = tb.mass_kg * kGravity * tb.cg_to_front_axle_m / wb;
  set(t, "longitudinal_stiffness_front_n", num(tol(r, tb.slip_stiffness_per_load * fz_f, 0.15)),
      "tires");
  set(t, "longitudinal_stiffness_rear_n", num(tol(r, tb.slip_stiffness_per_load * fz_r, 0.15)),
      "tires");

  // Actuator: the motor's datasheet (within its tolerance of the unit), the cam drawing, the
  // nominal spring rate, the pack's coordinate; no wear, no drift.
  const ActuatorTruth& a = p.actuator;
  YAML::Node ac = root["actuator"];
  set(ac, "motor_inertia_kgm2", num(tol(r, a.motor_inertia_kgm2, 0.10)), "actuator");
  set(ac, "motor_damping_nms", num(tol(r, a.motor_damping_nms, 0.15)), "actuator");
  set(ac, "motor_resistance_ohm", num(tol(r, a.motor_resistance_ohm, 0.07)), "actuator");
  set(ac, "motor_inductance_h", num(tol(r, a.motor_inductance_h, 0.10)), "actuator");
  const double kt = tol(r, a.torque_constant_nm_per_a, 0.05);
  set(ac, "torque_constant_nm_per_a", num(kt), "actuator");
  set(ac, "back_emf_v_s_per_rad", num(kt), "actuator");
  set(ac, "supply_voltage_v", num(a.supply_voltage_v), "actuator");
  set(ac, "reduction_ratio", num(a.reduction_ratio), "actuator");
  const double eta = tol(r, 0.5 * (a.efficiency_forward + a.efficiency_backward), 0.05);
  const double eta3 = std::cbrt(eta);
  set(ac, "reduction_efficiency", num(eta3), "actuator");
  set(ac, "lever_efficiency", num(eta3), "actuator");
  set(ac, "ramp_efficiency", num(eta3), "actuator");
  set(ac, "lever_ratio", "1", "actuator");
  const double lift = tol(r, 1.0, 0.01);  // profile tolerance: the lift within +-1 %
  YAML::Node cam(YAML::NodeType::Sequence);
  cam.SetStyle(YAML::EmitterStyle::Flow);
  for (double h : {a.cam_h0, a.cam_h1, a.cam_h2, a.cam_h3}) cam.push_back(num(lift * h));
  ac["cam_poly_m"] = cam;
  const double k_br = tol(r, a.ball_ramp_gain, 0.02);
  const double b_br = a.ball_ramp_offset_m + 0.05e-3 * r.uniform(-1.0, 1.0);
  set(ac, "ball_ramp_gain", num(k_br), "actuator");
  set(ac, "ball_ramp_offset_m", num(b_br), "actuator");
  // The design touchpoint (an unworn pack: 0-0.1 mm short of this unit's) and the cam angle there.
  const double x_c0 = a.touchpoint_initial_m - r.uniform(0.0, 0.1e-3);
  const auto xb_design = [&](double th) {
    return k_br * lift * (((a.cam_h3 * th + a.cam_h2) * th + a.cam_h1) * th + a.cam_h0) + b_br;
  };
  const double th_c0 = invert(xb_design, x_c0, a.theta2_min_rad, a.theta2_max_rad);
  const double g1 = lift * cam_slope_at(a, th_c0);
  set(ac, "cam_slope_m_per_rad", num(g1), "actuator");
  set(ac, "cam_intercept_m", num((xb_design(th_c0) - b_br) / k_br - g1 * th_c0), "actuator");
  set(ac, "operating_cam_rad", num(th_c0), "actuator");
  const double k_c = tol(r, a.clutch_stiffness_n_per_m, 0.10);
  set(ac, "clutch_stiffness_n_per_m", num(k_c), "actuator");
  // The spring drawing's progression k_c2 of F_N = k_c e (1 + k_c2 e), +-10 % like its rate.
  Rng rsp = vstream(n, kDesignSpring);
  set(ac, "clutch_spring_progression_per_m", num(tol(rsp, a.spring_progression_per_m, 0.10)),
      "actuator");
  set(ac, "nominal_touchpoint_m", num(x_c0), "actuator");
  // (2.15) with r_b tan(beta) / i_s = k_br k_cam, so it equals the load stiffness by virtual
  // work, K = k_c (k_br g')^2 / (i_r^2 eta), at the operating angle.
  const double r_b = 0.05;
  set(ac, "ball_orbit_radius_m", num(r_b), "actuator");
  set(ac, "ramp_angle_deg", num(std::atan(k_br * g1 / r_b) * 180.0 / kPi), "actuator");
  set(ac, "load_stiffness_nm_per_rad",
      num(k_c * (k_br * g1) * (k_br * g1) / (a.reduction_ratio * a.reduction_ratio * eta)),
      "actuator");
  const double cam_off = a.cam_sensor_offset_v + 0.010 * r.uniform(-1.0, 1.0);
  const double cam_gain = tol(r, a.cam_sensor_gain_v_per_rad, 0.01);
  set(ac, "cam_sensor_offset_v", num(cam_off), "actuator");
  set(ac, "cam_sensor_gain_v_per_rad", num(cam_gain), "actuator");

  // Estimators: the example's (the project's defaults), with the keys that are this
  // vehicle's geometry.
  YAML::Node es = root["estimators"];
  set(es["clutch_state"], "open_below_cam_v", num(cam_off + cam_gain * th_c0),
      "estimators.clutch_state");
  YAML::Node tp = es["touchpoint"];
  set(tp, "touchpoint_min_m", num(x_c0 - 0.5e-3), "estimators.touchpoint");
  set(tp, "touchpoint_max_m", num(x_c0 + 1.0e-3), "estimators.touchpoint");
  const ClutchTruth& c = p.clutch;
  YAML::Node fr = es["friction"];
  set(fr, "surfaces", num(c.surfaces), "estimators.friction");
  set(fr, "inner_radius_m", num(c.inner_radius_m + 0.2e-3 * r.uniform(-1.0, 1.0)),
      "estimators.friction");
  set(fr, "outer_radius_m", num(c.outer_radius_m + 0.2e-3 * r.uniform(-1.0, 1.0)),
      "estimators.friction");
  set(fr["table"], "initial_value", num(tol(r, 0.5 * (c.mu0 + c.mu1), 0.10)),
      "estimators.friction.table");

  YAML::Emitter em;
  em << root;
  std::string refs;
  for (const BusMessage& m : bus.messages)
    for (const BusSignal& s : m.signals) {
      if (s.role == "ref:speed") refs += "#   --speed-ref " + m.name + "." + s.name + "\n";
      if (s.role == "ref:torque") refs += "#   --torque-ref " + m.name + "." + s.name + "\n";
    }
  std::snprintf(name, sizeof name, "%llu", static_cast<unsigned long long>(n));
  return std::string("# tcsim vehicle ") + name + ": the maker's design data (tcsim --vehicle " +
         name +
         " --write-vehicle DIR), values within their\n"
         "# drawing tolerances of the vehicle's own (docs/tcsim.md, The vehicle family). The "
         "estimator sections\n# are config/examples/example_4wd.yaml's, with this vehicle's "
         "geometry.\n# The calibration car's reference instruments, for tcestd calibrate:\n" +
         refs + em.c_str() + "\n";
}

}  // namespace tcestd::sim
