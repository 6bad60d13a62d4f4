// Deadbeat adaptive backstepping of Chapter 3: the actuator in parametric semi-strict-feedback
// form (3.4) with the cubic cam h(x_1) (3.2)-(3.3), Euler-discretized (3.5)-(3.6); the
// auxiliary states (3.7)-(3.11); the normalized least-squares estimate of d (3.12)-(3.14);
// and the control law derived from (3.15) so that the closed loop is (3.18)-(3.19).
//
// Two uses share the estimate:
//  - estimation only (step): beside the vehicle's own position controller, from the measured
//    cam position and motor voltage. x_2 is the Euler difference of x_1 (3.6, first row), so
//    the regression runs two samples behind; x_3 comes from a current observer of (2.1).
//  - control (control): bench/HIL, the full state in, the motor voltage command out, with
//    saturation and a refusal (NaN command, flag) when inputs are stale or not finite.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>

#include "tcestd/estimators/tick_clock.hpp"
#include "tcestd/estimators/touchpoint/actuator_model.hpp"
#include "tcestd/estimators/touchpoint/ball_ramp_friction.hpp"

namespace tcestd::est {

struct BacksteppingParams {
  ActuatorParams actuator;  ///< its cam_polynomial is the g of (3.3) in h(x_1) (3.2)
  BallRampFrictionParams friction;
  double period_s = 0.01;            ///< (s) T of the Euler discretization (3.5)
  double kappa = 0.04;               ///< (rad^2) kappa of (3.13)-(3.14): epsilon noise variance
  double initial_covariance = 1.0;   ///< ((N m)^2) P(0) of (3.14): prior variance of d
  double forgetting = 0.998;         ///< (1) lambda in (0, 1]; 1 is the text's (3.14)
  double touchpoint_min_m = 1.0e-3;  ///< (m) projection bound; assumed
  double touchpoint_max_m = 2.5e-3;  ///< (m) projection bound; assumed
  double initial_touchpoint_m = std::numeric_limits<double>::quiet_NaN();  ///< (m) NaN: x_c0
  double converged_sd_m = 5.0e-6;        ///< (m) converged when the estimate's SD is below
  std::uint32_t min_samples = 50;        ///< (1) and at least this many updates were made
  double reference_filter_tau_s = 0.05;  ///< (s) low-pass on a slow reference, 3.4.1; 0: none
  /// (V) |u| limit of the control law's command; NaN: the actuator's supply_voltage_v.
  double command_limit_v = std::numeric_limits<double>::quiet_NaN();
};

struct BacksteppingInput {
  std::int64_t time_ns = 0;      ///< tick time: (3.5) needs one period between steps
  double motor_voltage_v = 0.0;  ///< u(k) applied by the vehicle's controller
  double motor_angle_rad = 0.0;  ///< x_1(k) from the cam sensor
  double ball_m = 0.0;           ///< x_b(k)
  bool adapt = false;            ///< trigger active
  bool valid = false;
};

/// Bits of BacksteppingOutput::health.
namespace backstepping_health {
inline constexpr std::uint8_t kRejectedInput = 1u << 0;  ///< not finite or not valid: no update
/// Not one period since the last step (docs/touchpoint.md "Ticks and gaps"): restarted from
/// this sample, no update.
inline constexpr std::uint8_t kTickGap = 1u << 1;
}  // namespace backstepping_health

struct BacksteppingOutput {
  double x_ct_m = 0.0;  ///< touchpoint from theta-hat through (2.16)
  double d_nm = 0.0;    ///< theta-hat, the estimate of d
  double sd_m =
      0.0;  ///< SD of x_ct: the gains of (3.13)-(3.14) and the residual's long-run variance
  double epsilon_rad = 0.0;  ///< epsilon of (3.12)
  double f_f_n = 0.0;        ///< friction used in g_2
  BallRampFrictionBranch branch = BallRampFrictionBranch::kNone;
  std::uint32_t samples = 0;
  bool adapted = false;
  bool at_bound = false;
  bool converged = false;
  bool valid = false;       ///< converged at least once since reset
  std::uint8_t health = 0;  ///< backstepping_health
};

struct BacksteppingControlInput {
  std::int64_t time_ns = 0;          ///< tick time: (3.12) pairs steps one period apart
  double x1_rad = 0.0;               ///< theta_1
  double x2_radps = 0.0;             ///< d theta_1/dt
  double x3 = 0.0;                   ///< (K_t/J_m) i (rad/s^2)
  double reference_rad = 0.0;        ///< r: motor-angle reference (three steps ahead if preview)
  bool reference_is_preview = true;  ///< r is r(k+3); false: filter it (3.4.1), track delayed
  bool adapt = true;
  bool valid = false;  ///< inputs fresh
};

struct BacksteppingControlOutput {
  double u_v = std::numeric_limits<double>::quiet_NaN();  ///< command; NaN when refused
  double u_unsaturated_v = std::numeric_limits<double>::quiet_NaN();
  double d_nm = 0.0;
  double z3 = 0.0;  ///< z_3(k) of (3.11)
  bool saturated = false;
  bool refused = false;  ///< inputs stale or not finite: no command
  /// Not one period since the last command (docs/touchpoint.md "Ticks and gaps"): no update,
  /// the reference filter restarted; the command is computed from this tick's state.
  bool gap = false;
};

class DeadbeatBackstepping {
 public:
  using Params = BacksteppingParams;
  using Input = BacksteppingInput;
  using Output = BacksteppingOutput;

