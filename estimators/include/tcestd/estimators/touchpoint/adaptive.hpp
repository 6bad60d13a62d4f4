// Adaptive touchpoint estimator of Chapter 2: the exactly discretized actuator (2.19)-(2.21)
// as state-space filters G_u(z), G_d(z); the parametric model (2.22); the normalized-gradient
// law (2.23)-(2.24) with a projection into calibrated bounds (docs/touchpoint.md "Choices
// where the text is wrong or silent"); d to x_ct through (2.16); the friction correction
// (2.28)-(2.29) with a selectable friction model.
//
// The friction correction is applied on the input side: the friction torque c_f F_f (2.28) is
// a known part of the load, fed through G_d(z) beside u, so that theta estimates the
// friction-free d of (2.27) and x_ct follows from (2.16) directly. With F_f constant this
// equals the text's x_ct = x'_ct + F_f/k_c (2.29); with F_f varying sample to sample it does
// not smear friction into the averaged estimate. docs/touchpoint.md derives it.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "tcestd/estimators/tick_clock.hpp"
#include "tcestd/estimators/touchpoint/actuator_model.hpp"
#include "tcestd/estimators/touchpoint/ball_ramp_friction.hpp"

namespace tcestd::est {

struct AdaptiveParams {
  ActuatorParams actuator;
  BallRampFrictionParams friction;
  double period_s = 0.01;            ///< (s) T of the exact discretization (2.21)
  double gamma = 0.05;               ///< (1) Gamma of (2.24), in (0, 2)
  double tau = 1.0;                  ///< ((rad/(N m))^2) tau of m^2 = tau + phi^2
  double touchpoint_min_m = 1.0e-3;  ///< (m) projection bound; assumed
  double touchpoint_max_m = 2.5e-3;  ///< (m) projection bound; assumed
  double initial_touchpoint_m = std::numeric_limits<double>::quiet_NaN();  ///< (m) NaN: x_c0
  double min_regressor_rad_per_nm = 1.0;  ///< (rad/(N m)) no update while |phi| is below
  double converged_sd_m = 5.0e-6;         ///< (m) converged when the estimate's SD is below
  std::uint32_t min_samples = 50;         ///< (1) and at least this many updates were made
  /// (s) the settling filter of (2.22): the output error y' passes through F(z) = c D(z)/Lambda(z),
  /// D the characteristic polynomial of A_d, Lambda the same with every pole slower than
  /// e^{-T/this} moved to that radius (docs/touchpoint.md "Settling within a release").
  /// 0: the text's (2.22), y' as the filters give it.
  double settle_tau_s = 0.0;
};

struct AdaptiveInput {
  std::int64_t time_ns = 0;        ///< tick time: the filters need one period between steps
  double motor_voltage_v = 0.0;    ///< u(k), held over the coming period (ZOH)
  double motor_angle_rad = 0.0;    ///< y(k) = theta_1 from the cam sensor
  double motor_speed_radps = 0.0;  ///< filtered d theta_1/dt (friction's drive force)
  double ball_m = 0.0;             ///< x_b (2.7)
  double ball_velocity_mps = 0.0;  ///< v of the friction models
  bool adapt = false;              ///< trigger active: update theta
  bool valid = false;              ///< all of the above valid this tick
};

/// Bits of AdaptiveOutput::health.
namespace adaptive_touchpoint_health {
inline constexpr std::uint8_t kRejectedInput = 1u << 0;  ///< not finite or not valid: no update
/// Not one period since the last step (docs/touchpoint.md "Ticks and gaps"): restarted from
/// this sample, no update.
inline constexpr std::uint8_t kTickGap = 1u << 1;
}  // namespace adaptive_touchpoint_health

struct AdaptiveOutput {
  double x_ct_m = 0.0;              ///< touchpoint from theta through (2.16)
  double x_ct_uncorrected_m = 0.0;  ///< x'_ct of (2.29): what the load alone implies this tick
  double d_nm = 0.0;                ///< theta, the estimate of d (2.27)
  double sd_m = 0.0;                ///< standard deviation of x_ct (noise and initial error)
  double f_f_n = 0.0;               ///< friction force used this tick (2.28)
  double f_n_n = 0.0;               ///< clutch normal force implied by the estimate (2.11)
  double epsilon_rad = 0.0;         ///< epsilon of (2.23) (0 when not adapting)
  BallRampFrictionBranch branch = BallRampFrictionBranch::kNone;
  std::uint32_t samples = 0;  ///< updates made since reset
  bool adapted = false;       ///< theta updated this tick
  bool at_bound = false;      ///< the projection clipped theta
  bool converged = false;     ///< samples >= min_samples and sd_m < converged_sd_m
  bool valid = false;         ///< converged at least once since reset
  std::uint8_t health = 0;    ///< adaptive_touchpoint_health
};

class AdaptiveTouchpoint {
 public:
  using Params = AdaptiveParams;
  using Input = AdaptiveInput;
  using Output = AdaptiveOutput;

