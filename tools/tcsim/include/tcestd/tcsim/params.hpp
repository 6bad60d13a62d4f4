// The TRUE parameters of the simulated vehicle: the plant's own, not the estimators'.
//
// The estimators read nominal values from the vehicle configuration (config/examples/
// example_4wd.yaml, Table 3.1 and Table 4.1 where the text gives them). A real vehicle differs
// from its nominal model in most of them: tires wear and run at their own pressure, motors and
// springs have tolerances, friction and efficiency depend on load and direction. The plant
// therefore keeps its own values here; docs/tcsim.md lists each one beside the nominal value.
// Design ratios that are exact on a real vehicle (gear and differential ratios, tooth counts)
// equal the nominal ones.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace tcestd::sim {

inline constexpr double kGravity = 9.80665;  ///< (m/s^2)
inline constexpr double kRpmPerRadps = 60.0 / (2.0 * 3.14159265358979323846);

/// Clutch actuator, Chapter 2 (eqs. 2.1-2.16), with the nonlinearities the linear model leaves
/// out: cubic cam (3.3), stiffening clutch spring, return spring, direction-dependent
/// efficiency, ball-ramp friction (GKF with true stiction, 2.32-2.33).
struct ActuatorTruth {
  // DC motor (2.1)-(2.2); Table 3.1 gives the nominal values, a real motor is a few % off.
  double motor_inertia_kgm2 = 7.3e-5;        ///< (kg m^2) J_m, nominal 7.0e-5
  double motor_damping_nms = 1.25e-3;        ///< (N m s) b_1, nominal 1.17e-3
  double motor_resistance_ohm = 0.262;       ///< (ohm) R, nominal 0.25 (winding + leads)
  double motor_inductance_h = 0.480e-3;      ///< (H) L, nominal 0.495e-3
  double torque_constant_nm_per_a = 0.0352;  ///< (N m/A) K_t, nominal 0.036
  double back_emf_v_s_per_rad = 0.0352;      ///< (V s/rad) K_e = K_t in SI units
  double supply_voltage_v = 12.0;            ///< (V) H-bridge saturation
  // Mechanism: reduction gear (2.3)-(2.4), cam (2.5)/(3.3), lever and ball ramp (2.7).
  double reduction_ratio = 50.0;  ///< (1) i_r, exact (tooth counts)
  /// (1) efficiency motor -> ball ramp when the motor drives the load (eta_r eta_s eta_p of
  /// 2.15); nominal 0.9 * 0.9 * 0.95 = 0.77.
  double efficiency_forward = 0.752;
  /// (1) efficiency when the springs back-drive the motor (releasing); lower than forward.
  double efficiency_backward = 0.70;
  /// (m) cam profile g(theta_2) = h3 t^3 + h2 t^2 + h1 t + h0, eq. (3.3). Near engagement
  /// (theta_2 0.6-1.2 rad) the slope is 0.0091-0.0102 m/rad, the nominal k_cam = 0.01 of (2.6).
  double cam_h3 = 0.002315, cam_h2 = -0.006917, cam_h1 = 0.016, cam_h0 = 0.0;
  double ball_ramp_gain = 0.25;          ///< (1) k_br of (2.7): r_b tan(beta) / lever arm
  double ball_ramp_offset_m = -0.40e-3;  ///< (m) b_br of (2.7)
  double theta2_min_rad = 0.0;           ///< (rad) end stops of the cam shaft
  double theta2_max_rad = 1.45;
  // Clutch pack and springs (2.8)-(2.11).
  double touchpoint_initial_m = 1.560e-3;    ///< (m) x_ct at the start: a medium-wear clutch
  double clutch_stiffness_n_per_m = 1.85e7;  ///< (N/m) k_c far above the knee, nominal 2e7
  /// (m) knee of the stiffening spring: F_N = k_c (e - e_k (1 - exp(-e/e_k))); slope 0 at the
  /// touchpoint, k_c beyond. The linear model (2.11) fitted beyond the knee sees x_ct + e_k.
  double spring_knee_m = 0.03e-3;
  /// (1/m) progression of the pack beyond the knee: F_N is multiplied by (1 + e p), so the
  /// stiffness grows with the compression e; 0 keeps k_c constant beyond the knee.
  double spring_progression_per_m = 0.0;
  double return_spring_preload_n = 120.0;     ///< (N) ball-ramp return spring, axial
  double return_spring_rate_n_per_m = 3.0e4;  ///< (N/m)
  // Ball-ramp friction, axial-equivalent (2.28), GKF (2.32) with load-dependent levels.
  double friction_coulomb_n = 40.0;           ///< (N) F_c at zero clutch load
  double friction_coulomb_per_load = 0.015;   ///< (1) F_c grows with F_N (docs/tcsim.md, Choices)
  double friction_stiction_n = 60.0;          ///< (N) F_s at zero load
  double friction_stiction_per_load = 0.022;  ///< (1)
  double stribeck_velocity_mps = 1.0e-3;      ///< (m/s) v_s
  double stribeck_exponent = 2.0;             ///< (1) delta
  double viscous_n_s_per_m = 2000.0;          ///< (N s/m) F_v
  double stick_velocity_mps = 2.0e-6;         ///< (m/s) below this a ball counts as stopped
  // Touchpoint drift: x_ct = x_c0 + x_0 grows with wear, shrinks as the pack warms.
  double wear_per_engagement_m = 0.4e-6;            ///< (m) per engagement
  double wear_per_kj_m = 0.05e-6;                   ///< (m) per kJ of slip energy
  double touchpoint_temp_coeff_m_per_k = -0.24e-6;  ///< (m/K) thermal growth of the pack
  double reference_temp_c = 60.0;                   ///< (degC) temperature of touchpoint_initial_m
  // Cam position sensor: volts = offset + gain * theta_2, end-of-line calibrated (= nominal).
  double cam_sensor_offset_v = 0.5;
  double cam_sensor_gain_v_per_rad = 3.0;
  friend bool operator==(const ActuatorTruth&, const ActuatorTruth&) = default;
};

