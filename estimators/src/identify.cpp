#include "tcestd/estimators/touchpoint/identify.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace tcestd::est {

ActuatorIdentifier::ActuatorIdentifier(const Params& p)
    : p_(p), model_(p.actuator), friction_(p.friction) {
  vel_alpha_ = p.velocity_filter_tau_s > 0.0 ? 1.0 - std::exp(-p.period_s / p.velocity_filter_tau_s)
                                             : 1.0;
  const ActuatorParams& a = p.actuator;
  current_pole_ = std::exp(-a.motor_resistance_ohm * p.period_s / a.motor_inductance_h);
  reset();
}

void ActuatorIdentifier::reset() {
  have_prev_ = false;
  theta1_prev_ = w_ = w_prev_ = current_a_ = u_prev_ = held_s_ = 0.0;
  n_ = sb_ = sbb_ = sb3_ = sb4_ = sy_ = sby_ = sbby_ = syy_ = 0.0;
  theta2_median_.reset();
  th2_lo_ = 1e300;
  th2_hi_ = -1e300;
}

void ActuatorIdentifier::step(const ActuatorIdentifyInput& in) {
  const ActuatorParams& a = p_.actuator;
  if (!in.valid || !std::isfinite(in.motor_voltage_v) || !std::isfinite(in.cam_v)) {
    have_prev_ = false;
    held_s_ = 0.0;
    return;
  }
  const double theta2 = model_.cam_angle_rad(in.cam_v);
  const double theta1 = model_.motor_angle_rad(theta2);
  if (!have_prev_) {
    // Start at rest at the measured position, as the estimators' filters do.
    theta1_prev_ = theta1;
    w_ = w_prev_ = 0.0;
    current_a_ = 0.0;
    u_prev_ = in.motor_voltage_v;
    have_prev_ = true;
    return;
  }
  // Speed from the filtered cam position (as the stage's ball velocity), current from the
  // exact-ZOH observer of (2.1) with u(k-1) held over the last period.
  w_prev_ = w_;
  w_ += vel_alpha_ * ((theta1 - theta1_prev_) / p_.period_s - w_);
  theta1_prev_ = theta1;
  current_a_ = current_pole_ * current_a_ +
               (1.0 - current_pole_) * (u_prev_ - a.back_emf_v_s_per_rad * w_prev_) /
                   a.motor_resistance_ohm;
  u_prev_ = in.motor_voltage_v;
  const double v_b = w_ * model_.ball_per_motor_rad_at_m(theta2);
  const double ball = model_.ball_m(theta2);
  const bool ok = !in.motor_brake && v_b >= p_.ball_velocity_min_mps &&
                  v_b <= p_.ball_velocity_max_mps &&
                  ball > a.nominal_touchpoint_m + p_.ball_beyond_nominal_m;
  held_s_ = ok ? held_s_ + p_.period_s : 0.0;
  if (held_s_ < p_.min_dwell_s - 1e-9) return;
  // eq. (2.2) with the load of (2.17): K_t i - b_1 w - J_m w' = K theta_1 + d.
  const double y = a.torque_constant_nm_per_a * current_a_ - a.motor_damping_nms * w_ -
                   a.motor_inertia_kgm2 * (w_ - w_prev_) / p_.period_s;
  // The friction the estimators add on the road (2.28), with F_N from the first fit.
  double y_free = y;
  if (p_.friction.model != FrictionModel::kNone && p_.load_per_ball_nm_per_m > 0.0) {
    const double c_f = p_.load_per_ball_nm_per_m / a.clutch_stiffness_n_per_m;
    const double f_n = std::max(0.0, a.clutch_stiffness_n_per_m * (ball - p_.touchpoint_m));
    const double v = w_ * model_.ball_per_motor_rad_at_m(theta2);
    y_free -= c_f * friction_.kinetic(v, f_n);
  }
  // x_b about the nominal touchpoint, in mm, for conditioning.
  const double b = (ball - a.nominal_touchpoint_m) * 1e3;
  n_ += 1.0;
  sb_ += b;
  sbb_ += b * b;
  sb3_ += b * b * b;
  sb4_ += b * b * b * b;
  sy_ += y_free;
  sby_ += b * y_free;
  sbby_ += b * b * y_free;
  syy_ += y_free * y_free;
  theta2_median_.add(theta2);
  th2_lo_ = std::min(th2_lo_, theta2);
  th2_hi_ = std::max(th2_hi_, theta2);
}

