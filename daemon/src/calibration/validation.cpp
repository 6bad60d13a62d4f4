#include "validation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plausibility.hpp"
#include "relaxation_fit.hpp"

namespace tcestd::daemon::calibration {
namespace {

// The ticks the T_f scores take: held back or fitted, in the (4.30) window with T_f and the
// reference valid, outside a gear change's window.
bool scored_tick(const Row& r, bool held, bool shifting) {
  return r.held == held && r.scored && r.t_ok && r.t_f_ok && !shifting;
}

// The published T_f against the torque reference over the (4.30) window: every scored tick
// for the RMS error, those with |T_ref| >= 20 N m for the relative one (a near-zero
// denominator), as tools/compare-truth scores it.
TorqueScore score(const std::vector<Row>& rows, const std::vector<char>& shifting, bool held) {
  TorqueScore s;
  double e2 = 0.0, rel2 = 0.0;
  std::size_t n_rel = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    if (!scored_tick(r, held, shifting[k])) continue;
    const double e = r.t_f - r.t_ref;
    e2 += e * e;
    ++s.ticks;
    if (std::fabs(r.t_ref) >= 20.0) {
      rel2 += (e / r.t_ref) * (e / r.t_ref);
      ++n_rel;
    }
  }
  if (s.ticks) s.rms_nm = std::sqrt(e2 / double(s.ticks));
  if (n_rel) s.rmse_pct = 100.0 * std::sqrt(rel2 / double(n_rel));
  return s;
}

// The 95th percentile of a_x over the ticks score() scores (held back or fitted): how far the
// held-back ticks reach beyond the accelerations the fits saw ((4.19) is a quadratic in a_x,
// extrapolated there).
double scored_accel_p95(const std::vector<Row>& rows, const std::vector<char>& shifting,
                        bool held) {
  std::vector<double> a;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (scored_tick(rows[k], held, shifting[k])) a.push_back(rows[k].a);
  if (a.empty()) return 0.0;
  std::sort(a.begin(), a.end());
  return a[a.size() * 95 / 100];
}

std::string score_text(const TorqueScore& s) {
  return fmt::format("{:.1f} N*m RMS, {:.2f} % (4.30) on {} ticks", s.rms_nm, s.rmse_pct, s.ticks);
}

// Which ticks were held back: the validation drive, or the end of the last calibration log.
std::string held_back_ticks(const CalibrateOptions& opt, const Drives& d) {
  const std::vector<Row>& rows = d.rows;
  const std::size_t split = d.split;
  double t0 = 0.0;  // the start of the log the held-back ticks are in
  for (const Row& r : rows)
    if (split < rows.size() && r.log == rows[split].log) {
      t0 = r.t_s;
      break;
    }
  return d.validate_log ? "the drive " + opt.validation_log
                        : fmt::format(
                              "the last {:.0f} % of the ticks (t >= {:.1f} s of "
                              "{})",
                              100.0 * opt.hold_back,
                              split < rows.size() ? rows[split].t_s - t0 : 0.0, opt.logs.back());
}

// The torque calibration goes, the relaxation length (R.1) with it; the radii (from the
// reference speed) and the measurement noise stay.
void refuse_torque_fits(std::vector<FitResult>& fits, const std::string& why) {
  for (FitResult& f : fits) {
    if (!f.fitted) continue;
    const bool torque = f.key.rfind("tires.longitudinal_stiffness", 0) == 0 ||
                        f.key.rfind("tires.relaxation_length", 0) == 0 ||
                        f.key.rfind("estimators.radius_compensation", 0) == 0 ||
                        f.key == "vehicle.engine_torque_scale" ||
                        (f.key.rfind("estimators.ekf_ui.", 0) == 0 &&
                         f.key.rfind("estimators.ekf_ui.meas_sd", 0) != 0);
    if (!torque) continue;
    withdraw(f, why, ", refused by the held-back validation: ");
  }
}

}  // namespace

std::vector<char> gear_change_window(const std::vector<Row>& rows) {
  constexpr std::int64_t kBeforeNs = 100'000'000, kAfterNs = 500'000'000;
  std::vector<std::int64_t> changes;  // per row's log in turn, the ticks of a change
  std::vector<char> out(rows.size(), 0);
  std::size_t k0 = 0;  // the first row of the current log
  while (k0 < rows.size()) {
    std::size_t k1 = k0;
    while (k1 < rows.size() && rows[k1].log == rows[k0].log) ++k1;
    changes.clear();
    const Row* last = nullptr;
    for (std::size_t k = k0; k < k1; ++k) {
      if (!rows[k].gear_ok) continue;
      if (last && rows[k].gear != last->gear) changes.push_back(rows[k].t_ns);
      last = &rows[k];
    }
    std::size_t i = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      const std::int64_t t = rows[k].t_ns;
      while (i < changes.size() && changes[i] + kAfterNs < t) ++i;
      out[k] = i < changes.size() && changes[i] - kBeforeNs <= t;
    }
    k0 = k1;
  }
  return out;
}

SpeedScore held_back_speed(const std::vector<Row>& rows, double wheel_speed_lag_s,
                           double min_speed_mps) {
  SpeedScore s;
  double e2 = 0.0;
  for (const Row& r : rows) {
    if (!r.held || !r.inputs_ok || !r.v_ok || !r.v_est_ok || r.v_ref < min_speed_mps) continue;
    const double e = r.v_est + wheel_speed_lag_s * r.a - r.v_ref;
    e2 += e * e;
    ++s.ticks;
  }
  if (s.ticks) s.rms_mps = std::sqrt(e2 / double(s.ticks));
  return s;
}