/// Transfer-case clutch (6.1)-(6.2) and its true friction curve.
struct ClutchTruth {
  int surfaces = 12;              ///< (1) n_c
  double inner_radius_m = 0.054;  ///< (m) R_ci
  double outer_radius_m = 0.070;  ///< (m) R_co; R_ceff = 0.062 m (6.2)
  // mu(s, T) = [mu0 + (mu1 - mu0)(1 - exp(-s/s0)) + mu_v s] (1 - k_T (T - T_ref)), s in rpm.
  double mu0 = 0.095;                   ///< (1) kinetic mu as slip -> 0
  double mu1 = 0.122;                   ///< (1)
  double mu_s0_rpm = 6.0;               ///< (rpm)
  double mu_per_rpm = 1.0e-4;           ///< (1/rpm)
  double mu_temp_coeff_per_k = 1.5e-3;  ///< (1/K)
  double mu_ref_temp_c = 60.0;
  double mu_static = 0.104;               ///< (1) breakaway coefficient of a locked clutch
  double drag_nm_per_radps = 0.02;        ///< (N m s) viscous drag of the open wet clutch
  double heat_capacity_j_per_k = 1500.0;  ///< (J/K) pack and the oil around it
  double cooling_w_per_k = 15.0;          ///< (W/K) to the transfer-case oil
  double oil_temp_c = 55.0;               ///< (degC)
  double initial_temp_c = 55.0;
  friend bool operator==(const ClutchTruth&, const ClutchTruth&) = default;
};

