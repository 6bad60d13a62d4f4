#include "tcestd/estimators/touchpoint/adaptive.hpp"

#include "scheme_estimate.hpp"
#include "tcestd/estimators/touchpoint/clutch_spring.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>

namespace tcestd::est {

namespace s = actuator_state;

AdaptiveTouchpoint::AdaptiveTouchpoint(const Params& p)
    : p_(p),
      model_(p.actuator),
      disc_(model_.discretize(p.period_s)),
      friction_(p.friction),
      clock_(p.period_s) {
  // Steady state of the unit-step regressor filter: (I - A_d) x = B_dd (K > 0 keeps it
  // regular). Solved once, here, never in step().
  phi_ss_ = (ActuatorMatrix::Identity() - disc_.a_d).partialPivLu().solve(disc_.b_dd);
  // d falls as x_ct grows (2.16): the touchpoint bounds map to swapped d bounds.
  d_min_ = model_.d_from_touchpoint(p.touchpoint_max_m);
  d_max_ = model_.d_from_touchpoint(p.touchpoint_min_m);
  prior_sd_nm_ = (d_max_ - d_min_) / std::sqrt(12.0);  // uniform between the bounds
  const ActuatorParams& a = p.actuator;
  current_pole_ = std::exp(-a.motor_resistance_ohm * p.period_s / a.motor_inductance_h);
  if (p.settle_tau_s > 0.0) init_settling(p.period_s);
  reset();
}

void AdaptiveTouchpoint::init_settling(double period_s) {
  // docs/touchpoint.md "Settling within a release": D(z) annihilates every free response of
  // x(k+1) = A_d x(k) (Cayley-Hamilton, D(A_d) = 0), so D(z) y' holds d alone after three
  // samples whatever the filters' states were; Lambda(z) keeps D's fast poles and moves the
  // slow ones to radius e^{-T/settle_tau_s}, so F = D/Lambda is a lead on those modes only.
  using Complex = std::complex<double>;
  const Eigen::EigenSolver<ActuatorMatrix> es(disc_.a_d, false);
  const double radius = std::exp(-period_s / p_.settle_tau_s);
  std::array<Complex, 3> pd{}, pl{};
  for (int i = 0; i < 3; ++i) {
    pd[i] = es.eigenvalues()(i);
    pl[i] = std::abs(pd[i]) > radius ? pd[i] * (radius / std::abs(pd[i])) : pd[i];
  }
  // (1 - a z^-1)(1 - b z^-1)(1 - c z^-1): real for conjugate pairs.
  const auto coefficients = [](const std::array<Complex, 3>& r) {
    return std::array<double, 3>{-(r[0] + r[1] + r[2]).real(),
                                 (r[0] * r[1] + r[1] * r[2] + r[0] * r[2]).real(),
                                 -(r[0] * r[1] * r[2]).real()};
  };
  d_coef_ = coefficients(pd);
  l_coef_ = coefficients(pl);
  const double d1 = 1.0 + d_coef_[0] + d_coef_[1] + d_coef_[2];
  const double l1 = 1.0 + l_coef_[0] + l_coef_[1] + l_coef_[2];
  if (!(std::fabs(d1) > 1e-12) || !std::isfinite(l1 / d1)) return;  // a pole at 1: no DC gain
  settle_gain_ = l1 / d1;
  // White-noise power gain of F, from its impulse response (Lambda is stable: radius < 1).
  std::array<double, 3> in{}, outh{};
  double power = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const double x = k == 0 ? 1.0 : 0.0;
    const double y =
        settle_gain_ * (x + d_coef_[0] * in[0] + d_coef_[1] * in[1] + d_coef_[2] * in[2]) -
        (l_coef_[0] * outh[0] + l_coef_[1] * outh[1] + l_coef_[2] * outh[2]);
    in = {x, in[0], in[1]};
    outh = {y, outh[0], outh[1]};
    power += y * y;
  }
  settle_noise_gain_ = power;
  settling_ = true;
}

double AdaptiveTouchpoint::settle(double y_prime) {
  if (settle_fresh_) {
    // Started from the first sample, as if y' had been there for ever (F(1) = 1).
    y_hist_ = {y_prime, y_prime, y_prime};
    yf_hist_ = y_hist_;
    settle_fresh_ = false;
  }
  const double yf =
      settle_gain_ *
          (y_prime + d_coef_[0] * y_hist_[0] + d_coef_[1] * y_hist_[1] + d_coef_[2] * y_hist_[2]) -
      (l_coef_[0] * yf_hist_[0] + l_coef_[1] * yf_hist_[1] + l_coef_[2] * yf_hist_[2]);
  y_hist_ = {y_prime, y_hist_[0], y_hist_[1]};
  yf_hist_ = {yf, yf_hist_[0], yf_hist_[1]};
  return yf;
}

