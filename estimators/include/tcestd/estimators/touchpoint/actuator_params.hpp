// Clutch actuator parameters of Chapter 2 (eqs. 2.1-2.16) and Table 3.1. The touchpoint
// estimators are built on them; values not in the text are assumed (see docs/parameters.md)
// and have to be calibrated per vehicle.
#pragma once

#include <array>
#include <cmath>
#include <limits>

namespace tcestd::est {

struct ActuatorParams {
  // DC motor, eqs. (2.1)-(2.2), Table 3.1. The table swaps the labels of the torque and
  // back-EMF constants; both are 0.036 in SI units (docs/equations.md "Slips in the text").
  double motor_inertia_kgm2 = 7e-5;         ///< (kg m^2) J_m
  double motor_damping_nms = 1.17e-3;       ///< (N m s) b_1
  double motor_resistance_ohm = 0.25;       ///< (ohm) R
  double motor_inductance_h = 0.495e-3;     ///< (H) L
  double torque_constant_nm_per_a = 0.036;  ///< (N m/A) K_t (the text's K_m in 2.2)
  double back_emf_v_s_per_rad = 0.036;      ///< (V s/rad) K_e
  double supply_voltage_v = 12.0;           ///< (V) saturation of the motor voltage; assumed
  // Mechanism, eqs. (2.3)-(2.16); all assumed.
  double reduction_ratio = 50.0;      ///< (1) i_r, motor to cam shaft
  double reduction_efficiency = 0.9;  ///< (1) eta_r
  double lever_ratio = 1.0;           ///< (1) i_s, shaft 2 to shaft 3 equivalent ratio
  double lever_efficiency = 0.9;      ///< (1) eta_s
  double ramp_efficiency = 0.95;      ///< (1) eta_p
  double cam_slope_m_per_rad = 0.01;  ///< (m/rad) k_cam of (2.6)
  double cam_intercept_m = 0.0;       ///< (m) b_cam of (2.6)
  /// (m, m/rad, m/rad^2, m/rad^3) the cam profile g(theta_2) = h_0 + h_1 p + h_2 p^2 + h_3 p^3
  /// of (3.3), the nonlinear (2.5) of Fig. 2.4. NaN h_0 (the default): the affine (2.6),
  /// h_0 = b_cam, h_1 = k_cam (cam_polynomial resolves it). Used by both schemes: the adaptive one
  /// keeps the linear (2.19) for the dynamics (the tangent at operating_cam_rad) and feeds the
  /// cam's departure from that tangent through G_d(z) as a known load (docs/touchpoint.md).
  std::array<double, 4> cam_poly_m{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0.0};
  /// (rad) theta_2 at which (2.16) is the tangent of the cam: K and d are the load's slope and
  /// intercept there. Only matters with a nonlinear cam; NaN: the angle of x_c0.
  double operating_cam_rad = std::numeric_limits<double>::quiet_NaN();
  /// false: the force at the ball reaches the motor through the constant c_f of (2.15) at
  /// operating_cam_rad (the text's affine cam); true: through the cam's local slope, by virtual
  /// work c_f l(theta_2)/l(theta_op) with l = k_br g'(theta_2)/i_r of (3.3), as
  /// `calibrate-actuator` fits the bench (docs/touchpoint.md "The lever follows the cam").
  bool lever_follows_cam = false;
  double ball_ramp_gain = 0.25;           ///< (1) k_br of (2.7)
  double ball_ramp_offset_m = 0.0;        ///< (m) b_br of (2.7)
  double ball_orbit_radius_m = 0.05;      ///< (m) r_b of (2.13)
  double ramp_angle_rad = 0.0873;         ///< (rad) beta of (2.12), 5 degrees
  double clutch_stiffness_n_per_m = 2e7;  ///< (N/m) k_c of (2.11)
  /// (1/m) progression k_c2 of a progressive spring, F_N = k_c e (1 + k_c2 e) with e = x_b - x_ct;
  /// 0 is (2.11). The friction stage's F_N takes it; the touchpoint schemes keep the straight
  /// (2.11) beyond the knee, whose slope the identified K carries (clutch_spring.hpp).
  double clutch_spring_progression_per_m = 0.0;
  /// (m) knee e_k of the pack's soft first contact: F_N = k_c (e - e_k (1 - e^{-e/e_k})) times
  /// the progression (clutch_spring.hpp). 0 is (2.11); with a knee x_ct is where F_N starts,
  /// e_k below where a straight spring fitted beyond the knee would start.
  double clutch_spring_knee_m = 0.0;
  double nominal_touchpoint_m = 1.5e-3;  ///< (m) x_c0 of (2.8)
  /// (N m/rad) load stiffness K at the motor (at operating_cam_rad), identified from the actuator's
  /// own signals
  /// (`tcestd calibrate-actuator`, docs/touchpoint.md); 0 = K from the geometry by (2.15).
  /// When set, the force-to-torque factor c_f of (2.15) follows as K / (k_c dx_b/dtheta_1), so
  /// (2.16) and the friction torque stay consistent with it.
  double load_stiffness_nm_per_rad = 0.0;
  // Cam position sensor: volts = offset + gain * theta_2.
  double cam_sensor_offset_v = 0.5;        ///< (V) output at theta_2 = 0
  double cam_sensor_gain_v_per_rad = 3.0;  ///< (V/rad)
};

/// The cam profile g(theta_2) of (3.3) the actuator model and both schemes use, h_0..h_3:
/// cam_poly_m when all four are finite, else the affine (2.6), h_0 = b_cam, h_1 = k_cam.
inline std::array<double, 4> cam_polynomial(const ActuatorParams& p) {
  const auto& c = p.cam_poly_m;
  if (std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]) && std::isfinite(c[3]))
    return c;
  return {p.cam_intercept_m, p.cam_slope_m_per_rad, 0.0, 0.0};
}

}  // namespace tcestd::est