/// Engine, torque converter and gearbox (Ch. 5's propulsion system, Fig. 5.2).
struct PowertrainTruth {
  double engine_inertia_kgm2 = 0.22;  ///< (kg m^2) crank, flywheel, converter pump
  /// Full-load torque (N m) at the engine speeds of full_load_rpm.
  std::array<double, 7> full_load_rpm = {600, 1000, 1500, 2500, 4000, 5000, 5800};
  std::array<double, 7> full_load_nm = {260, 330, 420, 490, 520, 480, 420};
  double friction_nm = 18.0;          ///< (N m) engine friction at 0 rpm
  double friction_nm_per_krpm = 9.0;  ///< (N m per 1000 rpm)
  double torque_lag_s = 0.08;         ///< (s) manifold filling
  double idle_rpm = 700.0;
  double rev_limit_rpm = 5900.0;
  // Torque converter: pump torque = c(SR) w_e^2, turbine torque = TR(SR) * pump torque.
  std::array<double, 7> tc_sr = {0.0, 0.5, 0.8, 0.9, 0.95, 0.98, 1.0};
  std::array<double, 7> tc_capacity = {0.0114, 0.0108, 0.0090, 0.0068, 0.0042, 0.0018, 0.0};
  std::array<double, 7> tc_ratio = {2.05, 1.55, 1.12, 1.0, 1.0, 1.0, 1.0};
  double tc_overrun_nm_per_radps2 = 0.004;  ///< coast: T = -k (w_t^2 - w_e^2)
  double turbine_inertia_kgm2 = 0.07;
  double lockup_capacity_nm = 900.0;  ///< (N m) torque-converter lock-up clutch
  double lockup_min_speed_mps = 14.0;
  int lockup_min_gear = 4;
  /// Gear ratios, exact and equal to the vehicle configuration's (index 0 unused).
  std::array<double, 9> gear_ratios = {0.0, 4.70, 2.99, 2.15, 1.77, 1.52, 1.28, 1.00, 0.85};
  int gear_count = 8;
  double output_inertia_kgm2 = 0.05;  ///< transmission output, transfer-case drum, rear shaft
  double spin_loss_nm = 3.0;          ///< (N m) at the output, drag of the gearbox
  double spin_loss_nm_per_radps = 0.02;
  double upshift_speed_mps[8] = {4.0, 7.5, 11.0, 14.5, 18.0, 22.0, 26.0, 1e9};  ///< light pedal
  double shift_pedal_gain = 0.9;         ///< thresholds grow by this fraction at full pedal
  double downshift_fraction = 0.62;      ///< downshift at this fraction of the upshift speed
  double shift_inertia_phase_s = 0.30;   ///< (s) target duration of the ratio change
  double shift_torque_reduction = 0.45;  ///< engine torque kept during an upshift's inertia phase
  friend bool operator==(const PowertrainTruth&, const PowertrainTruth&) = default;
};

/// Differentials, shafts, wheels and brakes.
struct DrivelineTruth {
  double front_diff_ratio = 3.09;          ///< (1) i_fd, exact, Table 4.1
  double rear_diff_ratio = 3.09;           ///< (1) i_rd, exact
  double front_shaft_inertia_kgm2 = 0.03;  ///< clutch hub, chain, front propeller shaft
  double wheel_inertia_kgm2 = 1.15;    ///< (kg m^2) per wheel with its half of the axle (J_f = 2.3
                                       ///< per axle against the nominal 1.6)
  double brake_nm_max_front = 4200.0;  ///< (N m) per wheel at full pedal
  double brake_nm_max_rear = 2300.0;
  double brake_lag_s = 0.12;
  double brake_switch_threshold = 0.03;  ///< pedal fraction where the switch closes
  friend bool operator==(const DrivelineTruth&, const DrivelineTruth&) = default;
};

/// Shape of a tire's longitudinal force law F(kappa), with peak D and slip stiffness C_k.
enum class TireLaw : std::uint8_t {
  kMagicFormula,  ///< D sin(C atan(B k - E (B k - atan(B k)))), B = C_k / (C D): a peak, then less
  kExponential,   ///< D (1 - exp(-C_k |k| / D)) sign(k): saturates at D without a peak
};