std::string relaxation_speed_refusal(const SpeedScore& at_sigma, const SpeedScore& at_zero,
                                     double sigma_m) {
  if (!(at_sigma.rms_mps > (1.0 + kMaxSpeedWorsening) * at_zero.rms_mps)) return {};
  return fmt::format(
      "held-back speed error {:.4f} m/s RMS at sigma {:.3f} m is more than {:.0f} % above "
      "sigma 0's {:.4f} m/s",
      at_sigma.rms_mps, sigma_m, 100.0 * kMaxSpeedWorsening, at_zero.rms_mps);
}

bool validate_relaxation_speed(const config::Config& cc, const CalibrateOptions& opt, Drives& d,
                               CalibrateReport& out) {
  const auto front = std::find_if(out.fits.begin(), out.fits.end(), [](const FitResult& f) {
    return f.fitted && f.key == "tires.relaxation_length_front_m";
  });
  if (front == out.fits.end()) return true;
  std::string& note = out.validation.speed;
  if (!d.hold && !d.validate_log) {
    note = "not checked against the speed: no ticks held back (--hold-back 0)";
    return true;
  }
  const double sigma = front->value;
  std::vector<Row> at_sigma, at_zero;
  if (!d.replay(with_relaxation(cc, sigma), at_sigma) ||
      !d.replay(with_relaxation(cc, 0.0), at_zero))
    return false;
  const double lag = cc.pipeline.speed.wheel_speed_lag_s;
  const SpeedScore s = held_back_speed(at_sigma, lag, opt.min_speed_mps);
  const SpeedScore z = held_back_speed(at_zero, lag, opt.min_speed_mps);
  if (s.ticks < opt.min_ticks) {
    note = fmt::format("not checked against the speed: {} held-back ticks, {} needed", s.ticks,
                       opt.min_ticks);
    return true;
  }
  note = fmt::format(
      "speed (4.11) against {} on {} held-back ticks: {:.4f} m/s RMS at sigma {:.3f} m, "
      "{:.4f} m/s at sigma 0",
      opt.speed_ref, s.ticks, s.rms_mps, sigma, z.rms_mps);
  const std::string why = relaxation_speed_refusal(s, z, sigma);
  if (why.empty()) return true;
  note += "; sigma refused";
  for (FitResult& f : out.fits)
    if (f.fitted && f.key.rfind("tires.relaxation_length", 0) == 0)
      withdraw(f, why, ", refused by the held-back speed: ");
  return true;
}

bool validate_held_back(const config::Config& cc, const CalibrateOptions& opt, Drives& d,
                        CalibrateReport& out) {
  Validation& v = out.validation;
  if (!d.hold && !d.validate_log) {
    v.note = "none (--hold-back 0)";
    return true;
  }
  std::vector<Row> chain;
  if (!d.replay(cc, chain)) return false;
  v.what = held_back_ticks(opt, d);
  // The replays share their ticks and inputs (d.replay checks the ticks), so one gear-change
  // window serves both.
  const std::vector<char> shifting = gear_change_window(chain);
  v.fitted = score(chain, shifting, false);
  v.held_back = score(chain, shifting, true);
  v.held_back_design = score(d.rows, shifting, true);
  if (v.held_back.ticks < opt.min_ticks || v.fitted.ticks < opt.min_ticks) {
    v.note = fmt::format("not possible: {} scored ticks held back, {} fitted, {} needed",
                         v.held_back.ticks, v.fitted.ticks, opt.min_ticks);
    return true;
  }
  v.done = true;
  const bool far = v.held_back.rms_nm > opt.max_held_back_ratio * v.fitted.rms_nm;
  const bool worse = v.held_back.rms_nm > v.held_back_design.rms_nm;
  v.refused = far || worse;
  v.note = fmt::format(
      "T_f held back on {}: {} with the fitted values, {} with the "
      "design values; on the fitted ticks {}",
      v.what, score_text(v.held_back), score_text(v.held_back_design), score_text(v.fitted));
  v.note += fmt::format(
      "; a_x 95th percentile of the scored ticks {:.2f} m/s^2 held "
      "back, {:.2f} m/s^2 fitted",
      scored_accel_p95(chain, shifting, true), scored_accel_p95(chain, shifting, false));
  if (!v.refused) return true;
  // Worse than the design values is the reason named first: it says the calibration would do
  // harm, where far above the fitted ticks says only that it does not carry.
  const std::string why = worse ? fmt::format(
                                      "held-back T_f error {:.1f} N*m RMS with the fitted values "
                                      "is above the design values' {:.1f} N*m",
                                      v.held_back.rms_nm, v.held_back_design.rms_nm)
                                : fmt::format(
                                      "held-back T_f error {:.1f} N*m RMS is more than {} times "
                                      "the fitted ticks' {:.1f} N*m",
                                      v.held_back.rms_nm, opt.max_held_back_ratio, v.fitted.rms_nm);
  v.note += "; refused: " + why;
  refuse_torque_fits(out.fits, why);
  return true;
}

}  // namespace tcestd::daemon::calibration