  explicit AdaptiveTouchpoint(const Params& p);
  Output step(const Input& in);
  void reset();

  /// What the estimator has learned (theta and its adaptation state), for the learned-state
  /// file; the filter states are not learned and restart from zero.
  struct LearnedState {
    double theta_nm = 0.0;      ///< (N m) theta of (2.24)
    double resid_var = 0.0;     ///< ((N m)^2) EW residual variance
    double decay = 1.0;         ///< (1) what is left of the initial error
    double gain = 0.0;          ///< (1) last effective gain
    std::uint32_t samples = 0;  ///< updates made
    bool valid = false;         ///< converged at least once
  };
  LearnedState learned_state() const;
  /// Adopt a learned state, theta clamped into the projection bounds; false if not finite.
  bool set_learned_state(const LearnedState& s);
  const Params& params() const { return p_; }
  const ActuatorModel& model() const { return model_; }
  const DiscreteActuator& discrete() const { return disc_; }

 private:
  void init_filters(double y);
  void init_settling(double period_s);
  double settle(double y_prime);

  Params p_;
  ActuatorModel model_;
  DiscreteActuator disc_;
  BallRampFriction friction_;
  ActuatorVector phi_ss_ = ActuatorVector::Zero();  ///< steady state of G_d's filter for d = 1
  double d_min_ = 0.0, d_max_ = 0.0;                ///< projection bounds on theta
  double prior_sd_nm_ = 0.0;                        ///< SD of theta before any update
  double current_pole_ = 0.0;                       ///< e^{-R T / L}, current observer

  // Filter states of (2.21): G_u u, G_d (friction and open-clutch load), G_d 1 = phi.
  ActuatorVector x_u_ = ActuatorVector::Zero();
  ActuatorVector x_f_ = ActuatorVector::Zero();
  ActuatorVector x_phi_ = ActuatorVector::Zero();
  bool filters_ready_ = false;
  TickClock clock_;  ///< the last accepted step's time, against period_s
  // Settling filter F(z) = gain D(z)/Lambda(z) on y' (settle_tau_s > 0): coefficients of
  // z^-1..z^-3.
  bool settling_ = false;
  std::array<double, 3> d_coef_{};   ///< D(z) = 1 + d_1 z^-1 + d_2 z^-2 + d_3 z^-3
  std::array<double, 3> l_coef_{};   ///< Lambda(z), likewise
  double settle_gain_ = 1.0;         ///< Lambda(1)/D(1): F(1) = 1
  double settle_noise_gain_ = 1.0;   ///< sum of F's squared impulse response (white-noise power)
  std::array<double, 3> y_hist_{};   ///< y'(k-1..k-3)
  std::array<double, 3> yf_hist_{};  ///< F y'(k-1..k-3)
  bool settle_fresh_ = true;         ///< histories start from the next sample
  double theta_ = 0.0;
  double current_a_ = 0.0;  ///< observed motor current (A), eq. (2.1)
  double resid_var_ = 0.0;  ///< EW variance of the one-sample estimate about theta ((N m)^2)
  double decay_ = 1.0;      ///< product of (1 - g): what is left of the initial error
  double gain_ = 0.0;       ///< last effective gain g = Gamma phi^2 / m^2
  std::uint32_t samples_ = 0;
  bool valid_ = false;
};

}  // namespace tcestd::est
