#include "relaxation_fit.hpp"

#include <fmt/format.h>

#include <algorithm>

#include <cmath>

#include "fit_text.hpp"
#include "fits.hpp"
#include "plausibility.hpp"
#include "tcestd/estimators/torque/transient_slip.hpp"

namespace tcestd::daemon::calibration {

std::vector<Lagged> lagged_regressors(const std::vector<Row>& rows, double radius_m, double Row::*w,
                                      double sigma_m) {
  std::vector<Lagged> out(rows.size());
  bool have = false;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    const bool ok = r.inputs_ok && r.v_est_ok && r.*w > 0.0;
    const Lagged now{ok ? radius_m - r.v_est / (r.*w) : 0.0, r.a * r.a, r.a};
    const bool cont = have && k > 0 && rows[k - 1].log == r.log && r.t_s - rows[k - 1].t_s > 0.0 &&
                      r.t_s - rows[k - 1].t_s <= 0.1;
    if (!ok || !cont || !(sigma_m > 0.0)) {
      out[k] = now;
    } else {
      // (R.2) with |v| kept at least 0.5 m/s, as the estimators run it.
      const double dt = r.t_s - rows[k - 1].t_s;
      const double g = est::relaxation_gain(dt, r.v_est, sigma_m);
      const Lagged& p = out[k - 1];
      out[k] = {p.slip + g * (now.slip - p.slip), p.a2 + g * (now.a2 - p.a2),
                p.a + g * (now.a - p.a)};
    }
    have = ok;
  }
  return out;
}

std::optional<RelaxationChoice> choose_relaxation(
    const std::function<std::optional<std::pair<double, std::size_t>>(double)>& residual,
    double max_m, int n_params) {
  constexpr double kStep = 0.05;
  const int n_grid = static_cast<int>(std::lround(max_m / kStep));
  // Mean squares, not sums: a sum over more ticks is larger for the same fit.
  std::vector<double> ms(n_grid + 1, -1.0);
  std::vector<std::size_t> ns(n_grid + 1, 0);
  int best = -1;
  for (int i = 0; i <= n_grid; ++i) {
    const auto r = residual(i * kStep);
    if (!r) continue;
    ns[i] = r->second;
    ms[i] = r->first * r->first;
    if (best < 0 || ms[i] < ms[best]) best = i;
  }
  if (best < 0 || ms[0] < 0.0) return std::nullopt;
  const std::size_t n = ns[best];
  if (n <= static_cast<std::size_t>(n_params + 1)) return std::nullopt;
  RelaxationChoice c;
  c.n = n;
  c.rms_at_zero = std::sqrt(ms[0]);
  c.sigma_m = best * kStep;
  c.rms = std::sqrt(ms[best]);
  c.at_grid_end = best == n_grid;
  if (best == 0 || best == n_grid || ms[best - 1] < 0.0 || ms[best + 1] < 0.0) return c;
  // The parabola through the minimum and its neighbours: its vertex, and from its curvature
  // the standard error, var(sigma) = 2 s^2 / RSS'' with RSS = n MS over the minimum's n ticks
  // and s^2 = RSS_min / (n - p) (the profile of a least-squares fit is a chi-square in the
  // one non-linear parameter).
  const double lo = ms[best - 1], mid = ms[best], hi = ms[best + 1];
  const double curv = double(n) * (hi - 2.0 * mid + lo) / (kStep * kStep);
  if (!(curv > 0.0)) return c;
  const double shift = -kStep * (hi - lo) / (2.0 * (hi - 2.0 * mid + lo));
  c.sigma_m = best * kStep + std::clamp(shift, -kStep, kStep);
  if (const auto r = residual(c.sigma_m)) c.rms = r->first;
  const double s2 = c.rms * c.rms * double(n) / double(n - n_params - 1);
  c.se_m = std::sqrt(2.0 * s2 / curv);
  return c;
}

bool takes_relaxation(const config::Config& c) {
  return c.pipeline.torque.model != est::TorqueModel::kEkfUi;
}

