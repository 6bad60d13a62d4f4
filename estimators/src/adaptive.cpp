#include "tcestd/estimators/touchpoint/adaptive.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace tcestd::est {

namespace s = actuator_state;

AdaptiveTouchpoint::AdaptiveTouchpoint(const Params& p)
    : p_(p), model_(p.actuator), disc_(model_.discretize(p.period_s)), friction_(p.friction) {
  // Steady state of the unit-step regressor filter: (I - A_d) x = B_dd (K > 0 keeps it
  // regular). Solved once, here, never in step().
  phi_ss_ = (ActuatorMatrix::Identity() - disc_.a_d).partialPivLu().solve(disc_.b_dd);
  // d falls as x_ct grows (2.16): the touchpoint bounds map to swapped d bounds.
  d_min_ = model_.d_from_touchpoint(p.touchpoint_max_m);
  d_max_ = model_.d_from_touchpoint(p.touchpoint_min_m);
  prior_sd_nm_ = (d_max_ - d_min_) / std::sqrt(12.0);  // uniform between the bounds
  const ActuatorParams& a = p.actuator;
  current_pole_ = std::exp(-a.motor_resistance_ohm * p.period_s / a.motor_inductance_h);
  reset();
}

void AdaptiveTouchpoint::reset() {
  const double x0 = std::isfinite(p_.initial_touchpoint_m) ? p_.initial_touchpoint_m
                                                           : p_.actuator.nominal_touchpoint_m;
  theta_ = std::clamp(model_.d_from_touchpoint(x0), d_min_, d_max_);
  x_u_.setZero();
  x_f_.setZero();
  x_phi_.setZero();
  filters_ready_ = false;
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
    out.rejected = true;
  } else {
    if (!filters_ready_) init_filters(in.motor_angle_rad);
    const double x_ct_hat = model_.touchpoint_from_d(theta_);
    const ActuatorParams& a = p_.actuator;

    // Known part of the load beyond K theta_1 + d, fed through G_d (see the header).
    double load_nm = 0.0;
    const bool engaged = in.ball_m > x_ct_hat;
    if (engaged) {
      // eq. (2.11) with the current estimate; the actuator's drive force from its own
      // signals, eqs. (2.1)-(2.2) without the inertia term (F_e is only used when stuck).
      const double f_n = kc * (in.ball_m - x_ct_hat);
      const double f_a =
          (a.torque_constant_nm_per_a * current_a_ - a.motor_damping_nms * in.motor_speed_radps) /
          c_f;
      const FrictionResult fr = friction_.force(in.ball_velocity_mps, f_n, f_n - f_a);
      out.f_f_n = fr.f_f_n;
      out.f_n_n = f_n;
      out.branch = fr.branch;
      load_nm = c_f * fr.f_f_n;  // eq. (2.28): the friction term of d, as a torque
      // The cam's departure from the tangent (2.16) is linearised on: with the cubic (3.3) the
      // spring's load is k_c c_f (x_b(theta_1) - x_ct), Ch. 3's h(x_1) + d; what the tangent
      // misses is a known function of theta_1, fed through G_d like the friction.
      load_nm += model_.d_per_touchpoint_nm_per_m() *
                 model_.ball_off_tangent_m(in.motor_angle_rad / a.reduction_ratio);
    } else {
      // Ball off the clutch: no load at all, where the model (2.16) would say K theta_1 + d.
      load_nm = -(model_.stiffness_nm_per_rad() * in.motor_angle_rad + theta_);
    }

    // eq. (2.22): y' = y - G_u u (and the known load through G_d), phi = G_d 1.
    const double y_prime = in.motor_angle_rad - x_u_(s::kPosition) - x_f_(s::kPosition);
    const double phi = x_phi_(s::kPosition);
    out.x_ct_uncorrected_m = std::fabs(phi) > 0.0
                                 ? model_.touchpoint_from_d(y_prime / phi) + out.f_f_n / kc
                                 : x_ct_hat;
    if (in.adapt && std::fabs(phi) >= p_.min_regressor_rad_per_nm) {
      const double eps = theta_ * phi - y_prime;  // eq. (2.23)
      const double m2 = p_.tau + phi * phi;       // m^2 of (2.24)
      const double updated = theta_ - p_.gamma * phi * eps / m2;
      // eq. (2.24) with a projection: the update is clipped into the bounds rather than frozen
      // once a bound is reached (seed-notes item 5).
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
      resid_var_ += g_var * (r * r - resid_var_);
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
  out.d_nm = theta_;
  out.x_ct_m = model_.touchpoint_from_d(theta_);
  out.sd_m = sd_nm / model_.d_per_touchpoint_nm_per_m();
  out.samples = samples_;
  out.converged = samples_ >= p_.min_samples && out.sd_m < p_.converged_sd_m;
  valid_ = valid_ || out.converged;
  out.valid = valid_;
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
