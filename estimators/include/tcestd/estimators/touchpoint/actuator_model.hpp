// The clutch actuator of Chapter 2 as the touchpoint estimators use it: the derived constants
// of (2.15)-(2.16), the cam sensor calibration, the state-space model (2.19) and its exact
// zero-order-hold discretization (2.21). Built once at start-up; nothing here runs in a loop
// except the inline conversions.
#pragma once

#include <Eigen/Core>
#include <array>

#include "tcestd/estimators/touchpoint/actuator_params.hpp"

namespace tcestd::est {

/// Named indices of the actuator state x = [theta_1, dtheta_1/dt, (K_t/J_m) i], eq. (2.19).
namespace actuator_state {
inline constexpr int kPosition = 0;  ///< theta_1 (rad), motor shaft
inline constexpr int kSpeed = 1;     ///< dtheta_1/dt (rad/s)
inline constexpr int kCurrent = 2;   ///< (K_t/J_m) i (rad/s^2)
inline constexpr int kSize = 3;
}  // namespace actuator_state

using ActuatorMatrix = Eigen::Matrix<double, actuator_state::kSize, actuator_state::kSize>;
using ActuatorVector = Eigen::Matrix<double, actuator_state::kSize, 1>;

/// Exact ZOH discretization of (2.19): x(k+1) = A_d x(k) + B_ud u(k) + B_dd d(k), y = C x.
struct DiscreteActuator {
  ActuatorMatrix a_d = ActuatorMatrix::Identity();
  ActuatorVector b_ud = ActuatorVector::Zero();
  ActuatorVector b_dd = ActuatorVector::Zero();
};

class ActuatorModel {
 public:
  explicit ActuatorModel(const ActuatorParams& p);

  const ActuatorParams& params() const { return p_; }

  /// (m) motor-shaft load torque per unit axial force at the clutch, from (2.12)-(2.15):
  /// T_l1 = c_f * (F_N + F_f).
  double torque_per_force_m() const { return c_f_m_; }
  /// (N m/rad) K of (2.16).
  double stiffness_nm_per_rad() const { return k_; }
  /// (N m/m) k_c c_f: how d of (2.16) changes per metre of touchpoint.
  double d_per_touchpoint_nm_per_m() const { return k_c_c_f_; }

