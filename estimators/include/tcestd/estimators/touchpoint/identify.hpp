// Identification of the actuator's load from its own signals (motor voltage and cam position,
// as they are on CAN), on a bench-like drive: the vehicle at rest and the clutch stepped to
// several loads (tcsim scenario `actuator-bench`). The spring and the ball-ramp friction are
// fitted apart (docs/touchpoint.md, "Calibration of K and the friction levels").
//
// Samples are taken with the motor brake off and the ball beyond x_c0, moving for a dwell in
// one direction: back (v_b in [v_b0, -v_min], Table 2.1's actuator rows, where the adaptive
// estimator updates) or forward (engaging, v_b in [v_min, v_b1]). There the quasi-static motor
// equation (2.2) reads K_t i - b_1 w - J_m w' = T_l1: the current i comes from the exact-ZOH
// observer of (2.1) driven by u and the period's mean speed, w and w' from the cam position;
// every speed is a centred difference over +-speed_half_window_s, so each tick is taken that
// long after it arrives (no lag, and the sensor's noise and steps averaged over the window). The
// load is the model of (2.28) with (2.11) and the MGKF's kinetic branch (2.32)-(2.33), taken to the
// ball by virtual work through the cam's local slope l = dx_b/dtheta_1 (2.12)-(2.15):
//   T_l1 / l = (kappa / k_c) (F_N + F_f(v)),  F_N = k_c (x_b - x_ct),
//   F_f = sgn(v) [F_c + (F_s - F_c) e^{-|v/v_s|^delta}] + F_v v,
//   F_c = coulomb_n + coulomb_per_load F_N,  F_s likewise (docs/touchpoint.md, "Choices
//   where the text is wrong or silent", (2.32)-(2.33) levels),
// with C = k_c c_f = kappa l and K = kappa l^2 at the operating angle (2.16),
// which is linear in x_b (3.3 for the cam) on each side of v = 0: the spring is the mean of the
// two directions, the friction half their difference, and the constant friction level is what
// separates the touchpoint from the intercept. One ordinary least-squares fit over both
// directions gives kappa (optionally with a quadratic term, K the tangent at the operating angle
// (2.16)), x_ct and the four friction levels (two when the samples' speeds do not separate
// Coulomb from stiction: then F_c = rho F_s with the configuration's ratio). v_s, delta and F_v
// are the configuration's. The back-driven samples alone give the one-direction fit, whose
// slope carries the release friction (kept for comparison, and as `--no-friction`).
//
// No I/O, no allocation: sums are accumulated in step(), the fits solved in result().
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>

#include "tcestd/estimators/median_histogram.hpp"
#include "tcestd/estimators/touchpoint/actuator_model.hpp"
#include "tcestd/estimators/touchpoint/ball_ramp_friction.hpp"