/// Tires (Pacejka magic formula) and body.
struct TireBodyTruth {
  double mass_kg = 2985.0;           ///< (kg) 2,949 nominal plus a driver and fuel
  double cg_to_front_axle_m = 1.63;  ///< (m) nominal 1.60
  double cg_to_rear_axle_m = 1.92;   ///< (m) nominal 1.95
  double sprung_fraction = 0.85;
  double sprung_cg_height_m = 0.82;
  double unsprung_cg_height_m = 0.40;
  double pitch_inertia_kgm2 = 4600.0;
  double pitch_stiffness_nm_per_rad = 2.4e5;
  double pitch_damping_nms_per_rad = 2.6e4;
  double drag_product_kg_per_m = 0.83;   ///< (kg/m) C_a rho_a A_a, nominal 0.7965
  double rolling_f0 = 0.0125;            ///< (1) nominal a_r 0.0136
  double rolling_f2_s2_per_m2 = 5.6e-7;  ///< (s^2/m^2) nominal b_r 5.18e-7
  /// Unloaded radii FL, FR, RL, RR (m): worn tires, slightly different per corner.
  std::array<double, 4> unloaded_radius_m = {0.4078, 0.4072, 0.4061, 0.4056};
  double radius_growth_coeff = 1.2e-3;  ///< r0 (1 + q (w r0 / 30 m/s)^2): centrifugal growth
  /// Vertical stiffness (4.16) with the tire's own coefficients, in kgf/mm with p in kPa, and a
  /// progressive term: k = k(p) (1 + z / z_prog).
  double stiffness_tp = 507.94;
  double stiffness_a = 4.3e-4;
  double stiffness_b = 3.6;
  double stiffness_progressive_m = 0.08;
  double effective_radius_factor = 0.31;  ///< r_e = r0 - f z; (4.12) takes f = 1/3
  std::array<double, 4> cold_pressure_kpa = {236.0, 234.0, 246.0, 244.0};
  double hot_pressure_rise = 0.07;  ///< fraction the pressure rises when the tires are warm
  double tire_warmup_s = 900.0;     ///< time constant of that rise while driving
  // The force law per wheel; the magic formula F = D sin(C atan(B k - E (B k - atan(B k)))),
  // with the peak D and slip stiffness C_k below (the exponential law uses D and C_k only).
  TireLaw law = TireLaw::kMagicFormula;
  double mf_c = 1.65;
  double mf_e = 0.20;
  double mf_mu_peak = 1.05;               ///< on a dry road (scaled by the road's mu)
  double mf_mu_load_sens = -0.08;         ///< peak mu change per unit of dfz
  double slip_stiffness_per_load = 17.0;  ///< C_k / F_z at the nominal load (1)
  double slip_stiffness_load_sens = -0.12;
  double nominal_load_n = 7000.0;  ///< F_z0
  double relaxation_length_m = 0.35;
  double low_speed_damping_n_s_per_m = 8000.0;
  double low_speed_mps = 3.0;
  friend bool operator==(const TireBodyTruth&, const TireBodyTruth&) = default;
};

/// How an ABS module turns tone-wheel edges into a speed (docs/tcsim.md "The vehicle family").
enum class AbsSpeedMethod : std::uint8_t {
  /// Teeth between the last edge of the previous report and the last edge of this one, over
  /// the time between those edges: lag about half a report period.
  kEdgePeriod,
  /// The edges inside a fixed window (the report period) alone: the teeth between its first
  /// and last edge over their time, one interval per window unused; below two edges in a
  /// window the speed only decays. Lag about half a report period.
  kCountingWindow,
};

/// Sensors as production ECUs have them.
struct SensorTruth {
  int tone_wheel_teeth = 48;
  double tooth_pitch_error_sd = 0.0015;  ///< (fraction of a pitch) per tooth, fixed per wheel
  /// (fraction of a pitch) once-per-revolution runout of the edges: 0.004 rad at 48 teeth.
  double runout_amplitude = 0.030557749073643906;
  AbsSpeedMethod abs_method = AbsSpeedMethod::kEdgePeriod;
  /// (s) time constant of the ABS module's low-pass on the speed it sends; 0: none.
  double abs_filter_tau_s = 0.0;
  double edge_timer_resolution_s = 1.0e-6;
  double edge_jitter_sd_s = 1.5e-6;
  double abs_zero_speed_timeout_s = 0.25;
  double accel_bias_mps2 = 0.04;
  double accel_noise_sd_mps2 = 0.02;
  double accel_vibration_sd_per_mps = 0.0015;
  double accel_tau_s = 0.012;
  double engine_torque_gain_error = 0.03;  ///< ECM's model reads 3 % high
  double engine_torque_offset_nm = 4.0;
  double engine_torque_noise_nm = 1.5;
  double engine_torque_shift_error = 0.35;  ///< fraction of a shift's torque cut not reported
  double voltage_noise_sd_v = 0.02;
  double voltage_adc_step_v = 32.0 / 4096.0;  ///< 12-bit over +-16 V
  double cam_noise_sd_v = 0.003;
  double cam_adc_step_v = 5.0 / 1024.0;  ///< 10-bit over 0-5 V
  double pressure_error_kpa = 1.5;
  double steer_noise_sd_rad = 0.002;
  double yaw_noise_sd_radps = 0.002;
  // Reference instruments of a calibration car (docs/tcsim.md): sent only when the DBC has
  // their messages; no input role reads them, they are for calibration and evaluation.
  /// Front propeller-shaft torque sensor (strain-gauge telemetry, as 4.4's measured T_f).
  double torque_sensor_noise_nm = 2.0;      ///< (N m) white noise per sample
  double torque_sensor_gain_error = 0.005;  ///< (1) gain error of the calibrated sensor
  double torque_sensor_tau_s = 0.005;       ///< (s) anti-alias low-pass of the telemetry
  /// GNSS (Doppler) ground speed, a VBOX-like reference at 100 Hz.
  double gnss_speed_noise_mps = 0.03;  ///< (m/s) white noise per sample (0.1 km/h)
  // CAN timing.
  double bitrate_bps = 500e3;
  double tx_jitter_s = 0.3e-3;
  double clock_drift_ppm = 40.0;  ///< per ECU, drawn within +- this
  friend bool operator==(const SensorTruth&, const SensorTruth&) = default;
};

