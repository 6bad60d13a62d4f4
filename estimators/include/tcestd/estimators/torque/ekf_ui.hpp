// Extended Kalman filter with unknown input (EKF-UI) for the front propeller-shaft torque,
// Chapter 5: states x = [w_f, w_r, v_c] (5.14), unknown input u_1 = T_f, known inputs
// u_2 = T_to and, for the slip variant, u_3 = the propeller-shaft slip speed (5.5.3), outputs
// y = [w_f, v_c] with v_c from the speed estimator (5.8). With a relaxation length above 0 the
// tire forces lag the slips (R.1)-(R.2) of docs/equations.md and the states are
// x = [w_f, w_r, v_c, lambda'_f, lambda'_r] (docs/torque.md "The transient tire in the EKF-UI").
//
// The input estimate is the one of Yang, Pan and Huang (2007) that (5.28)-(5.30) transcribe,
// once its slips are corrected (the gain from the predicted covariance, the innovation against
// the predicted output): the weighted least-squares fit of the innovation, which is exactly the
// input estimate of Gillijns and De Moor (2007). The state correction uses the latter's
// minimum-variance gain (docs/torque.md, "The recursion").
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "tcestd/estimators/torque/vehicle_params.hpp"

namespace tcestd::est {

namespace ekf_ui {

/// Named state indices of x = [w_f, w_r, v_c] (5.14).
inline constexpr int kWf = 0;  ///< front axle speed (rad/s)
inline constexpr int kWr = 1;  ///< rear axle speed (rad/s)
inline constexpr int kVc = 2;  ///< vehicle speed (m/s)
inline constexpr int kNx = 3;
/// Named measurement indices of y = [w_f, v_c].
inline constexpr int kYWf = 0;
inline constexpr int kYVc = 1;
inline constexpr int kNy = 2;

using Vec3 = Eigen::Matrix<double, kNx, 1>;
using Mat3 = Eigen::Matrix<double, kNx, kNx>;
using Vec2 = Eigen::Matrix<double, kNy, 1>;
using Mat2 = Eigen::Matrix<double, kNy, kNy>;
using Mat23 = Eigen::Matrix<double, kNy, kNx>;
/// The augmented state z = [w_f, w_r, v_c, T_f] of the random-walk input model.
inline constexpr int kNz = 4;
inline constexpr int kZTf = 3;
using Vec4 = Eigen::Matrix<double, kNz, 1>;
using Mat4 = Eigen::Matrix<double, kNz, kNz>;
/// The transient tire's states (R.1): x = [w_f, w_r, v_c, lambda'_f, lambda'_r] when either
/// relaxation length is above 0. An axle whose length is 0 keeps the text's force C lambda and
/// its lambda' is inert (identity dynamics, no coupling, no noise).
inline constexpr int kLf = 3;  ///< front transient slip lambda'_f (1)
inline constexpr int kLr = 4;  ///< rear transient slip lambda'_r (1)
inline constexpr int kNt = 5;
using Vec5 = Eigen::Matrix<double, kNt, 1>;
using Mat5 = Eigen::Matrix<double, kNt, kNt>;

/// Physical parameters of the propulsion model of Section 5.2.
struct ModelParams {
  /// J_f, J_r, i_fd, i_rd, C_f, C_r, m, drag, rolling resistance (on the body (5.6) or at the
  /// wheels), the differentials' efficiencies and g.
  VehicleParams vehicle;
  /// (1) the factor 1/2 of (5.10): Delta v_f = k r_fef Delta_rpm / i_fd
  /// (docs/equations.md "Slips in the text").
  double slip_speed_factor = 0.5;
};

/// One evaluation of the discretised model (A.3) and its Jacobians (A.4)-(A.8), over N states.
template <int N>
struct DiscreteN {
  Eigen::Matrix<double, N, 1> f;  ///< f(x, u) of (A.3)
  Eigen::Matrix<double, N, N> a;  ///< A_k = df/dx (5.18), (A.4)-(A.7)
  Eigen::Matrix<double, N, 1> g;  ///< B_k = df/du_1 (5.19), (A.8)
};
using Discrete = DiscreteN<kNx>;
using DiscreteTransient = DiscreteN<kNt>;

/// The continuous model of the transient tire: the rates, their Jacobian and the input column.
struct TransientRates {
  Vec5 xdot;  ///< dx/dt
  Mat5 j;     ///< d(dx/dt)/dx
  Vec5 b;     ///< d(dx/dt)/du_1
};

/// Known quantities of one step: the known inputs and the radii of (5.13).
struct KnownInputs {
  double t_to_nm = 0.0;  ///< u_2, transmission output torque
  double slip_radps =
      0.0;  ///< u_3, propeller-shaft slip speed w_r i_rd - w_f i_fd (rad/s), 0 overtaken
  double r_ef_m = 0.4;  ///< r_fef, compensated front effective radius (5.13)
  double r_er_m = 0.4;  ///< r_ref, rear effective radius
};

/// Continuous model (A.1) with its third-row slip corrected and the slip variant, then the
/// forward-Euler discretisation (A.2)-(A.3) over dt. `floor_*` keep the denominators away from 0.
Discrete discretise(const ModelParams& m, const Vec3& x, double t_f_nm, const KnownInputs& k,
                    double dt_s, double floor_wheel_radps);

/// The text's slip (4.3) of one axle and its derivatives in the axle's wheel speed and v_c.
struct SteadySlip {
  double lam = 0.0;
  double dlam_dw = 0.0;
  double dlam_dv = 0.0;
};
/// The text's slips of the model's states, [front, rear]: lambda_f = 1 - v_c / (r_fef (w_f + s))
/// (slip variant as in discretise), lambda_r = 1 - v_c / (r_ref w_r), the wheel speeds floored
/// as in (A.1).
std::array<SteadySlip, 2> steady_slips(const ModelParams& m, const Vec3& x, const KnownInputs& k,
                                       double floor_wheel_radps);

/// The continuous model with the transient tire (R.1): rows w_f, w_r, v_c of (A.1) with
/// F_i = C_i lambda'_i, and d lambda'_i/dt = (|v_c| / sigma_i) (lambda_i - lambda'_i), |v_c|
/// kept at least TransientSlipParams::min_speed_mps. An axle with sigma_i = 0 has the text's
/// F_i = C_i lambda_i (5.4)-(5.5) and a zero lambda'_i row and column.
TransientRates transient_rates(const ModelParams& m, const Vec5& x, double t_f_nm,
                               const KnownInputs& k, double floor_wheel_radps);

/// The exponential Euler step over transient_rates (exact for the linearised model over dt).
DiscreteTransient discretise(const ModelParams& m, const Vec5& x, double t_f_nm,
                             const KnownInputs& k, double dt_s, double floor_wheel_radps);

/// Result of one correction, over N states.
template <int N>
struct CorrectionN {
  Eigen::Matrix<double, N, 1> x;  ///< corrected state
  Eigen::Matrix<double, N, N> p;  ///< its covariance
  double d = 0.0;      ///< unknown-input estimate (of the step that ends at this measurement)
  double d_var = 0.0;  ///< its variance (F^T R~^-1 F)^-1
  Vec2 innov = Vec2::Zero();        ///< y - C x_p
  Vec2 innov_var = Vec2::Zero();    ///< diag of R~ = C P C^T + V
  double speed_residual = 0.0;      ///< the innovation's part the input cannot explain (unit alpha)
  double speed_residual_var = 0.0;  ///< its variance
  double speed_test_ratio = 0.0;    ///< residual^2 / (gate^2 variance)
  bool speed_fused = false;         ///< false: the speed failed its gate and was not fused
  bool ok = false;                  ///< false: R~ or F^T R~^-1 F not positive (nothing changed)
};
using Correction = CorrectionN<kNx>;

/// The correction step (5.28)-(5.31), corrected (docs/torque.md): with x_p = f(x, d_old) (5.27),
///   R~ = C P_p C^T + V,  F = C G,  M = (F^T R~^-1 F)^-1 F^T R~^-1,
///   d = d_old + M (y - C x_p)  (variance (F^T R~^-1 F)^-1),  x* = x_p + G (d - d_old),
///   x = x* + K (y - C x*) with the minimum-variance gain of Gillijns and De Moor (2007),
///   and P from the exact error propagation (symmetric by construction).
/// The speed output is gated first (test ratio above 1 at `gate_sd`): a rejected speed is
/// dropped, then only the input is estimated and x = x*. Never allocates; fixed-size Eigen.
Correction correct(const Vec3& x_pred, const Mat3& p_pred, const Vec3& g, const Mat23& c,
                   const Mat2& v, double d_old, const Vec2& y, double gate_sd);
/// The same over the transient tire's states.
CorrectionN<kNt> correct(const Vec5& x_pred, const Mat5& p_pred, const Vec5& g,
                         const Eigen::Matrix<double, kNy, kNt>& c, const Mat2& v, double d_old,
                         const Vec2& y, double gate_sd);

/// The filter's state over N states: the estimate, its covariance, and the fixed matrices.
template <int N>
struct FilterState {
  Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, N> p = Eigen::Matrix<double, N, N>::Identity();
  /// covariance of [x, T_f] (random walk)
  Eigen::Matrix<double, N + 1, N + 1> p_aug = Eigen::Matrix<double, N + 1, N + 1>::Identity();
  Eigen::Matrix<double, kNy, N> c;  ///< C_k of (5.14)
  Eigen::Matrix<double, N, N> w;    ///< W
  Eigen::Matrix<double, N, N> p0;   ///< P_xp,0
};

}  // namespace ekf_ui

/// Bits of EkfUiOutput::health.
namespace ekf_ui_health {
inline constexpr std::uint16_t kInactive = 1u << 0;  ///< outside the trigger window: holding
inline constexpr std::uint16_t kMeasurementInvalid = 1u << 1;  ///< w_f or v_c missing or stale
inline constexpr std::uint16_t kRejectedInput = 1u << 2;       ///< NaN/Inf at the door: rejected
inline constexpr std::uint16_t kInitialized = 1u << 3;         ///< (re)initialised at this step
inline constexpr std::uint16_t kSpeedRejected = 1u << 4;       ///< speed innovation failed its gate
inline constexpr std::uint16_t kCovarianceClamped = 1u << 5;   ///< a variance hit a floor/ceiling
inline constexpr std::uint16_t kStateFloored = 1u << 6;    ///< a state was kept off a model zero
inline constexpr std::uint16_t kNumericalReset = 1u << 7;  ///< a solve failed: reset next step
/// Bit 8 is free: a step length outside [0.5, 2] T_s is a gap (kGap), never clamped.
inline constexpr std::uint16_t kTransOutMissing = 1u << 9;  ///< T_to not valid
/// A step length outside [0.5, 2] T_s (docs/torque.md "Ticks and gaps"): re-initialised on
/// this measurement (with kInitialized) instead of predicting over the gap.
inline constexpr std::uint16_t kGap = 1u << 10;
}  // namespace ekf_ui_health

/// How the filter treats the input T_f.
enum class EkfInputModel {
  /// The published recursion (5.26)-(5.31), corrected: T_f has no prior and is re-estimated
  /// from each step's innovation (Gillijns-De Moor).
  kUnknownInput,
  /// A deviation from Ch. 5 (docs/torque.md): T_f is a fourth state with a random-walk
  /// process model T_f,k+1 = T_f,k + eta, var(eta) = process_sd_t_f_nm^2, and the ordinary
  /// EKF over z = [w_f, w_r, v_c, T_f]. As process_sd_t_f_nm -> infinity it becomes the
  /// unknown-input filter (tested).
  kRandomWalk,
};

struct EkfUiParams {
  ekf_ui::ModelParams model;
  EkfInputModel input_model = EkfInputModel::kUnknownInput;
  double process_sd_t_f_nm = 20.0;   ///< (N m per step) random-walk input model only
  double initial_sd_t_f_nm = 500.0;  ///< (N m) random-walk input model: prior of T_f at a start
  /// (1 per step) process noise on a transient slip lambda'_i (R.1), axles with sigma_i > 0
  double process_sd_slip = 1e-4;
  /// (1) initial sd of a transient slip, to which the start adds the part of the measured
  /// speeds' noise (V) in lambda_i; at a start lambda'_i = lambda_i of the measured speeds
  double initial_sd_slip = 0.01;
  /// (1) relative model error added to the published sigma only: sd = sqrt(var + (e T_f)^2).
  /// The filter's noise is white; the tire law's error on a real (or tcsim) tire is not, and
  /// scales with the torque (docs/torque.md). 0 publishes the filter's own variance.
  double sd_model_error_rel = 0.0;
  double sample_time_s = 0.01;  ///< (s) nominal T_s (5.5); a dt outside [0.5, 2] T_s is a gap
  double max_gap_s = 0.1;       ///< (s) a longer pause between active steps re-initialises
  /// Process noise W = diag(sd^2), per step (5.15); defaults W = diag[1, 1, 10] of 5.5.1.
  double process_sd_w_f_radps = 1.0;             ///< (rad/s)
  double process_sd_w_r_radps = 1.0;             ///< (rad/s)
  double process_sd_v_mps = 3.1622776601683795;  ///< (m/s)
  /// Measurement noise V = diag(sd^2) (5.15); defaults V = diag[1e-6, 1e-6] of 5.5.1.
  double meas_sd_w_f_radps = 1e-3;  ///< (rad/s)
  double meas_sd_v_mps = 1e-3;      ///< (m/s)
  /// Initial covariance P_xp,0 = diag(sd^2); default diag[1, 1, 1] of 5.5.1.
  double initial_sd_w_f_radps = 1.0;  ///< (rad/s)
  double initial_sd_w_r_radps = 1.0;  ///< (rad/s)
  double initial_sd_v_mps = 1.0;      ///< (m/s)
  double initial_torque_nm = 0.0;     ///< (N m) u_1(0) of 5.5.1
  /// (rad/s, rad/s, m/s) x(0) of 5.5.1, used when init_from_measurement is false.
  std::array<double, 3> initial_state{0.01, 0.01, 0.01};
  bool init_from_measurement = true;  ///< start from the measured [w_f, w_r, v] (docs/torque.md)
  double floor_wheel_radps = 0.5;     ///< (rad/s) states kept above this (denominators of (A.1))
  double floor_speed_mps = 0.1;       ///< (m/s)
  double min_variance = 1e-12;        ///< (state unit^2) variance floor
  double max_variance = 1e6;          ///< (state unit^2) variance ceiling
  /// (sd) gate on the speed innovation: rejected when nu^2 / (gate^2 S) > 1.
  double innovation_gate_sd = 5.0;
  /// (1) consecutive rejections after which the filter re-initialises on the measurement.
  int max_consecutive_rejections = 10;
};

struct EkfUiInput {
  std::int64_t time_ns = 0;
  double w_f_radps = 0.0;  ///< measured front axle speed (y_1)
  double w_r_radps = 0.0;  ///< measured rear axle speed (initialisation only)
  double v_mps = 0.0;      ///< v_c from the speed estimator (5.8) (y_2)
  ekf_ui::KnownInputs known;
  bool measurements_valid = false;  ///< w_f, w_r and v_c valid at this tick
  bool t_to_valid = false;
  bool active = false;  ///< inside the trigger window (accelerating, clutch engaged)
  bool reinit = false;  ///< re-initialise (clutch engaged again after being open)
};

/// Per-measurement diagnostics (PX4 habit): innovation, its variance, the test ratio
/// nu^2 / (gate^2 S), whether it was rejected and whether it was fused.
struct MeasurementDiag {
  double innovation = 0.0;
  double variance = 0.0;
  double test_ratio = 0.0;
  bool rejected = false;
  bool fused = false;
};

struct EkfUiOutput {
  double t_f_nm = 0.0;                     ///< u_1 estimate
  double t_f_sd_nm = 0.0;                  ///< its standard deviation, sqrt((F^T R~^-1 F)^-1)
  ekf_ui::Vec3 x = ekf_ui::Vec3::Zero();   ///< state estimate [w_f, w_r, v_c]
  ekf_ui::Vec3 sd = ekf_ui::Vec3::Zero();  ///< state standard deviations
  std::array<MeasurementDiag, ekf_ui::kNy> meas{};  ///< per output: w_f, v_c
  std::uint16_t health = 0;                         ///< ekf_ui_health bits
  bool valid = false;                               ///< t_f_nm is an estimate of this step
};

class EkfUi {
 public:
  using Params = EkfUiParams;
  explicit EkfUi(const Params& p);
  EkfUiOutput step(const EkfUiInput& in);
  void reset();
  const Params& params() const { return p_; }
  bool initialized() const { return initialized_; }