namespace tcestd::est {

struct ActuatorIdentifyParams {
  ActuatorParams actuator;
  double period_s = 0.01;  ///< (s) tick period
  /// (s) half-width of the centred differences that give the speeds and the acceleration (a
  /// tick is taken this long after it arrives; rounded to ticks, 1 to kMaxHalfWindow)
  double speed_half_window_s = 0.05;
  double ball_velocity_min_mps = -1.0e-3;   ///< (m/s) v_b0: faster returns are inertia-dominated
  double ball_velocity_max_mps = -2.0e-6;   ///< (m/s) moving back, not stuck
  double engage_velocity_min_mps = 2.0e-6;  ///< (m/s) moving forward, not stuck
  double engage_velocity_max_mps = 1.0e-3;  ///< (m/s) v_b1: faster steps are inertia-dominated
  double ball_beyond_nominal_m = 0.05e-3;   ///< (m) the ball this far beyond x_c0 (engaged)
  double min_dwell_s = 0.05;                ///< (s) all conditions this long first
  /// The Stribeck shape (v_s, delta) and F_v of the friction model, fixed in the fit; its
  /// levels are the design values the fitted ones are compared with, and its ratio
  /// coulomb_per_load / stiction_per_load ties F_c to F_s when the split is not excited.
  BallRampFrictionParams friction;
};

struct ActuatorIdentifyInput {
  double motor_voltage_v = 0.0;
  double cam_v = 0.0;
  bool motor_brake = false;
  bool valid = false;  ///< inputs fresh and contiguous
};

/// One friction level of the fit (F_c or F_s: constant part or per load).
struct FittedLevel {
  double value = 0.0;   ///< (N) for a constant level, (1) per newton of F_N
  double se = 0.0;      ///< standard error
  bool fitted = false;  ///< determined by the samples (else: tied, or not fitted)
};

struct ActuatorIdentifyResult {
  bool ok = false;                   ///< enough samples and a spread of theta_1
  std::uint64_t samples = 0;         ///< samples of the fit (both directions, or back-driven only)
  std::uint64_t back_samples = 0;    ///< back-driven samples
  std::uint64_t engage_samples = 0;  ///< engaging samples
  bool two_directions = false;       ///< spring and friction fitted apart (both directions)
  double k_nm_per_rad = 0.0;         ///< K: the spring's tangent (2.16) at the operating angle
  double d_nm = 0.0;                 ///< d, in the configuration's frame
  double k_se = 0.0;                 ///< standard errors
  double d_se = 0.0;
  double touchpoint_se_m = 0.0;
  double rms_nm = 0.0;          ///< residual RMS of the fit
  double theta2_min_rad = 0.0;  ///< spread of the cam angle over the samples
  double theta2_max_rad = 0.0;
  double touchpoint_m = 0.0;  ///< x_ct by (2.16) from d and K
  /// (N m/m) C = k_c c_f: the spring's slope against the ball position x_b(theta_2) of the cam
  /// (3.3); K = this times dx_b/dtheta_1 at the operating angle.
  double load_per_ball_nm_per_m = 0.0;
  double median_theta2_rad =
      0.0;  ///< median cam angle of the samples (to 1 mrad within 1 rad of the first)
  double operating_theta2_rad = 0.0;  ///< the angle K and d are given at
  /// Friction levels of (2.32)-(2.33) in the configuration's units (F_N = k_c (x_b - x_ct)
  /// with the configured k_c, c_f = C / k_c): fitted, or tied to F_s by the configured ratio.
  FittedLevel coulomb_n, coulomb_per_load, stiction_n, stiction_per_load;
  bool friction_split = false;       ///< Coulomb and stiction fitted apart
  double stribeck_weight_min = 1.0;  ///< spread of e^{-|v/v_s|^delta} over the samples
  double stribeck_weight_max = 0.0;
};

class ActuatorIdentifier {
 public:
  using Params = ActuatorIdentifyParams;
  explicit ActuatorIdentifier(const Params& p);
  void step(const ActuatorIdentifyInput& in);
  /// The fit; not ok with fewer than min_samples or a cam-angle spread below min_spread_rad.
  /// The load is fitted against the ball position x_b(theta_2) of the configured cam (3.3);
  /// K and d are given as the tangent (2.16) at operating_theta2_rad, NaN: at the samples'
  /// median cam angle. quadratic (the default): the spring a quadratic in x_b, K and d from its
  /// tangent at that angle (which must lie inside the samples' range); false: a straight line.
  /// two_directions (the default): spring and friction apart from the samples of both
  /// directions (refused without min_samples / 4 of each); false: the back-driven samples
  /// alone, friction and efficiency of that direction in the slope. fixed_stiction_n finite:
  /// the constant level F_s0 held at that value (with F_c0 = rho F_s0), the per-load level,
  /// the spring and x_ct fitted with it.
  ActuatorIdentifyResult result(
      std::uint64_t min_samples = 100, double min_spread_rad = 0.05,
      double operating_theta2_rad = std::numeric_limits<double>::quiet_NaN(), bool quadratic = true,
      bool two_directions = true,
      double fixed_stiction_n = std::numeric_limits<double>::quiet_NaN()) const;
  void reset();

 private:
  /// Regressors of the two-direction fit: 1, b + F_v v 1e3/k_c, b^2, then s(1-w), s(1-w) b,
  /// s w, s w b (s = sgn v, w the Stribeck weight), with b = x_b - x_c0 in mm (conditioning);
  /// the last entry is the load y.
  static constexpr int kRegressors = 7;
  static constexpr int kMaxHalfWindow = 32;  ///< ticks
  static constexpr int kRing = 2 * kMaxHalfWindow + 2;
  struct Tick {
    double theta1 = 0.0, theta2 = 0.0, u = 0.0;
    bool brake = false;
  };
  void take(const Tick& t, double w_period, double omega, double omega_dot, double u_prev);
  using Normal = Eigen::Matrix<double, kRegressors + 1, kRegressors + 1>;
  Params p_;
  ActuatorModel model_;
  int half_ = 1;  ///< the centred differences' half-width in ticks
  double current_pole_ = 0.0;
  std::array<Tick, kRing> ring_{};
  int count_ = 0;  ///< contiguous ticks in ring_ (the newest at head_)
  int head_ = -1;
  bool observer_started_ = false;
  double current_a_ = 0.0;
  double held_s_ = 0.0;
  int held_dir_ = 0;
  Normal all_ = Normal::Zero();   ///< both directions
  Normal back_ = Normal::Zero();  ///< back-driven samples only
  double n_back_ = 0.0, n_eng_ = 0.0;
  double w_lo_ = 1.0, w_hi_ = 0.0;
  double th2_lo_ = 0.0, th2_hi_ = 0.0, th2_back_lo_ = 0.0, th2_back_hi_ = 0.0;
  /// The samples' median cam angle: 1 mrad bins from the first sample, widened as the data
  /// need (any working range, a cam above 2 rad included).
  MedianHistogram<2048> theta2_median_{1e-3};
  MedianHistogram<2048> theta2_back_median_{1e-3};
};

}  // namespace tcestd::est