/// How the controller moves its cam-angle reference to a changed request.
enum class ReferenceProfile : std::uint8_t {
  kLowPass,      ///< first-order low-pass with reference_tau_s, engaging and releasing
  kRateLimited,  ///< a ramp at engage_rate_rad_per_s up and release_rate_rad_per_s down
};

/// How the controller opens the clutch.
enum class ReleaseStrategy : std::uint8_t {
  kPositionControl,  ///< the position loop drives the cam back to the standby angle
  /// The motor is left unpowered and the springs back-drive it until the cam is within
  /// spring_return_band_rad of the reference; the position loop takes over from there.
  kSpringReturn,
};

/// The actuator's production position controller and the 4WD torque-split logic.
struct ControllerTruth {
  double rate_hz = 1000.0;
  double kp_v_per_rad = 60.0;
  double ki_v_per_rad_s = 400.0;
  double kd_v_s_per_rad = 0.9;
  double derivative_tau_s = 0.003;
  double reference_tau_s = 0.05;  ///< low-pass of the 10 Hz reference (Ch. 3)
  double request_rate_hz = 10.0;
  double standby_theta2_rad = 0.45;    ///< pre-position below the touchpoint when open
  double brake_hold_band_rad = 0.010;  ///< (rad) 30 mV of cam sensor
  double brake_settle_s = 0.25;
  // The controller's own (nominal) model to turn a torque request into a cam angle.
  double nominal_mu = 0.11;
  double nominal_surfaces = 12;
  double nominal_radius_m = 0.062;
  double nominal_stiffness_n_per_m = 2.0e7;  ///< (N/m) k_c of the controller's model
  /// (m/rad, m) the controller's affine cam and ball ramp: x_b = gain * theta_2 + offset
  /// ((2.6)-(2.7) with k_cam = 0.01 m/rad and k_br = 0.25).
  double nominal_ball_gain_m_per_rad = 0.0025;
  double nominal_ball_offset_m = 0.0;
  /// (m) error of the production touchpoint learning: it believes x_ct plus this.
  double touchpoint_belief_error_m = -20e-6;
  double max_theta2_rad = 1.40;  ///< (rad) largest cam angle the controller requests
  double lock_request_nm = 1600.0;
  ReferenceProfile profile = ReferenceProfile::kLowPass;
  double engage_rate_rad_per_s = 0.0;   ///< (rad/s) kRateLimited only
  double release_rate_rad_per_s = 0.0;  ///< (rad/s) kRateLimited only
  ReleaseStrategy release = ReleaseStrategy::kPositionControl;
  double spring_return_band_rad = 0.0;  ///< (rad) kSpringReturn only
  /// End-stop learn at key-on: the motor drives theta_2 towards its 0 end stop at
  /// home_voltage_v until the cam stalls, holds there home_hold_s, then goes to standby.
  bool home_at_start = false;
  double home_voltage_v = 2.0;   ///< (V) magnitude of the homing voltage
  double home_stall_s = 0.2;     ///< (s) the cam still this long is a stall
  double home_hold_s = 0.3;      ///< (s) held against the stop after the stall
  double home_timeout_s = 10.0;  ///< (s) homing gives up after this
  friend bool operator==(const ControllerTruth&, const ControllerTruth&) = default;
};

struct PlantParams {
  ActuatorTruth actuator;
  ClutchTruth clutch;
  PowertrainTruth powertrain;
  DrivelineTruth driveline;
  TireBodyTruth tire;
  SensorTruth sensors;
  ControllerTruth controller;
  double actuator_dt_s = 1.0e-4;  ///< (s) 10 kHz: the motor's L/R is about 2 ms
  int actuator_substeps = 5;      ///< driveline step = 5 actuator steps (2 kHz)
  /// Field by field (the family's tests compare vehicle 0 with the default).
  friend bool operator==(const PlantParams&, const PlantParams&) = default;
};

}  // namespace tcestd::sim
