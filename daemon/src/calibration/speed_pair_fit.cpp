#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fit_text.hpp"
#include "fits.hpp"
#include "least_squares.hpp"
#include "plausibility.hpp"

namespace tcestd::daemon::calibration {

// The speed pair of (4.10)-(4.11) and the wheel speeds' delay, from the reference speed.
// (4.11) with both stiffnesses scaled by lambda reads v = A - B / lambda per tick (A the
// speed at zero force, B its slip correction; exact but for the drag's q v^2, which the
// solve of (4.11) takes at v), so two replays, at the configuration's pair (v1) and at twice
// it (v2), give B = 2 (v2 - v1) and A = 2 v2 - v1. The reference, current where the wheel
// speeds are delta old, is then linear in the unknowns:
//   v_ref = A - B mu + delta a_x,   mu = 1 / lambda.
// The slip correction B grows with v (slip ratio times speed) where the delay's error delta
// a_x does not, so the two are told apart by drives that accelerate at more than one speed.
// A scale alone would absorb the delay (it lowers v in every acceleration, as more slip
// would) and is not fitted.
void fit_speed_pair(const config::Config& c, const CalibrateOptions& opt,
                    const std::vector<Row>& v1, const std::vector<Row>& v2,
                    std::vector<FitResult>& fits) {
  const est::VehicleSpeedParams& sp = c.pipeline.speed;
  const std::string kf = "tires.speed_stiffness_front_n", kr = "tires.speed_stiffness_rear_n",
                    kl = "estimators.vehicle_speed.wheel_speed_lag_s";
  auto use = [&](const Row& a, const Row& b) {
    return a.inputs_ok && a.v_ok && a.v_est_ok && b.v_est_ok && a.v_ref >= opt.min_speed_mps;
  };
  // A (the speed at zero force) and B (its slip correction) of a tick from its two replays.
  struct AB {
    double a, b;
  };
  auto ab = [](const Row& v_1, const Row& v_2) {
    return AB{2.0 * v_2.v_est - v_1.v_est, 2.0 * (v_2.v_est - v_1.v_est)};
  };
  Ls<2> ls;
  Ls<1> at_bound;  // the delay held at its bound 0
  double b_lo = 0.0, b_hi = 0.0;
  for (std::size_t k = 0; k < v1.size(); ++k) {
    const Row &a = v1[k], &b = v2[k];
    if (a.held || !use(a, b)) continue;
    const auto [aa, bb] = ab(a, b);
    ls.add(Eigen::Vector2d(-bb, a.a), a.v_ref - aa);
    at_bound.add(Eigen::Matrix<double, 1, 1>(-bb), a.v_ref - aa);
    b_lo = std::min(b_lo, bb);
    b_hi = std::max(b_hi, bb);
  }
  auto sol = ls.solve();
  // A delay below zero (the wheel speeds ahead of the reference) is no delay: the fit is
  // projected onto its bound, the delay 0 and the scale alone.
  bool bounded = false;
  if (sol && sol->theta(1) < 0.0) {
    if (const auto one = at_bound.solve()) {
      sol->theta = Eigen::Vector2d(one->theta(0), 0.0);
      sol->se = Eigen::Vector2d(one->se(0), 0.0);
      bounded = true;
    }
  }
  auto refuse = [&](const std::string& why) {
    fits.push_back({kf, 0, false, why});
    fits.push_back({kr, 0, false, why});
    fits.push_back({kl, 0, false, why});
  };
  if (ls.n < opt.min_ticks || !sol) {
    refuse(
        fmt::format("the speed pair needs {} ticks above {} m/s with the reference speed; "
                    "the data have {}{}",
                    opt.min_ticks, opt.min_speed_mps, ls.n, sol ? "" : " (singular)"));
    return;
  }
  const double mu = sol->theta(0), se_mu = sol->se(0);
  const double delta = sol->theta(1), se_delta = sol->se(1);
  if (!(mu > 0.0) || !determined(mu, se_mu)) {
    refuse(
        fmt::format("not determined: 1/lambda {:.4g}, {} (slip corrections {:.3f}..{:.3f} "
                    "m/s)",
                    mu, se_text(se_mu), b_lo, b_hi));
    return;
  }
  const double lambda = 1.0 / mu, se_lambda = se_mu / (mu * mu);
  // Held back: the reference speed's error with the fitted values and with the design values.
  double e_fit = 0.0, e_design = 0.0, e_in = 0.0;
  std::size_t n_held = 0;
  for (std::size_t k = 0; k < v1.size(); ++k) {
    const Row &a = v1[k], &b = v2[k];
    if (!use(a, b)) continue;
    const auto [aa, bb] = ab(a, b);
    const double e = aa - bb * mu + delta * a.a - a.v_ref;
    if (!a.held) {
      e_in += e * e;
      continue;
    }
    e_fit += e * e;
    e_design += std::pow(a.v_est + sp.wheel_speed_lag_s * a.a - a.v_ref, 2);
    ++n_held;
  }
  const std::string held =
      n_held ? fmt::format(
                   "; held back: speed error {:.4f} m/s RMS with it, {:.4f} with the "
                   "design values, on {} ticks",
                   std::sqrt(e_fit / double(n_held)), std::sqrt(e_design / double(n_held)), n_held)
             : std::string("; nothing held back");
  const std::string how = fmt::format(
      "(4.11) against the reference speed on {} ticks: lambda {:.4f} ({}) on the pair {} / {} N "
      "with a delay {:.1f} ms ({}), residual {:.4f} m/s RMS{}",
      ls.n, lambda, se_text(se_lambda), fmt_value(sp.stiffness_front_n),
      fmt_value(sp.stiffness_rear_n), delta * 1e3, se_text(se_delta),
      std::sqrt(e_in / double(ls.n)), held);
  if (n_held && e_fit > e_design) {
    refuse("fitted " + how +
           ", refused: the held-back speed error is above the design "
           "values'");
    return;
  }
  fits.push_back({kf, lambda * sp.stiffness_front_n, true, how, se_lambda * sp.stiffness_front_n});
  fits.push_back({kr, lambda * sp.stiffness_rear_n, true, "lambda times the design rear value",
                  se_lambda * sp.stiffness_rear_n});
  fits.push_back({kl, delta, true,
                  bounded ? std::string("the wheel speeds' delay, at its bound 0 (the fit "
                                        "free gives a negative one)")
                          : std::string("the wheel speeds' delay behind the reference speed, "
                                        "fitted with the speed pair"),
                  bounded ? -1.0 : se_delta});
}

}  // namespace tcestd::daemon::calibration