  /// Cam sensor calibration (configuration): volts = offset + gain * theta_2.
  double cam_angle_rad(double volts) const {
    return (volts - p_.cam_sensor_offset_v) / p_.cam_sensor_gain_v_per_rad;
  }
  double cam_volts(double theta2_rad) const {
    return p_.cam_sensor_offset_v + p_.cam_sensor_gain_v_per_rad * theta2_rad;
  }
  /// theta_1 = i_r theta_2, eq. (2.3).
  double motor_angle_rad(double theta2_rad) const { return p_.reduction_ratio * theta2_rad; }
  /// The cam stroke g(theta_2) of (3.3) (the affine (2.6) unless a cubic is configured), and
  /// its slope.
  double cam_stroke_m(double theta2_rad) const {
    const double p = theta2_rad;
    return poly_[0] + p * (poly_[1] + p * (poly_[2] + p * poly_[3]));
  }
  double cam_stroke_slope_m_per_rad(double theta2_rad) const {
    const double p = theta2_rad;
    return poly_[1] + p * (2.0 * poly_[2] + p * 3.0 * poly_[3]);
  }
  bool cam_is_affine() const { return poly_[2] == 0.0 && poly_[3] == 0.0; }
  /// x_b = k_br g(theta_2) + b_br, eqs. (2.5)/(3.3) and (2.7).
  double ball_m(double theta2_rad) const {
    return p_.ball_ramp_gain * cam_stroke_m(theta2_rad) + p_.ball_ramp_offset_m;
  }
  /// Inverse of ball_m: the cam angle at which the ball sits at x_b (Newton on the cubic,
  /// from the tangent; closed form for the affine cam).
  double cam_angle_at_ball_rad(double x_b_m) const;
  /// (m/rad) ball travel per motor-shaft radian at the operating angle: the tangent's slope
  /// k_br g'(theta_op) / i_r (k_br k_cam / i_r for the affine cam).
  double ball_per_motor_rad_m() const { return slope_op_; }
  /// (m/rad) the same at theta_2 (local slope of the cam).
  double ball_per_motor_rad_at_m(double theta2_rad) const {
    return p_.ball_ramp_gain * cam_stroke_slope_m_per_rad(theta2_rad) / p_.reduction_ratio;
  }
  /// (1) the lever at theta_2 against the tangent's: l(theta_2)/l(theta_op) with
  /// lever_follows_cam, else 1 (the constant c_f of (2.15)). The load torque of a force F at
  /// the ball is c_f F times this. Where the cubic's slope is not positive (beyond the cam's
  /// travel, where (3.3) no longer describes it) the tangent's lever stands: a lever of 0 or
  /// below would divide the drive force by 0 or turn it round.
  double cam_lever_factor(double theta2_rad) const {
    if (!p_.lever_follows_cam) return 1.0;
    const double ratio = ball_per_motor_rad_at_m(theta2_rad) / slope_op_;
    return ratio > 0.0 && std::isfinite(ratio) ? ratio : 1.0;
  }
  /// (rad) theta_2 of the tangent (operating_cam_rad, or the angle of x_c0).
  double operating_cam_rad() const { return theta_op_; }
  /// (m) the ball position of the tangent at theta_1 = 0: x_b ~ intercept + slope theta_1.
  double tangent_intercept_m() const { return intercept_op_; }
  /// (m) the cam's departure from its tangent at theta_2: x_b(theta_2) - tangent; zero for the
  /// affine cam. The load the tangent model (2.16) misses is k_c c_f times this.
  double ball_off_tangent_m(double theta2_rad) const {
    return ball_m(theta2_rad) - (intercept_op_ + slope_op_ * motor_angle_rad(theta2_rad));
  }

  /// d of (2.16)/(2.27) for a touchpoint x_ct, and its inverse: with the load
  /// k_c c_f (x_b(theta_1) - x_ct) = K theta_1 + d + k_c c_f ball_off_tangent, d is
  /// k_c c_f (intercept - x_ct) (for the affine cam intercept = k_br b_cam + b_br, as 2.15).
  double d_from_touchpoint(double x_ct_m) const { return k_c_c_f_ * (intercept_op_ - x_ct_m); }
  double touchpoint_from_d(double d_nm) const { return intercept_op_ - d_nm / k_c_c_f_; }

  /// Continuous-time matrices of (2.19), with the input gain K_t/(J_m L)
  /// (docs/equations.md "Slips in the text").
  const ActuatorMatrix& a() const { return a_; }
  const ActuatorVector& b_u() const { return b_u_; }
  const ActuatorVector& b_d() const { return b_d_; }

  /// Exact ZOH discretization with period T: the exponential of the augmented matrix
  /// [[A, B_u, B_d], [0, 0, 0]] T gives A_d = e^{AT} and B_d = int_0^T e^{As} ds B in one
  /// step, without A^{-1} (which the text's formula (2.21) needs, and which does not exist
  /// when K = 0).
  DiscreteActuator discretize(double period_s) const;

 private:
  ActuatorParams p_;
  std::array<double, 4> poly_{};  ///< g of (3.3), h_0..h_3
  double theta_op_ = 0.0, slope_op_ = 0.0, intercept_op_ = 0.0;
  double c_f_m_ = 0.0;
  double k_ = 0.0;
  double k_c_c_f_ = 0.0;
  ActuatorMatrix a_ = ActuatorMatrix::Zero();
  ActuatorVector b_u_ = ActuatorVector::Zero();
  ActuatorVector b_d_ = ActuatorVector::Zero();
};

}  // namespace tcestd::est