double accept_relaxation(const config::Config& c, const std::string& key,
                         const std::optional<RelaxationChoice>& ch, double configured_m,
                         std::vector<FitResult>& fits) {
  if (!takes_relaxation(c)) {
    fits.push_back({key, 0, false,
                    fmt::format("held at {} m: the EKF-UI runs the relaxation length as a "
                                "design value, not fitted (docs/torque.md \"The transient tire "
                                "in the EKF-UI\"); the CTM models (4.2) fit it "
                                "(estimators.torque.model)",
                                configured_m)});
    return configured_m;
  }
  if (!ch) {
    fits.push_back({key, 0, false, "the fit is singular at every sigma"});
    return configured_m;
  }
  const std::string profile = fmt::format(
      "front residual {:.1f} N*m RMS at the wheels at sigma 0, {:.1f} at {:.3f} m, {} ticks",
      ch->rms_at_zero, ch->rms, ch->sigma_m, ch->n);
  std::string why;
  if (ch->sigma_m <= 0.0)
    why = "the quasi-static law (sigma 0) leaves the least residual";
  else if (ch->at_grid_end)
    why = fmt::format("the residual still falls at {} m, beyond any tire's relaxation length",
                      kMaxRelaxationM);
  else if (!(ch->se_m > 0.0))
    why = "not determined: the profile has no curvature at its minimum (a neighbour is refused)";
  else if (!determined(ch->sigma_m, ch->se_m))
    why = fmt::format("not determined: {}", se_text(ch->se_m));
  if (!why.empty()) {
    fits.push_back({key, 0, false, why + "; " + profile, ch->se_m});
    return configured_m;
  }
  fits.push_back({key, ch->sigma_m, true,
                  fmt::format("(R.1)-(R.3) profile least squares over replays, {}, standard "
                              "error {:.2g} m",
                              profile, ch->se_m),
                  ch->se_m});
  return ch->sigma_m;
}

config::Config with_relaxation(config::Config c, double sigma_m) {
  c.pipeline.vehicle.relaxation_length_front_m = sigma_m;
  c.pipeline.vehicle.relaxation_length_rear_m = sigma_m;
  est::share_vehicle(c.pipeline);
  return c;
}

bool choose_relaxation_by_replay(const config::Config& c, const CalibrateOptions& opt, Drives& d,
                                 const config::Config& cc, CalibrateReport& out) {
  if (!takes_relaxation(c)) {
    accept_relaxation(c, "tires.relaxation_length_front_m", std::nullopt,
                      c.pipeline.vehicle.relaxation_length_front_m, out.fits);
    accept_relaxation(c, "tires.relaxation_length_rear_m", std::nullopt,
                      c.pipeline.vehicle.relaxation_length_rear_m, out.fits);
    return true;
  }
  bool ticks_ok = true;
  // The front fit on the replay at sigma, on `ticks` when given (else on its own selection).
  auto front_at = [&](double sigma, const std::vector<char>* ticks, FrontResidual& front) {
    std::vector<Row> rows;
    if (!d.replay(with_relaxation(cc, sigma), rows)) {
      ticks_ok = false;
      return;
    }
    CalibrateReport trial = out;
    double a_ref = 0.0;
    fit_four_wheel(with_relaxation(c, sigma), opt, rows, trial, a_ref, &front, ticks);
  };
  // One tick set and one model at every sigma: the ticks the fit selects at sigma 0, and the
  // front model it accepts there; a trial that cannot run on every one of those ticks is left
  // out of the profile.
  FrontResidual zero;
  front_at(0.0, nullptr, zero);
  if (!ticks_ok) return false;
  const bool full = zero.full;
  auto model_ms = [&](const FrontResidual& f) { return full ? f.ms_full : f.ms_offset; };
  auto residual = [&](double sigma) -> std::optional<std::pair<double, std::size_t>> {
    if (!(zero.rms_nm > 0.0)) return std::nullopt;
    FrontResidual front;
    if (sigma == 0.0)
      front = zero;
    else
      front_at(sigma, &zero.ticks, front);
    if (front.n != zero.n || !(model_ms(front) >= 0.0)) return std::nullopt;
    return std::make_pair(std::sqrt(model_ms(front)), front.n);
  };
  const auto choice = choose_relaxation(residual, kMaxRelaxationM, full ? 4 : 2);
  if (!ticks_ok) return false;
  const double sigma = accept_relaxation(c, "tires.relaxation_length_front_m", choice,
                                         c.pipeline.vehicle.relaxation_length_front_m, out.fits);
  // The rear takes the front's sigma: one tire type, and (R.3) couples the axles' sigmas.
  FitResult rear = out.fits.back();
  rear.key = "tires.relaxation_length_rear_m";
  if (rear.fitted) {
    rear.value = sigma;
    rear.note = "the front's sigma (one profile for both axles)";
  }
  out.fits.push_back(rear);
  return true;
}

}  // namespace tcestd::daemon::calibration
