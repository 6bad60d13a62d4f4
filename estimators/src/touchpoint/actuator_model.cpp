#include "tcestd/estimators/touchpoint/actuator_model.hpp"

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

namespace tcestd::est {

namespace s = actuator_state;

ActuatorModel::ActuatorModel(const ActuatorParams& p) : p_(p) {
  poly_ = cam_polynomial(p);
  // The tangent of the cam at the operating angle: (2.16) is linear in theta_1 there.
  theta_op_ = 0.0;  // ball_m() needs no tangent
  slope_op_ = ball_per_motor_rad_at_m(0.0);
  intercept_op_ = ball_m(0.0);
  theta_op_ = std::isfinite(p.operating_cam_rad) ? p.operating_cam_rad
                                                 : cam_angle_at_ball_rad(p.nominal_touchpoint_m);
  slope_op_ = ball_per_motor_rad_at_m(theta_op_);
  intercept_op_ = ball_m(theta_op_) - slope_op_ * motor_angle_rad(theta_op_);
  // eq. (2.15): T_l1 = F_b r_b / (i_r i_s eta_r eta_s eta_p), with 3 F_b = F_N tan(beta)
  // (2.12) summed over the three balls (2.13).
  c_f_m_ = p.ball_orbit_radius_m * std::tan(p.ramp_angle_rad) /
           (p.lever_ratio * p.reduction_ratio * p.reduction_efficiency * p.lever_efficiency *
            p.ramp_efficiency);
  k_c_c_f_ = p.clutch_stiffness_n_per_m * c_f_m_;
  // eq. (2.16): K = k_c r_b tan(beta) k_cam k_br / (i_s i_r^2 eta_r eta_s eta_p).
  k_ = k_c_c_f_ * ball_per_motor_rad_m();
  if (p.load_stiffness_nm_per_rad > 0.0) {
    // K identified from data: the assumed geometry of (2.15) can be far off (docs/tcsim.md);
    // only K and the ratio d/K, which (2.16) turns into x_ct, are observable at the motor.
    k_ = p.load_stiffness_nm_per_rad;
    k_c_c_f_ = k_ / ball_per_motor_rad_m();
    c_f_m_ = k_c_c_f_ / p.clutch_stiffness_n_per_m;
  }

  const double j = p.motor_inertia_kgm2;
  const double l = p.motor_inductance_h;
  // eq. (2.19) with x_3 = (K_t/J_m) i.
  a_ << 0.0, 1.0, 0.0,                                                      //
      -k_ / j, -p.motor_damping_nms / j, 1.0,                               //
      0.0, -p.back_emf_v_s_per_rad * p.torque_constant_nm_per_a / (j * l),  //
      -p.motor_resistance_ohm / l;
  // The input gain has K_t where (2.19) prints K_e (docs/equations.md "Slips in the text").
  b_u_ << 0.0, 0.0, p.torque_constant_nm_per_a / (j * l);
  b_d_ << 0.0, -1.0 / j, 0.0;
}

double ActuatorModel::cam_angle_at_ball_rad(double x_b_m) const {
  const double stroke = (x_b_m - p_.ball_ramp_offset_m) / p_.ball_ramp_gain;
  if (cam_is_affine()) return (stroke - poly_[0]) / poly_[1];
  // Newton from the tangent at the operating angle (the cam is monotonic over its travel).
  double t = theta_op_ + (stroke - cam_stroke_m(theta_op_)) / cam_stroke_slope_m_per_rad(theta_op_);
  for (int i = 0; i < 8; ++i) {
    const double slope = cam_stroke_slope_m_per_rad(t);
    if (!(std::fabs(slope) > 0.0)) break;
    const double step = (cam_stroke_m(t) - stroke) / slope;
    t -= step;
    if (std::fabs(step) < 1e-12) break;
  }
  return t;
}

DiscreteActuator ActuatorModel::discretize(double period_s) const {
  constexpr int n = s::kSize;
  Eigen::Matrix<double, n + 2, n + 2> m = Eigen::Matrix<double, n + 2, n + 2>::Zero();
  m.topLeftCorner<n, n>() = a_;
  m.block<n, 1>(0, n) = b_u_;
  m.block<n, 1>(0, n + 1) = b_d_;
  m *= period_s;
  // Eigen's scaling-and-squaring Pade exponential (unsupported/MatrixFunctions).
  const Eigen::Matrix<double, n + 2, n + 2> e = m.exp();
  DiscreteActuator d;
  d.a_d = e.topLeftCorner<n, n>();
  d.b_ud = e.block<n, 1>(0, n);
  d.b_dd = e.block<n, 1>(0, n + 1);
  return d;
}

}  // namespace tcestd::est
