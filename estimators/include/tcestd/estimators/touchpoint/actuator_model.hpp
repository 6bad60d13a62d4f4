// The clutch actuator of Chapter 2 as the touchpoint estimators use it: the derived constants
// of (2.15)-(2.16), the cam sensor calibration, the state-space model (2.19) and its exact
// zero-order-hold discretization (2.21). Built once at start-up; nothing here runs in a loop
// except the inline conversions.
#pragma once

#include <Eigen/Core>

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
  /// x_b = k_br (k_cam theta_2 + b_cam) + b_br, eqs. (2.6)-(2.7).
  double ball_m(double theta2_rad) const {
    return p_.ball_ramp_gain * (p_.cam_slope_m_per_rad * theta2_rad + p_.cam_intercept_m) +
           p_.ball_ramp_offset_m;
  }
  /// Inverse of ball_m: the cam angle at which the ball sits at x_b.
  double cam_angle_at_ball_rad(double x_b_m) const {
    return ((x_b_m - p_.ball_ramp_offset_m) / p_.ball_ramp_gain - p_.cam_intercept_m) /
           p_.cam_slope_m_per_rad;
  }
  /// (m/rad) ball travel per motor-shaft radian, k_br k_cam / i_r.
  double ball_per_motor_rad_m() const {
    return p_.ball_ramp_gain * p_.cam_slope_m_per_rad / p_.reduction_ratio;
  }

  /// d of (2.16)/(2.27) for a touchpoint x_ct, and its inverse.
  double d_from_touchpoint(double x_ct_m) const {
    return k_c_c_f_ * (p_.ball_ramp_gain * p_.cam_intercept_m + p_.ball_ramp_offset_m - x_ct_m);
  }
  double touchpoint_from_d(double d_nm) const {
    return p_.ball_ramp_gain * p_.cam_intercept_m + p_.ball_ramp_offset_m - d_nm / k_c_c_f_;
  }

  /// Continuous-time matrices of (2.19), with the input gain K_t/(J_m L) (seed-notes item 3).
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
  double c_f_m_ = 0.0;
  double k_ = 0.0;
  double k_c_c_f_ = 0.0;
  ActuatorMatrix a_ = ActuatorMatrix::Zero();
  ActuatorVector b_u_ = ActuatorVector::Zero();
  ActuatorVector b_d_ = ActuatorVector::Zero();
};

}  // namespace tcestd::est
