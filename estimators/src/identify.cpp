#include "tcestd/estimators/touchpoint/identify.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace tcestd::est {

ActuatorIdentifier::ActuatorIdentifier(const Params& p) : p_(p), model_(p.actuator) {
  vel_alpha_ = p.velocity_filter_tau_s > 0.0 ? 1.0 - std::exp(-p.period_s / p.velocity_filter_tau_s)
                                             : 1.0;
  const ActuatorParams& a = p.actuator;
  current_pole_ = std::exp(-a.motor_resistance_ohm * p.period_s / a.motor_inductance_h);
  reset();
}

void ActuatorIdentifier::reset() {
  have_prev_ = false;
  theta1_prev_ = w_ = w_prev_ = current_a_ = u_prev_ = held_s_ = 0.0;
  n_ = sx_ = sy_ = sxx_ = sxy_ = syy_ = 0.0;
  sz_ = szz_ = sz3_ = sz4_ = szy_ = szzy_ = 0.0;
  ref_ = model_.motor_angle_rad(model_.cam_angle_at_ball_rad(p_.actuator.nominal_touchpoint_m));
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
  const double v_b = w_ * model_.ball_per_motor_rad_m();
  const double ball = model_.ball_m(theta2);
  const bool ok = !in.motor_brake && v_b >= p_.ball_velocity_min_mps &&
                  v_b <= p_.ball_velocity_max_mps &&
                  ball > a.nominal_touchpoint_m + p_.ball_beyond_nominal_m;
  held_s_ = ok ? held_s_ + p_.period_s : 0.0;
  if (held_s_ < p_.min_dwell_s - 1e-9) return;
  // eq. (2.2) with the load of (2.17): K_t i - b_1 w - J_m w' = K theta_1 + d.
  const double y = a.torque_constant_nm_per_a * current_a_ - a.motor_damping_nms * w_ -
                   a.motor_inertia_kgm2 * (w_ - w_prev_) / p_.period_s;
  n_ += 1.0;
  sx_ += theta1;
  sy_ += y;
  sxx_ += theta1 * theta1;
  sxy_ += theta1 * y;
  syy_ += y * y;
  const double z = theta1 - ref_;
  sz_ += z;
  szz_ += z * z;
  sz3_ += z * z * z;
  sz4_ += z * z * z * z;
  szy_ += z * y;
  szzy_ += z * z * y;
  th2_lo_ = std::min(th2_lo_, theta2);
  th2_hi_ = std::max(th2_hi_, theta2);
}

ActuatorIdentifyResult ActuatorIdentifier::result(std::uint64_t min_samples, double min_spread_rad,
                                                  double operating_theta2_rad) const {
  ActuatorIdentifyResult r;
  r.samples = static_cast<std::uint64_t>(n_);
  if (n_ < 3.0) return r;
  r.theta2_min_rad = th2_lo_;
  r.theta2_max_rad = th2_hi_;
  // Centred sums: the 2x2 normal equations solved in closed form.
  const double mx = sx_ / n_, my = sy_ / n_;
  const double cxx = sxx_ - n_ * mx * mx, cxy = sxy_ - n_ * mx * my, cyy = syy_ - n_ * my * my;
  if (!(cxx > 0.0)) return r;
  r.k_nm_per_rad = cxy / cxx;
  r.d_nm = my - r.k_nm_per_rad * mx;
  const double sse = std::max(0.0, cyy - r.k_nm_per_rad * cxy);
  const double s2 = sse / (n_ - 2.0);
  r.rms_nm = std::sqrt(sse / n_);
  r.k_se = std::sqrt(s2 / cxx);
  r.d_se = std::sqrt(s2 * (1.0 / n_ + mx * mx / cxx));
  bool op_ok = true;
  if (std::isfinite(operating_theta2_rad)) {
    // Quadratic y = c0 + c1 z + c2 z^2; K = dy/dtheta_1 at the operating angle, d from the
    // tangent through the fitted load there.
    op_ok = operating_theta2_rad >= th2_lo_ && operating_theta2_rad <= th2_hi_;
    Eigen::Matrix3d a;
    a << n_, sz_, szz_, sz_, szz_, sz3_, szz_, sz3_, sz4_;
    const Eigen::Vector3d b(sy_, szy_, szzy_);
    const auto ldlt = a.ldlt();
    const Eigen::Vector3d c = ldlt.solve(b);
    const double sse3 = std::max(0.0, syy_ - 2.0 * c.dot(b) + c.dot(a * c));
    const double s3 = n_ > 3.0 ? sse3 / (n_ - 3.0) : 0.0;
    const double th1 = model_.motor_angle_rad(operating_theta2_rad);
    const double zo = th1 - ref_;
    r.k_nm_per_rad = c(1) + 2.0 * c(2) * zo;
    r.d_nm = c(0) + c(1) * zo + c(2) * zo * zo - r.k_nm_per_rad * th1;
    r.rms_nm = std::sqrt(sse3 / n_);
    const Eigen::Vector3d g(0.0, 1.0, 2.0 * zo);
    r.k_se = std::sqrt(std::max(0.0, s3 * g.dot(ldlt.solve(g))));
    r.d_se = 0.0;  // not propagated for the tangent
  }
  r.ok = r.samples >= min_samples && th2_hi_ - th2_lo_ >= min_spread_rad && r.k_nm_per_rad > 0.0 &&
         op_ok;
  if (r.k_nm_per_rad > 0.0) {
    ActuatorParams a = p_.actuator;
    a.load_stiffness_nm_per_rad = r.k_nm_per_rad;
    r.touchpoint_m = ActuatorModel(a).touchpoint_from_d(r.d_nm);
  }
  return r;
}

}  // namespace tcestd::est
