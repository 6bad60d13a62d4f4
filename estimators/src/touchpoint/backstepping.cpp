#include "tcestd/estimators/touchpoint/backstepping.hpp"

#include "scheme_estimate.hpp"
#include "tcestd/estimators/touchpoint/clutch_spring.hpp"

#include <algorithm>
#include <cmath>

namespace tcestd::est {

DeadbeatBackstepping::DeadbeatBackstepping(const Params& p)
    : p_(p),
      model_(p.actuator),
      friction_(p.friction),
      clock_(p.period_s),
      control_clock_(p.period_s) {
  const ActuatorParams& a = p.actuator;
  beta_ = a.torque_constant_nm_per_a / (a.motor_inertia_kgm2 * a.motor_inductance_h);
  f2_ = -1.0 / a.motor_inertia_kgm2;
  d_min_ = model_.d_from_touchpoint(p.touchpoint_max_m);
  d_max_ = model_.d_from_touchpoint(p.touchpoint_min_m);
  prior_sd_nm_ = (d_max_ - d_min_) / std::sqrt(12.0);
  current_pole_ = std::exp(-a.motor_resistance_ohm * p.period_s / a.motor_inductance_h);
  ref_alpha_ =
      p.reference_filter_tau_s > 0.0 ? 1.0 - std::exp(-p.period_s / p.reference_filter_tau_s) : 1.0;
  reset();
}

void DeadbeatBackstepping::reset() {
  const double x0 = std::isfinite(p_.initial_touchpoint_m) ? p_.initial_touchpoint_m
                                                           : p_.actuator.nominal_touchpoint_m;
  // d of (3.1) without the cam's affine part, which h(x_1) carries (3.2).
  theta_ = std::clamp(model_.d_from_touchpoint(x0), d_min_, d_max_);
  p_cov_ = p_.initial_covariance;
  samples_ = 0;
  prior_gain_ = 1.0;
  last_a_ = 0.0;
  coef_sum_.fill(0.0);
  coef_.fill(0.0);
  resid_cov_.fill(0.0);
  resid_hist_.fill(0.0);
  resid_n_ = 0;
  valid_ = false;
  hist_ = 0;
  current_a_ = 0.0;
  clock_.reset();
  have_z3_ = false;
  ref_init_ = false;
  control_clock_.reset();
}

DeadbeatBackstepping::LearnedState DeadbeatBackstepping::learned_state() const {
  static_assert(kLags + 1 == 5, "LearnedState holds lags 0..4");
  LearnedState s;
  s.theta_nm = theta_;
  s.p_cov = p_cov_;
  s.prior_gain = prior_gain_;
  s.last_a = last_a_;
  s.coef_sum = coef_sum_;
  s.resid_cov = resid_cov_;
  s.samples = samples_;
  s.valid = valid_;
  return s;
}

bool DeadbeatBackstepping::set_learned_state(const LearnedState& s) {
  bool ok = std::isfinite(s.theta_nm) && std::isfinite(s.p_cov) && s.p_cov > 0.0 &&
            std::isfinite(s.prior_gain) && s.prior_gain >= 0.0 && s.prior_gain <= 1.0 &&
            std::isfinite(s.last_a) && s.last_a >= 0.0 && s.last_a <= 1.0;
  for (std::size_t l = 0; l < s.coef_sum.size(); ++l)
    ok = ok && std::isfinite(s.coef_sum[l]) && std::isfinite(s.resid_cov[l]);
  ok = ok && s.coef_sum[0] >= 0.0 && s.resid_cov[0] >= 0.0;
  if (!ok) return false;
  reset();  // the short histories restart
  theta_ = std::clamp(s.theta_nm, d_min_, d_max_);
  p_cov_ = std::min(s.p_cov, p_.initial_covariance);
  prior_gain_ = s.prior_gain;
  last_a_ = s.last_a;
  coef_sum_ = s.coef_sum;
  resid_cov_ = s.resid_cov;
  samples_ = s.samples;
  valid_ = s.valid;
  return true;
}

double DeadbeatBackstepping::h(double x1) const {
  // eq. (3.2) with g of (3.3) at p = x_1 / i_r. The affine cam intercept k_br b_cam is part of
  // d in (2.16); it is taken out of h here so that theta-hat is the d of (2.16) exactly.
  // With a nonlinear cam d is the tangent's (2.16) at the operating angle: h + d is
  // k_c c_f (x_b(x_1) - x_ct) when d = k_c c_f (intercept - x_ct).
  const ActuatorParams& a = p_.actuator;
  const double p = x1 / a.reduction_ratio;
  return model_.d_per_touchpoint_nm_per_m() * (a.ball_ramp_gain * model_.cam_stroke_m(p) +
                                               a.ball_ramp_offset_m - model_.tangent_intercept_m());
}

double DeadbeatBackstepping::g2(double x1, double x2, double friction_nm) const {
  const ActuatorParams& a = p_.actuator;
  return (-a.motor_damping_nms * x2 - h(x1) - friction_nm) / a.motor_inertia_kgm2;  // (3.4)
}

double DeadbeatBackstepping::g3(double x2, double x3) const {
  const ActuatorParams& a = p_.actuator;
  return -a.back_emf_v_s_per_rad * a.torque_constant_nm_per_a /
             (a.motor_inertia_kgm2 * a.motor_inductance_h) * x2 -
         a.motor_resistance_ohm / a.motor_inductance_h * x3;  // (3.4)
}

double DeadbeatBackstepping::known_load_nm(double x1, double x2, double x3, Output* out) const {
  // The text's Chapter 3 has no friction; the ball-ramp friction of 2.5 enters g_2 as a known
  // load torque c_f F_f (2.28), with F_N and F_e as in the adaptive estimator.
  const ActuatorParams& a = p_.actuator;
  const double c_f = model_.torque_per_force_m();
  const double x_b = model_.ball_m(x1 / a.reduction_ratio);
  const double x_ct = model_.touchpoint_from_d(theta_);
  if (x_b <= x_ct) return 0.0;
  // The knee's departure from (2.11) at the current estimate is a known load, as in the
  // adaptive scheme (clutch_spring.hpp, docs/touchpoint.md "The physical touchpoint").
  const double knee_m = clutch_knee_departure_m(a, x_b - x_ct);
  const double knee_nm = model_.d_per_touchpoint_nm_per_m() * knee_m;
  const double f_n = a.clutch_stiffness_n_per_m * (x_b - x_ct + knee_m);
  // The lever beyond c_f on the whole force at the ball, as in the adaptive scheme
  // (docs/touchpoint.md "The lever follows the cam").
  const double lever = model_.cam_lever_factor(x1 / a.reduction_ratio);
  double known = knee_nm, f_f = 0.0;
  if (p_.friction.model != BallRampFrictionModel::kNone) {
    const double f_a = (a.motor_inertia_kgm2 * x3 - a.motor_damping_nms * x2) / (lever * c_f);
    const BallRampFrictionResult fr = friction_.force(
        x2 * model_.ball_per_motor_rad_at_m(x1 / a.reduction_ratio), f_n, f_n - f_a);
    if (out) {
      out->f_f_n = fr.f_f_n;
      out->branch = fr.branch;
    }
    f_f = fr.f_f_n;
    known = c_f * f_f + knee_nm;
  }
  return lever != 1.0 ? known + (lever - 1.0) * c_f * (f_n + f_f) : known;
}

void DeadbeatBackstepping::update(double eps, double phi, Output* out) {
  // eqs. (3.13)-(3.14); the forgetting factor lambda (1 in the text) keeps P from vanishing,
  // so the estimate keeps following slow wear (docs/touchpoint.md).
  const double den = p_.kappa + phi * p_cov_ * phi;
  const double gain = p_cov_ * phi / den;
  const double updated = theta_ + gain * eps;
  theta_ = std::clamp(updated, d_min_, d_max_);
  p_cov_ =
      std::min((p_cov_ - p_cov_ * phi * phi * p_cov_ / den) / p_.forgetting, p_.initial_covariance);
  ++samples_;

  // Health. With epsilon = -theta~ phi + v (3.12), (3.13) is theta~ <- a theta~ + K v with
  // a = 1 - K phi = kappa/den and K = gain (the projection aside), whatever P did (forgetting,
  // the clip at P(0)). So theta~(k) = (prod a) theta~(0) + sum_i c_i v_i: the newest sample gets
  // c = K, the older ones are multiplied by a. Var(sum c_i v_i) = sum_l gamma_v(l) S_l (l in
  // -kLags..kLags) with S_l = sum_i c_i c_{i+l}, kept exactly: S_l <- a^2 S_l + K a c_{l-1}.
  // For lambda < 1 and a constant phi this is S_l = lambda^l S_0 with
  // S_0 = ((1-lambda)/phi)^2/(1-lambda^2), i.e. sigma^2 P/kappa (1-lambda)/(1+lambda) for white v,
  // not the sigma^2 P/kappa of the unweighted LS (that overstated the SD by sqrt((1+l)/l) = 1.41).
  const double a = p_.kappa / den;
  prior_gain_ = prior_gain_ > 1e-100 ? prior_gain_ * a : 0.0;  // no denormals on long runs
  last_a_ = a;
  for (int l = kLags; l >= 1; --l) coef_sum_[l] = a * a * coef_sum_[l] + gain * a * coef_[l - 1];
  coef_sum_[0] = a * a * coef_sum_[0] + gain * gain;
  for (int l = kLags - 1; l >= 1; --l) coef_[l] = a * coef_[l - 1];
  coef_[0] = gain;

  // The autocovariances of epsilon at lags 0..kLags, exponentially weighted with the same
  // memory as the estimate (gain max(1/n, 1 - lambda)).
  const double g = std::max(1.0 / samples_, 1.0 - p_.forgetting);
  resid_cov_[0] += g * (eps * eps - resid_cov_[0]);
  for (int l = 1; l <= kLags; ++l) {
    const double prod = l <= static_cast<int>(resid_n_) ? eps * resid_hist_[l - 1] : 0.0;
    resid_cov_[l] += g * (prod - resid_cov_[l]);
  }
  for (int l = kLags - 1; l >= 1; --l) resid_hist_[l] = resid_hist_[l - 1];
  resid_hist_[0] = eps;
  resid_n_ = std::min<std::uint32_t>(resid_n_ + 1, kLags);
  if (out) {
    out->adapted = true;
    out->at_bound = updated != theta_;
    out->epsilon_rad = eps;
  }
}

void DeadbeatBackstepping::break_lags() {
  // A sample without an update (outside the trigger, rejected input): the residuals on either
  // side are further apart than their lag index says, and beyond kLags samples uncorrelated.
  // Neither the autocovariance products nor the cross sums S_l pair across the gap.
  resid_n_ = 0;
  coef_.fill(0.0);
}

double DeadbeatBackstepping::noise_variance_nm2() const {
  // Var(theta-hat) from noise: sum_{|l| <= kLags} gamma(l) S_l, the long-run variance of the
  // residual under the estimate's own weights. The cam noise enters epsilon as a second
  // difference and, through the current observer, a first difference: these sum to nearly zero
  // under the slowly varying weights, so the lag-0 variance alone (the old gamma(0) P/kappa)
  // overstated the SD by an order of magnitude when the cam noise dominates. The estimated
  // sum is noisy (about 100 residuals in the memory of lambda = 0.99 against a long-run
  // variance ~1/130 of gamma(0) for cam noise) and can come out negative. It is floored at
  // (1 - a) gamma(0) S_0, the weighted long-run variance of a once-differenced white noise
  // (gamma(0) = 2c^2, gamma(1) = -c^2: (1 - lambda) gamma(0) in steady state, a = lambda): the
  // model's cam noise lies just below it (0.78 (1 - lambda) gamma(0), docs/touchpoint.md).
  double v = resid_cov_[0] * coef_sum_[0];
  for (int l = 1; l <= kLags; ++l) v += 2.0 * resid_cov_[l] * coef_sum_[l];
  return std::max(v, (1.0 - last_a_) * resid_cov_[0] * coef_sum_[0]);
}

BacksteppingOutput DeadbeatBackstepping::step(const Input& in) {
  Output out;
  const ActuatorParams& a = p_.actuator;
  const double t = p_.period_s;
  const bool finite = std::isfinite(in.motor_voltage_v) && std::isfinite(in.motor_angle_rad) &&
                      std::isfinite(in.ball_m);
  if (!finite || !in.valid) {
    hist_ = 0;
    break_lags();
    clock_.reset();
    out.health |= backstepping_health::kRejectedInput;
  } else {
    // (3.5)-(3.6) hold for samples one period apart: after a gap the history restarts from
    // this sample, as after a rejected one.
    const bool gap = clock_.step(in.time_ns) == TickSpacing::kGap;
    if (gap) out.health |= backstepping_health::kTickGap;
    if (gap) hist_ = 0;
    // Shift the history: index 0 is now.
    for (int i = 2; i > 0; --i) {
      x1_[i] = x1_[i - 1];
      x3_[i] = x3_[i - 1];
      xb_[i] = xb_[i - 1];
      adapt_[i] = adapt_[i - 1];
    }
    x1_[0] = in.motor_angle_rad;
    xb_[0] = in.ball_m;
    adapt_[0] = in.adapt;
    hist_ = std::min(hist_ + 1, 3);
    const double x2_now = hist_ >= 2 ? (x1_[0] - x1_[1]) / t : 0.0;
    x3_[0] = a.torque_constant_nm_per_a / a.motor_inertia_kgm2 * current_a_;
    if (hist_ == 3 && adapt_[2] && adapt_[0]) {
      // eqs. (3.10)-(3.12) at instant k-2, where the Euler model (3.6) gives
      // x_2(k-2) = (x_1(k-1) - x_1(k-2))/T and z_2(k-1) = x_1(k):
      // epsilon = z_2(k-1) - z_3(k-2) = -theta~ T^2 f_2.
      const double x2 = (x1_[1] - x1_[2]) / t;
      const double fric = known_load_nm(x1_[2], x2, x3_[2], &out);
      const double z2_next = x1_[0];
      const double z3 =
          x1_[2] + 2.0 * t * x2 + t * t * (x3_[2] + g2(x1_[2], x2, fric) + theta_ * f2_);  // (3.11)
      const double phi = t * t * f2_;                                                      // (3.12)
      update(z2_next - z3, phi, &out);
    } else {
      break_lags();
    }
    // Current observer, eq. (2.1) exact for u and speed held over the period.
    current_a_ = current_pole_ * current_a_ +
                 (1.0 - current_pole_) * (in.motor_voltage_v - a.back_emf_v_s_per_rad * x2_now) /
                     a.motor_resistance_ohm;
  }
  // SD of theta-hat: the noise part (update, noise_variance_nm2) and what is left of the
  // initial error, taken as the prior SD (bound range / sqrt 12) times prod a (3.13).
  const double prior = prior_sd_nm_ * prior_gain_;
  const double sd_nm = std::sqrt(noise_variance_nm2() + prior * prior);
  detail::publish_estimate(out, model_, p_, theta_, sd_nm, samples_, valid_);
  return out;
}

BacksteppingControlOutput DeadbeatBackstepping::control(const BacksteppingControlInput& in) {
  BacksteppingControlOutput out;
  const ActuatorParams& a = p_.actuator;
  const double t = p_.period_s;
  if (!in.valid || !std::isfinite(in.x1_rad) || !std::isfinite(in.x2_radps) ||
      !std::isfinite(in.x3) || !std::isfinite(in.reference_rad)) {
    // A clear refusal: no command from stale inputs, and the regression restarts. Only the
    // law's own regression: with adapt false the estimate is step()'s, and its SD history is
    // not the law's to break.
    have_z3_ = false;
    if (in.adapt) break_lags();
    control_clock_.reset();
    out.refused = true;
    out.d_nm = theta_;
    return out;
  }
  // epsilon of (3.12) pairs z_2(k) with z_3(k-1) one period before, and the reference filter
  // is discretized for the period: after a gap neither carries over.
  out.gap = control_clock_.step(in.time_ns) == TickSpacing::kGap;
  if (out.gap) {
    have_z3_ = false;
    ref_init_ = false;
  }
  const double x1 = in.x1_rad, x2 = in.x2_radps, x3 = in.x3;
  const double fric = known_load_nm(x1, x2, x3, nullptr);
  const double z2 = x1 + t * x2;  // (3.8)
  // Step 1, estimation: epsilon(k-1) = z_2(k) - z_3(k-1), eq. (3.12); update (3.13)-(3.14).
  if (have_z3_ && in.adapt)
    update(z2 - z3_prev_, t * t * f2_, nullptr);
  else if (in.adapt)
    break_lags();
  // The load torque h(x_1) + theta-hat of (3.2) is the spring's k_c c_f (x_b - x_ct), which
  // (2.11) makes zero while the ball is short of the touchpoint; (3.2) writes it linear, and a
  // law with the linear form would push against a spring that is not there (a 170 um offset
  // below the touchpoint on the simulated actuator). So the law takes (2.11)'s piecewise form;
  // beyond the touchpoint it is (3.11)-(3.16) exactly: acc = g_2 + theta-hat f_2 (3.4).
  const auto load = [&](double x) { return std::max(h(x) + theta_, 0.0); };
  const double acc = (-a.motor_damping_nms * x2 - fric - load(x1)) / a.motor_inertia_kgm2;
  const double z3 = z2 + t * t * x3 + t * x2 + t * t * acc;  // (3.11)

  double r3 = in.reference_rad;
  if (!in.reference_is_preview) {
    // 3.4.1: a reference arriving slower than the loop is low-pass filtered; without preview
    // the loop tracks it three steps late.
    if (!ref_init_) ref_f_ = r3;
    ref_init_ = true;
    ref_f_ += ref_alpha_ * (r3 - ref_f_);
    r3 = ref_f_;
  }
  // Step 2, control: u from (3.15) so that z_3(k+1) = r(k+3) - theta~(2 - bT/J)T^2 f_2 (3.17)
  // (docs/equations.md "Slips in the text"). theta-hat(k+1) of (3.15) is not known at k (it needs
  // x(k+1)); the law uses theta-hat(k), which leaves (theta-hat(k+1) - theta-hat(k)) T^2 f_2 in
  // z_3(k+1): zero once the estimate has converged.
  const double bj = a.motor_damping_nms / a.motor_inertia_kgm2;
  const double x2_next = t * x3 + x2 + t * acc;
  const double x1_next = x1 + t * x2;
  // -T^2 (h(x_1(k+1)) + theta-hat) / J_m = -T^2 h / J_m + theta-hat T^2 f_2 of (3.15).
  const double rest = t * t * x3 + t * t * t * g3(x2, x3) + z3 + (t - bj * t * t) * x2_next -
                      t * t * load(x1_next) / a.motor_inertia_kgm2;
  const double u = (r3 - rest) / (t * t * t * beta_);
  out.u_unsaturated_v = u;
  const double limit = std::isfinite(p_.command_limit_v)
                           ? std::min(p_.command_limit_v, a.supply_voltage_v)
                           : a.supply_voltage_v;
  out.u_v = std::clamp(u, -limit, limit);
  out.saturated = out.u_v != u;
  out.d_nm = theta_;
  out.z3 = z3;
  z3_prev_ = z3;
  have_z3_ = true;
  return out;
}

Eigen::Matrix3d deadbeat_closed_loop() {
  Eigen::Matrix3d m;
  m << 0, 1, 0, 0, 0, 1, 0, 0, 0;  // A_z of (3.19)
  return m;
}

Eigen::Matrix3d canonical_closed_loop(double p) {
  Eigen::Matrix3d m;
  // (3.32): characteristic polynomial (z - p)^3 = z^3 + m_3 z^2 + m_2 z + m_1.
  const double m1 = -p * p * p, m2 = 3.0 * p * p, m3 = -3.0 * p;
  m << 0, 1, 0, 0, 0, 1, -m1, -m2, -m3;
  return m;
}

}  // namespace tcestd::est
