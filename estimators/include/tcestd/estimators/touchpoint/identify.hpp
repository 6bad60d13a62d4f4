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
// side on the ball position x_b(theta_2) of the configured cam (3.3) gives the load's slope
// C = k_c c_f and the touchpoint where it vanishes; K is C dx_b/dtheta_1 at the operating
// angle (2.16's tangent). Friction and efficiency in the back-driven direction that are
// proportional to the load end up in C, their constant part (with any preload) in d; that is
// the direction the estimator sees. With a configured friction model the estimators' own
// friction torque (2.28) is taken out first (with F_N from a first fit), so that it is not
// counted twice on the road. Motor constants that are off by a common factor (K_t/R) scale K
// and d alike and leave x_ct unchanged.
//
// The load's slope is not constant over a wide bench range (docs/touchpoint.md): by default a
// quadratic in x_b is fitted and K, d are its tangent at the operating angle, the median cam
// angle of the bench samples unless given.
//
// No I/O, no allocation: sums are accumulated in step(), the fit solved in result().
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "tcestd/estimators/median_histogram.hpp"
#include "tcestd/estimators/touchpoint/actuator_model.hpp"
#include "tcestd/estimators/touchpoint/friction.hpp"

namespace tcestd::est {

struct ActuatorIdentifyParams {
  ActuatorParams actuator;
  double period_s = 0.01;                 ///< (s) tick period
  double velocity_filter_tau_s = 0.05;    ///< (s) low-pass of the ball velocity (as the stage)
  double ball_velocity_min_mps = -1.0e-3; ///< (m/s) v_b0: faster returns are inertia-dominated
  double ball_velocity_max_mps = -2.0e-6; ///< (m/s) moving back, not stuck
  double ball_beyond_nominal_m = 0.05e-3; ///< (m) the ball this far beyond x_c0 (engaged)
  double min_dwell_s = 0.05;              ///< (s) all conditions this long first
  /// Ball-ramp friction the estimators will add on the road (2.28). With a model and a first
  /// fit (load_per_ball_nm_per_m > 0, touchpoint_m), its torque c_f F_f is taken out of the
  /// load before fitting, so the fitted slope is the friction-free k_c c_f the estimators'
  /// friction correction assumes, not one that already contains it (docs/touchpoint.md).
  FrictionParams friction{FrictionModel::kNone};
  double load_per_ball_nm_per_m = 0.0;    ///< (N m/m) k_c c_f of the first fit; 0: no friction
  double touchpoint_m = 0.0;              ///< (m) x_ct of the first fit (F_N of the friction)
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
  /// (N m/m) k_c c_f: the load's slope against the ball position x_b(theta_2) of the cam
  /// (3.3); K = this times dx_b/dtheta_1 at the operating angle.
  double load_per_ball_nm_per_m = 0.0;
  double median_theta2_rad = 0.0; ///< median cam angle of the samples (to 1 mrad within 1 rad of the first)
  double operating_theta2_rad = 0.0;  ///< the angle K and d are given at
};

class ActuatorIdentifier {
 public:
  using Params = ActuatorIdentifyParams;
  explicit ActuatorIdentifier(const Params& p);
  void step(const ActuatorIdentifyInput& in);
  /// The fit; not ok with fewer than min_samples or a cam-angle spread below min_spread_rad.
  /// The load is fitted against the ball position x_b(theta_2) of the configured cam (3.3)
  /// (for the affine cam x_b is linear in theta_1); K and d are given as the tangent (2.16) at
  /// operating_theta2_rad, NaN: at the samples' median cam angle. quadratic (the default): a
  /// quadratic in x_b, K and d from its tangent at that angle (which must lie inside the
  /// samples' range); false: a straight line.
  ActuatorIdentifyResult result(std::uint64_t min_samples = 100, double min_spread_rad = 0.05,
                                double operating_theta2_rad =
                                    std::numeric_limits<double>::quiet_NaN(),
                                bool quadratic = true) const;
  void reset();

 private:
  Params p_;
  ActuatorModel model_;
  double vel_alpha_ = 1.0;
  double current_pole_ = 0.0;
  bool have_prev_ = false;
  double theta1_prev_ = 0.0, w_ = 0.0, w_prev_ = 0.0, current_a_ = 0.0, u_prev_ = 0.0;
  double held_s_ = 0.0;
  // Normal equations of y = c0 + c1 b + c2 b^2, b = x_b - x_c0 in mm (conditioning), with y
  // the load less the estimators' friction when that is configured.
  double n_ = 0.0, sb_ = 0.0, sbb_ = 0.0, sb3_ = 0.0, sb4_ = 0.0;
  double sy_ = 0.0, sby_ = 0.0, sbby_ = 0.0, syy_ = 0.0;
  double th2_lo_ = 0.0, th2_hi_ = 0.0;
  /// The samples' median cam angle: 1 mrad bins from the first sample, widened as the data
  /// need (any working range, a cam above 2 rad included).
  MedianHistogram<2048> theta2_median_{1e-3};
  Friction friction_;
};

}  // namespace tcestd::est
