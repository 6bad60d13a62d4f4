// A simulated clutch actuator for the touchpoint tests: the continuous model (2.17)-(2.18)
// with the piecewise-linear spring (2.11) (or one with a knee), integrated by RK4 with many
// substeps per sample so that it is independent of the estimators' matrix exponential.
#pragma once

#include <algorithm>
#include <cmath>

#include "tcestd/estimators/touchpoint/actuator_model.hpp"
#include "tcestd/estimators/touchpoint/ball_ramp_friction.hpp"

namespace tcestd::test {

struct SimActuator {
  est::ActuatorParams p;
  est::ActuatorModel m;
  double x_ct;          ///< true touchpoint (m)
  bool linear = false;  ///< true: load K theta + d everywhere (the linear model of 2.19)
  const est::BallRampFriction* friction = nullptr;  ///< kinetic ball-ramp friction (2.32), if set
  /// Direction-dependent efficiency, as a loss that opposes motion: engaging the motor
  /// supplies the spring's load / engage_efficiency, back-driven the spring delivers
  /// load * release_efficiency (1, 1: none).
  double engage_efficiency = 1.0, release_efficiency = 1.0;
  double motor_friction_nm = 0.0;  ///< (N m) constant motor-side friction, opposing motion
  /// (rad/s) width of the smooth sign tanh(omega / this) of the two above (no chatter at rest)
  double sign_width_radps = 0.01;
  /// The load by virtual work through the cam (3.3): the tangent's k_c c_f at
  /// operating_cam_rad scaled by the cam's local slope (dx_b/dtheta_1 there / at the tangent),
  /// as a real cam transmits it; false: k_c c_f constant (the estimators' model).
  bool virtual_work = false;
  /// (m) knee e_k of a soft first contact, F_N = k_c (e - e_k (1 - e^{-e/e_k})) for
  /// e = x_b - x_ct > 0 (0: the straight 2.11); not with `linear`.
  double knee_m = 0.0;
  double th = 0, om = 0, cur = 0;  ///< theta_1, omega_1, i

  SimActuator(const est::ActuatorParams& pp, double touchpoint) : p(pp), m(pp), x_ct(touchpoint) {}

  double load(double theta1, double omega1) const {
    // k_c c_f (x_b(theta_1) - x_ct): (2.16) K theta_1 + d for the affine cam, Ch. 3's
    // h(x_1) + d for the cubic (3.3).
    const double th2 = theta1 / p.reduction_ratio;
    const double lever =
        virtual_work ? m.ball_per_motor_rad_at_m(th2) / m.ball_per_motor_rad_m() : 1.0;
    const double e = m.ball_m(th2) - x_ct;
    const double lin = lever * m.d_per_touchpoint_nm_per_m() * e;
    double spring0 = linear ? lin : std::max(lin, 0.0);  // eq. (2.11)
    if (!linear && knee_m > 0.0 && e > 0.0)
      spring0 =
          lever * m.d_per_touchpoint_nm_per_m() * (e - knee_m * (1.0 - std::exp(-e / knee_m)));
    const double sg = std::tanh(omega1 / sign_width_radps);
    const double up = 1.0 / engage_efficiency, down = release_efficiency;
    const double spring = spring0 * (0.5 * (up + down) + 0.5 * (up - down) * sg) +
                          motor_friction_nm * sg;  // constant at the motor
    if (!friction || spring0 <= 0.0) return spring;
    const double f_n = spring0 / m.torque_per_force_m();
    return spring +
           m.torque_per_force_m() *
               friction->kinetic(omega1 * m.ball_per_motor_rad_at_m(theta1 / p.reduction_ratio),
                                 f_n);  // (2.28)
  }
  void deriv(double t1, double w, double i, double u, double& dt1, double& dw, double& di) const {
    dt1 = w;
    dw = (p.torque_constant_nm_per_a * i - p.motor_damping_nms * w - load(t1, w)) /
         p.motor_inertia_kgm2;  // (2.18)
    di = (u - p.motor_resistance_ohm * i - p.back_emf_v_s_per_rad * w) /
         p.motor_inductance_h;  // (2.17)
  }
  void advance(double u, double period, int sub = 400) {
    const double h = period / sub;
    for (int k = 0; k < sub; ++k) {
      double a1, b1, c1, a2, b2, c2, a3, b3, c3, a4, b4, c4;
      deriv(th, om, cur, u, a1, b1, c1);
      deriv(th + h / 2 * a1, om + h / 2 * b1, cur + h / 2 * c1, u, a2, b2, c2);
      deriv(th + h / 2 * a2, om + h / 2 * b2, cur + h / 2 * c2, u, a3, b3, c3);
      deriv(th + h * a3, om + h * b3, cur + h * c3, u, a4, b4, c4);
      th += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
      om += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
      cur += h / 6 * (c1 + 2 * c2 + 2 * c3 + c4);
    }
  }
  double cam_volts() const { return m.cam_volts(th / p.reduction_ratio); }
  double ball() const { return m.ball_m(th / p.reduction_ratio); }
};

}  // namespace tcestd::test
