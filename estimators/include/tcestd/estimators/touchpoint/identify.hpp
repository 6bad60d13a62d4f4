// Identification of the actuator's load stiffness K and of d (2.16)-(2.19) from the actuator's
// own signals (motor voltage and cam position, as they are on CAN), on a bench-like drive: the
// vehicle at rest and the clutch stepped to several loads (tcsim scenario `actuator-bench`).
// The assumed geometry of (2.15) can be far off (docs/tcsim.md finds K 0.114 against 0.058 N
// m/rad); only K and d are observable at the motor.
//
// Samples are taken where the adaptive estimator itself updates (Table 2.1's actuator rows):
// motor brake off, the ball beyond x_c0 and moving back, v_b in [v_b0, -v_min], for a dwell.
// There the quasi-static motor equation (2.2) reads K_t i - b_1 w - J_m w' = K theta_1 + d
// (+ friction): the current i comes from the exact-ZOH observer of (2.1) driven by u and the
// filtered speed, w from the filtered cam position. An ordinary least-squares fit of the left
// side on [theta_1, 1] gives K and d. Friction and efficiency in the back-driven direction
// are proportional to the load and are absorbed into K, their constant part (with any preload)
// into d; that is the direction the estimator sees, so the identified K is the one it needs.
// The ratio d/K is the bench touchpoint (2.16). Motor constants that are off by a common
// factor (K_t/R) scale K and d alike and leave x_ct unchanged.
//
// With an operating cam angle, a quadratic in theta_1 is fitted instead and K is its slope
// there (the tangent): a cam that is not affine (2.6) makes the load's slope vary with the
// angle, and a straight line through a wide bench range is not the K of the operating windows.
//
// No I/O, no allocation: sums are accumulated in step(), the fit solved in result().
#pragma once

#include <cstdint>
#include <limits>

#include "tcestd/estimators/touchpoint/actuator_model.hpp"

namespace tcestd::est {

struct ActuatorIdentifyParams {
  ActuatorParams actuator;
  double period_s = 0.01;                 ///< (s) tick period
  double velocity_filter_tau_s = 0.05;    ///< (s) low-pass of the ball velocity (as the stage)
  double ball_velocity_min_mps = -1.0e-3; ///< (m/s) v_b0: faster returns are inertia-dominated
  double ball_velocity_max_mps = -2.0e-6; ///< (m/s) moving back, not stuck
  double ball_beyond_nominal_m = 0.05e-3; ///< (m) the ball this far beyond x_c0 (engaged)
  double min_dwell_s = 0.05;              ///< (s) all conditions this long first
};

struct ActuatorIdentifyInput {
  double motor_voltage_v = 0.0;
  double cam_v = 0.0;
  bool motor_brake = false;
  bool valid = false;  ///< inputs fresh and contiguous
};

struct ActuatorIdentifyResult {
  bool ok = false;                ///< enough samples and a spread of theta_1
  std::uint64_t samples = 0;
  double k_nm_per_rad = 0.0;      ///< K
  double d_nm = 0.0;              ///< d, in the configuration's frame
  double k_se = 0.0;              ///< standard errors
  double d_se = 0.0;
  double rms_nm = 0.0;            ///< residual RMS of the fit
  double theta2_min_rad = 0.0;    ///< spread of the cam angle over the samples
  double theta2_max_rad = 0.0;
  double touchpoint_m = 0.0;      ///< x_ct by (2.16) from d and K
};

class ActuatorIdentifier {
 public:
  using Params = ActuatorIdentifyParams;
  explicit ActuatorIdentifier(const Params& p);
  void step(const ActuatorIdentifyInput& in);
  /// The fit; not ok with fewer than min_samples or a cam-angle spread below min_spread_rad.
  /// A finite operating_theta2_rad (inside the samples' range) gives the tangent of a
  /// quadratic fit there; NaN the straight line.
  ActuatorIdentifyResult result(std::uint64_t min_samples = 100, double min_spread_rad = 0.05,
                                double operating_theta2_rad =
                                    std::numeric_limits<double>::quiet_NaN()) const;
  void reset();

 private:
  Params p_;
  ActuatorModel model_;
  double vel_alpha_ = 1.0;
  double current_pole_ = 0.0;
  bool have_prev_ = false;
  double theta1_prev_ = 0.0, w_ = 0.0, w_prev_ = 0.0, current_a_ = 0.0, u_prev_ = 0.0;
  double held_s_ = 0.0;
  // Normal equations of y = K x + d.
  double n_ = 0.0, sx_ = 0.0, sy_ = 0.0, sxx_ = 0.0, sxy_ = 0.0, syy_ = 0.0;
  // ... and of the quadratic, in z = theta_1 - theta_1(x_c0) for conditioning.
  double ref_ = 0.0, sz_ = 0.0, szz_ = 0.0, sz3_ = 0.0, sz4_ = 0.0, szy_ = 0.0, szzy_ = 0.0;
  double th2_lo_ = 0.0, th2_hi_ = 0.0;
};

}  // namespace tcestd::est