void AdaptiveTouchpoint::reset() {
  const double x0 = std::isfinite(p_.initial_touchpoint_m) ? p_.initial_touchpoint_m
                                                           : p_.actuator.nominal_touchpoint_m;
  theta_ = std::clamp(model_.d_from_touchpoint(x0), d_min_, d_max_);
  x_u_.setZero();
  x_f_.setZero();
  x_phi_.setZero();
  filters_ready_ = false;
  clock_.reset();
  current_a_ = 0.0;
  resid_var_ = 0.0;
  decay_ = 1.0;
  gain_ = 0.0;
  samples_ = 0;
  valid_ = false;
}

void AdaptiveTouchpoint::init_filters(double y) {
  // Start as if the actuator had been at rest at y: the regressor filter at its steady
  // state, the load filter holding the rest of the position. What this misses (speed,
  // current) decays with the actuator's own modes, faster than the trigger's dwell.
  x_u_.setZero();
  x_phi_ = phi_ss_;
  x_f_.setZero();
  x_f_(s::kPosition) = y - theta_ * phi_ss_(s::kPosition);
  filters_ready_ = true;
  settle_fresh_ = true;
}

AdaptiveOutput AdaptiveTouchpoint::step(const Input& in) {
  Output out;
  const double kc = p_.actuator.clutch_stiffness_n_per_m;
  const double c_f = model_.torque_per_force_m();
  const bool finite = std::isfinite(in.motor_voltage_v) && std::isfinite(in.motor_angle_rad) &&
                      std::isfinite(in.motor_speed_radps) && std::isfinite(in.ball_m) &&
                      std::isfinite(in.ball_velocity_mps);
  if (!finite || !in.valid) {
    // Rejected at the door: nothing is updated, and the filters restart when inputs return.
    filters_ready_ = false;
    clock_.reset();
    out.health |= adaptive_touchpoint_health::kRejectedInput;
  } else {
    // (2.21) holds for steps one period apart: after a gap the filters restart from this
    // sample, as after a rejected one, and theta waits for the next sample.
    const bool gap = clock_.step(in.time_ns) == TickSpacing::kGap;
    if (gap) out.health |= adaptive_touchpoint_health::kTickGap;
    if (gap) filters_ready_ = false;
    if (!filters_ready_) init_filters(in.motor_angle_rad);
    const double x_ct_hat = model_.touchpoint_from_d(theta_);
    const ActuatorParams& a = p_.actuator;

    // Known part of the load beyond K theta_1 + d, fed through G_d (see the header).
    double load_nm = 0.0;
    const bool engaged = in.ball_m > x_ct_hat;
    if (engaged) {
      // eq. (2.11) with the current estimate, and the knee's departure from it
      // (clutch_spring.hpp); the actuator's drive force from its own signals, eqs. (2.1)-(2.2)
      // without the inertia term (F_e is only used when stuck).
      const double knee_m = clutch_knee_departure_m(a, in.ball_m - x_ct_hat);
      const double f_n = kc * (in.ball_m - x_ct_hat + knee_m);
      const double lever = model_.cam_lever_factor(in.motor_angle_rad / a.reduction_ratio);
      const double f_a =
          (a.torque_constant_nm_per_a * current_a_ - a.motor_damping_nms * in.motor_speed_radps) /
          (lever * c_f);
      const BallRampFrictionResult fr = friction_.force(in.ball_velocity_mps, f_n, f_n - f_a);
      out.f_f_n = fr.f_f_n;
      out.f_n_n = f_n;
      out.branch = fr.branch;
      load_nm = c_f * fr.f_f_n;  // eq. (2.28): the friction term of d, as a torque
      // The cam's departure from the tangent (2.16) is linearised on: with the cubic (3.3) the
      // spring's load is k_c c_f (x_b(theta_1) - x_ct), Ch. 3's h(x_1) + d; what the tangent
      // misses is a known function of theta_1, fed through G_d like the friction.
      load_nm += model_.d_per_touchpoint_nm_per_m() *
                 model_.ball_off_tangent_m(in.motor_angle_rad / a.reduction_ratio);
      // The knee likewise: with it the spring's load is k_c c_f (x_b - x_ct + departure), and
      // the departure at the current estimate is a known load, so theta-hat is the d of the
      // touchpoint where F_N starts (docs/touchpoint.md, "The physical touchpoint").
      if (knee_m != 0.0) load_nm += model_.d_per_touchpoint_nm_per_m() * knee_m;
      // With the lever following the cam the whole force at the ball, spring and friction,
      // reaches the motor through c_f l(theta_2)/l(theta_op): the part beyond c_f is known at
      // the current estimate as well (docs/touchpoint.md "The lever follows the cam").
      if (lever != 1.0) load_nm += (lever - 1.0) * c_f * (f_n + fr.f_f_n);
    } else {
      // Ball off the clutch: no load at all, where the model (2.16) would say K theta_1 + d.
      load_nm = -(model_.stiffness_nm_per_rad() * in.motor_angle_rad + theta_);
    }

    // eq. (2.22): y' = y - G_u u (and the known load through G_d), phi = G_d 1.
    // With the settling filter, y' is F(z) y' and phi its steady value (F(1) = 1).
    const double y_out_err = in.motor_angle_rad - x_u_(s::kPosition) - x_f_(s::kPosition);
    const double y_prime = settling_ ? settle(y_out_err) : y_out_err;
    const double phi = x_phi_(s::kPosition);
    out.x_ct_uncorrected_m =
        std::fabs(phi) > 0.0 ? model_.touchpoint_from_d(y_prime / phi) + out.f_f_n / kc : x_ct_hat;
    if (in.adapt && !gap && std::fabs(phi) >= p_.min_regressor_rad_per_nm) {
      const double eps = theta_ * phi - y_prime;  // eq. (2.23)
      const double m2 = p_.tau + phi * phi;       // m^2 of (2.24)
      const double updated = theta_ - p_.gamma * phi * eps / m2;
      // eq. (2.24) with a projection: the update is clipped into the bounds rather than frozen
      // once a bound is reached (docs/touchpoint.md "Choices where the text is wrong or silent").
      theta_ = std::clamp(updated, d_min_, d_max_);
      out.at_bound = updated != theta_;
      out.adapted = true;
      out.epsilon_rad = eps;
      // Health: the update is an exponentially weighted mean of the one-sample estimates
      // y'/phi with weight g; its noise variance is var * g / (2 - g).
      gain_ = std::clamp(p_.gamma * phi * phi / m2, 0.0, 1.0);
      const double r = eps / phi;
      ++samples_;
      const double g_var = std::max(gain_, 1.0 / samples_);
      // F passes white noise with power settle_noise_gain_ at lag 0 but 1 at DC, where the
      // slow update averages: the variance of the unfiltered one-sample estimates is kept.
      resid_var_ += g_var * (r * r / settle_noise_gain_ - resid_var_);
      decay_ *= 1.0 - gain_;
    }

    // Propagate the filters with u(k) held over the period, eq. (2.21).
    x_u_ = disc_.a_d * x_u_ + disc_.b_ud * in.motor_voltage_v;
    x_f_ = disc_.a_d * x_f_ + disc_.b_dd * load_nm;
    x_phi_ = disc_.a_d * x_phi_ + disc_.b_dd;
    // Current observer, eq. (2.1) discretized exactly for u and speed held over the period.
    current_a_ = current_pole_ * current_a_ +
                 (1.0 - current_pole_) *
                     (in.motor_voltage_v - a.back_emf_v_s_per_rad * in.motor_speed_radps) /
                     a.motor_resistance_ohm;
  }

  const double noise_var =
      gain_ > 0.0 && gain_ < 2.0 ? resid_var_ * gain_ / (2.0 - gain_) : resid_var_;
  const double sd_nm = std::sqrt(noise_var + (decay_ * prior_sd_nm_) * (decay_ * prior_sd_nm_));
  detail::publish_estimate(out, model_, p_, theta_, sd_nm, samples_, valid_);
  return out;
}

AdaptiveTouchpoint::LearnedState AdaptiveTouchpoint::learned_state() const {
  return LearnedState{theta_, resid_var_, decay_, gain_, samples_, valid_};
}

bool AdaptiveTouchpoint::set_learned_state(const LearnedState& s) {
  if (!std::isfinite(s.theta_nm) || !std::isfinite(s.resid_var) || !std::isfinite(s.decay) ||
      !std::isfinite(s.gain) || s.resid_var < 0.0 || s.decay < 0.0 || s.decay > 1.0)
    return false;
  theta_ = std::clamp(s.theta_nm, d_min_, d_max_);  // restored values clamped to sane ranges
  resid_var_ = s.resid_var;
  decay_ = s.decay;
  gain_ = s.gain;
  samples_ = s.samples;
  valid_ = s.valid;
  return true;
}

}  // namespace tcestd::est