 private:
  template <int N>
  void initialize(ekf_ui::FilterState<N>& fs, const EkfUiInput& in);
  bool inputs_finite(const EkfUiInput& in) const;
  template <int N>
  EkfUiOutput step_unknown_input(ekf_ui::FilterState<N>& fs, const EkfUiInput& in, double dt,
                                 EkfUiOutput out);
  template <int N>
  EkfUiOutput step_random_walk(ekf_ui::FilterState<N>& fs, const EkfUiInput& in, double dt,
                               EkfUiOutput out);
  void count_speed_rejection(bool fused, EkfUiOutput& out);
  template <int N>
  void floor_states(ekf_ui::FilterState<N>& fs, EkfUiOutput& out);

  Params p_;
  /// true: either relaxation length is above 0 and the filter runs on `t_` (R.1), else on `q_`
  bool transient_ = false;
  ekf_ui::Mat2 v_;                      ///< V
  ekf_ui::FilterState<ekf_ui::kNx> q_;  ///< the quasi-static tire's x = [w_f, w_r, v_c]
  ekf_ui::FilterState<ekf_ui::kNt>
      t_;           ///< the transient tire's [w_f, w_r, v_c, lambda'_f, lambda'_r]
  double d_ = 0.0;  ///< last input estimate (u_1,k of (5.27))
  bool initialized_ = false;
  bool reset_pending_ = false;
  int rejections_ = 0;
  std::int64_t last_time_ns_ = 0;
  ekf_ui::KnownInputs last_known_{};  ///< known inputs of the step being predicted over
};

}  // namespace tcestd::est