  explicit DeadbeatBackstepping(const Params& p);
  Output step(const Input& in);
  BacksteppingControlOutput control(const BacksteppingControlInput& in);
  void reset();
  const Params& params() const { return p_; }
  const ActuatorModel& model() const { return model_; }

  /// h(x_1) of (3.2): the spring's load torque at the motor, affine part of d excluded.
  double h(double x1_rad) const;
  /// g_2(x_1, x_2) of (3.4) with a known friction torque (N m) added to the load.
  double g2(double x1_rad, double x2_radps, double friction_nm) const;
  /// g_3(x_2, x_3) of (3.4).
  double g3(double x2_radps, double x3) const;
  /// beta of (3.4): K_t / (J_m L) (docs/equations.md "Slips in the text").
  double beta() const { return beta_; }
  /// f_2 of (3.4): -1/J_m.
  double f2() const { return f2_; }
  /// What a restart must keep (the learned-state file, schema 3): the estimate, its
  /// covariance and the health sums. The short histories (the last samples, the residual lags)
  /// restart as after a gap.
  struct LearnedState {
    double theta_nm = 0.0;              ///< (N m) theta-hat of (3.13)
    double p_cov = 0.0;                 ///< P of (3.14)
    double prior_gain = 1.0;            ///< prod a: what is left of the initial error
    double last_a = 0.0;                ///< a of the latest update
    std::array<double, 5> coef_sum{};   ///< S_l, l = 0..4 (docs/touchpoint.md, "Health")
    std::array<double, 5> resid_cov{};  ///< the residual's autocovariances, lags 0..4
    std::uint32_t samples = 0;
    bool valid = false;
  };
  LearnedState learned_state() const;
  /// Adopt a saved state, theta clamped into the projection bounds; false, nothing changed,
  /// when a value is not finite or out of its range.
  bool set_learned_state(const LearnedState& s);
  /// x_3 = (K_t/J_m) i at the last step's instant, from the current observer (control mode).
  double x3_at_last_step() const { return x3_[0]; }

 private:
  void update(double eps, double phi, Output* out);  // (3.13)-(3.14)
  double noise_variance_nm2() const;                 // Var(theta-hat) from the noise in (3.12)
  void break_lags();                                 // no update this sample
  double known_load_nm(double x1, double x2, double x3, Output* out) const;

  Params p_;
  ActuatorModel model_;
  BallRampFriction friction_;
  double beta_ = 0.0, f2_ = 0.0;
  double d_min_ = 0.0, d_max_ = 0.0, prior_sd_nm_ = 0.0, current_pole_ = 0.0;
  double ref_alpha_ = 1.0;

  double theta_ = 0.0;
  double p_cov_ = 0.0;
  std::uint32_t samples_ = 0;

  // Health (docs/touchpoint.md, "Health"). theta~(k) = prior_gain_ theta~(0) + sum_i c_i v_i,
  // v the noise in epsilon of (3.12), from (3.13)-(3.14): theta~ <- a theta~ + K v with
  // a = kappa/(kappa + phi P phi), K = P phi/(kappa + phi P phi). The noise in epsilon spans
  // x_1(k)..x_1(k-4) (see step), so it is MA(kLags): its autocovariances past lag kLags vanish.
  static constexpr int kLags = 4;
  double prior_gain_ = 1.0;                    ///< prod a: what is left of theta~(0)
  double last_a_ = 0.0;                        ///< a of the latest update
  std::array<double, kLags + 1> coef_sum_{};   ///< sum_i c_i c_{i+l}, l = 0..kLags
  std::array<double, kLags> coef_{};           ///< the newest c_i, newest first
  std::array<double, kLags + 1> resid_cov_{};  ///< autocovariances of epsilon, l = 0..kLags
  std::array<double, kLags> resid_hist_{};     ///< epsilon of the previous updates, newest first
  std::uint32_t resid_n_ = 0;                  ///< residuals in the history (0..kLags)
  bool valid_ = false;

  // Estimation-only history: x_1 and the model terms two samples back.
  int hist_ = 0;              ///< valid samples in the history (0..3)
  double x1_[3] = {0, 0, 0};  ///< x_1(k), x_1(k-1), x_1(k-2)
  double x3_[3] = {0, 0, 0};  ///< x_3 at the same instants
  double xb_[3] = {0, 0, 0};
  bool adapt_[3] = {false, false, false};
  double current_a_ = 0.0;
  TickClock clock_;  ///< the last accepted step's time, against period_s

  // Control history.
  bool have_z3_ = false;
  double z3_prev_ = 0.0;
  double ref_f_ = 0.0;
  bool ref_init_ = false;
  TickClock control_clock_;  ///< the last command's time
};

/// The closed loops compared in 3.3.2: the deadbeat A_z of (3.19), and the controller
/// canonical M of (3.32) with all three poles at `pole` (m_1 = -p^3, m_2 = 3p^2, m_3 = -3p).
Eigen::Matrix3d deadbeat_closed_loop();
Eigen::Matrix3d canonical_closed_loop(double pole);

}  // namespace tcestd::est