ActuatorIdentifyResult ActuatorIdentifier::result(std::uint64_t min_samples, double min_spread_rad,
                                                  double operating_theta2_rad,
                                                  bool quadratic) const {
  ActuatorIdentifyResult r;
  r.samples = static_cast<std::uint64_t>(n_);
  if (n_ < 4.0) return r;
  r.theta2_min_rad = th2_lo_;
  r.theta2_max_rad = th2_hi_;
  r.median_theta2_rad = theta2_median_.median();
  const double th_op =
      std::isfinite(operating_theta2_rad) ? operating_theta2_rad : r.median_theta2_rad;
  r.operating_theta2_rad = th_op;
  ActuatorParams ap = p_.actuator;
  ap.operating_cam_rad = th_op;
  ap.load_stiffness_nm_per_rad = 0.0;
  const ActuatorModel op(ap);  // the tangent at th_op
  const double x_c0 = p_.actuator.nominal_touchpoint_m;
  const double bo = (op.ball_m(th_op) - x_c0) * 1e3;  // the operating point, mm about x_c0
  double c_mm = 0.0, load_op = 0.0;                   // slope (N m per mm) and load there
  if (!quadratic) {
    const double mb = sb_ / n_, my = sy_ / n_;
    const double cbb = sbb_ - n_ * mb * mb, cby = sby_ - n_ * mb * my;
    const double cyy = syy_ - n_ * my * my;
    if (!(cbb > 0.0)) return r;
    c_mm = cby / cbb;
    load_op = my + c_mm * (bo - mb);
    const double sse = std::max(0.0, cyy - c_mm * cby);
    const double s2 = sse / (n_ - 2.0);
    r.rms_nm = std::sqrt(sse / n_);
    r.k_se = std::sqrt(s2 / cbb) * 1e3 * op.ball_per_motor_rad_m();
    r.d_se = std::sqrt(s2 * (1.0 / n_ + (bo - mb) * (bo - mb) / cbb));
  } else {
    Eigen::Matrix3d m;
    m << n_, sb_, sbb_, sb_, sbb_, sb3_, sbb_, sb3_, sb4_;
    const Eigen::Vector3d v(sy_, sby_, sbby_);
    const auto ldlt = m.ldlt();
    const Eigen::Vector3d c = ldlt.solve(v);
    const double sse = std::max(0.0, syy_ - 2.0 * c.dot(v) + c.dot(m * c));
    const double s2 = sse / (n_ - 3.0);
    c_mm = c(1) + 2.0 * c(2) * bo;
    load_op = c(0) + c(1) * bo + c(2) * bo * bo;
    r.rms_nm = std::sqrt(sse / n_);
    const Eigen::Vector3d g(0.0, 1.0, 2.0 * bo), h(1.0, bo, bo * bo);
    r.k_se = std::sqrt(std::max(0.0, s2 * g.dot(ldlt.solve(g)))) * 1e3 * op.ball_per_motor_rad_m();
    r.d_se = std::sqrt(std::max(0.0, s2 * h.dot(ldlt.solve(h))));
  }
  const bool op_in = th_op >= th2_lo_ && th_op <= th2_hi_;
  // The tangent at the operating point: load = C (x_b - x_ct), C = k_c c_f.
  const double c = c_mm * 1e3;
  r.load_per_ball_nm_per_m = c;
  r.k_nm_per_rad = c * op.ball_per_motor_rad_m();
  if (c > 0.0) {
    r.touchpoint_m = op.ball_m(th_op) - load_op / c;
    r.d_nm = c * (op.tangent_intercept_m() - r.touchpoint_m);
  }
  r.ok = r.samples >= min_samples && th2_hi_ - th2_lo_ >= min_spread_rad && c > 0.0 && op_in;
  return r;
}

}  // namespace tcestd::est
