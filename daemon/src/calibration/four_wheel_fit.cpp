#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fit_text.hpp"
#include "fits.hpp"
#include "least_squares.hpp"
#include "plausibility.hpp"
#include "relaxation_fit.hpp"

namespace tcestd::daemon::calibration {
namespace {

// White-noise standard deviation of a sampled signal from its second differences over
// consecutive ticks of one log: var(x[k+1] - 2 x[k] + x[k-1]) = 6 sigma^2 for white noise on
// a signal smooth at the tick scale.
template <class Get, class Use>
std::pair<double, std::size_t> noise_sd(const std::vector<Row>& rows, Get get, Use use) {
  double s2 = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 1; k + 1 < rows.size(); ++k) {
    const Row &p = rows[k - 1], &r = rows[k], &q = rows[k + 1];
    if (p.log != r.log || q.log != r.log || !use(p) || !use(r) || !use(q)) continue;
    const double d2 = get(q) - 2.0 * get(r) + get(p);
    s2 += d2 * d2;
    ++n;
  }
  return {n ? std::sqrt(s2 / (6.0 * double(n))) : 0.0, n};
}

// Zero-phase moving average over +-half ticks of one log (offline, so no lag), applied alike
// to every signal of a fit. The slip term r - v/w is a small difference of two measured
// speeds, and noise in a regressor biases a least-squares slope towards zero (errors in
// variables). Averaging both sides alike keeps any lag between them: a lag of the replay's
// signals stays in the fit as it stays in the published T_f.
std::vector<Row> smoothed(const std::vector<Row>& rows, std::size_t half) {
  std::vector<Row> out = rows;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& c = rows[k];
    if (k < half || k + half >= rows.size() || rows[k - half].log != c.log ||
        rows[k + half].log != c.log) {
      out[k].inputs_ok = false;
      continue;
    }
    Row sum{};
    bool ok = true;
    for (std::size_t i = k - half; i <= k + half; ++i) {
      const Row& r = rows[i];
      ok = ok && r.inputs_ok && r.v_ok && r.t_ok && r.t_to_ok && r.v_est_ok;
      sum.w_f += r.w_f;
      sum.w_r += r.w_r;
      sum.a += r.a;
      sum.v_ref += r.v_ref;
      sum.t_ref += r.t_ref;
      sum.t_to += r.t_to;
      sum.v_est += r.v_est;
      sum.wd_f += r.wd_f;
      sum.wd_r += r.wd_r;
    }
    const double n = double(2 * half + 1);
    Row& o = out[k];
    o.inputs_ok = o.inputs_ok && ok;
    o.w_f = sum.w_f / n;
    o.w_r = sum.w_r / n;
    o.a = sum.a / n;
    o.v_ref = sum.v_ref / n;
    o.t_ref = sum.t_ref / n;
    o.t_to = sum.t_to / n;
    o.v_est = sum.v_est / n;
    o.wd_f = sum.wd_f / n;
    o.wd_r = sum.wd_r / n;
  }
  return out;
}

// Accept a fitted stiffness: determined and plausible; else the reason.
std::string stiffness_refusal(const config::Config& c, const std::string& key, double v,
                              double se) {
  if (!determined(v, se))
    return fmt::format("not determined: estimate {:.4g} N, {}", v, se_text(se));
  return implausible(c, key, v, se);
}

// (4.19)'s coefficients of a fit [..., C, C n1, C n2, C n3] (C at `ci`) against the radius
// change they make (compensation_why); empty when plausible.
template <class Solution>
std::string compensation_refusal(const config::Config& c, char axle, const Solution& s, int ci,
                                 double a_ref) {
  const double n[3] = {s.theta(ci + 1) / s.theta(ci), s.theta(ci + 2) / s.theta(ci),
                       s.theta(ci + 3) / s.theta(ci)};
  return compensation_why(c, axle, n, a_ref);
}

// A stiffness with a radius offset, [C, C n3], fitted with the axle's inertia held: C and the
// offset n3 written when C is accepted (its wheel-torque residual RMS in `resid_nm`, `note`
// of the solution its note); else nothing written and the reason returned.
template <class Note>
std::string accept_offset_fit(const config::Config& c, const std::string& ckey, char axle,
                              const std::optional<Ls<2>::Solution>& s2, Note note, double& resid_nm,
                              std::vector<FitResult>& fits) {
  const std::string why2 =
      s2 ? stiffness_refusal(c, ckey, s2->theta(0), s2->se(0)) : std::string("singular");
  if (!why2.empty()) return why2;
  resid_nm = s2->rms;
  fits.push_back({ckey, s2->theta(0), true, note(*s2), s2->se(0)});
  fits.push_back({std::string("estimators.radius_compensation.n_") + axle + "3_m",
                  s2->theta(1) / s2->theta(0), true,
                  std::string("radius offset while accelerating, jointly with ") +
                      (axle == 'f' ? "C_f" : "C_r"),
                  s2->se(1) / s2->theta(0)});
  return {};
}

}  // namespace

// Both axles driven through the transfer case (--driven both), with the front propeller-shaft
// torque T_f measured (a torque sensor, as in 4.4). The fits minimise the error of the T_f the
// replay publishes: the slip term takes the pipeline's vehicle speed (4.11) from the ABS wheel
// speeds and the wheel accelerations as the replay filters them (Row), never the reference
// speed, so that a lag of the wheel speeds is in the fit where it is in the replay and no
// parameter absorbs it:
//   front (4.2)-(4.4) at the wheels:  i_fd T_f - J_f w_f-dot = C_f (r_f - v/w_f) - C_f dr_f(a)
//   rear  (5.1) with T_r = s T_to - T_f:
//         i_rd T_f + J_r w_r-dot = s i_rd T_to - C_r (r_r - v/w_r) + C_r dr_r(a)
// where s is the scale of the ECM's torque report. The inertias are held at their design
// values (the configuration's); a fit with them free is run only as a check and reported.
// A value not determined (standard error above 20 %) or outside its plausible range is
// refused with the reason and a smaller model refitted.
void fit_four_wheel(const config::Config& c, const CalibrateOptions& opt,
                    const std::vector<Row>& raw, CalibrateReport& out, double& a_ref_out,
                    FrontResidual* front_residual, const std::vector<char>* ticks) {
  // The slips lag by (R.2) only where the published T_f's model takes it (relaxation_fit.hpp).
  const bool lag = takes_relaxation(c);
  const double sigma_f = lag ? c.pipeline.vehicle.relaxation_length_front_m : 0.0;
  const double sigma_r = lag ? c.pipeline.vehicle.relaxation_length_rear_m : 0.0;
  const std::vector<Row> rows = smoothed(raw, opt.smoothing_half_ticks);
  // The wheels get eta i_d T of a shaft torque T, and carry the rolling moments when (4.7)
  // acts at the wheels (docs/torque.md "Losses at the wheels"); both 1 and 0 in the text.
  const est::ekf_ui::ModelParams& mp = c.pipeline.ekf.model;
  const double ifd = c.pipeline.vehicle.front_diff_ratio * mp.vehicle.front_diff_efficiency;
  const double ird = c.pipeline.vehicle.rear_diff_ratio * mp.vehicle.rear_diff_efficiency;
  const double rf = out.rolling_radius_front_m, rr = out.rolling_radius_rear_m;
  auto roll_f = [&](const Row& r) {
    return (mp.vehicle.front_rolling_a_n +
            mp.vehicle.front_rolling_b_n_s2_per_m2 * r.v_est * r.v_est) *
           rf;
  };
  auto roll_r = [&](const Row& r) {
    return (mp.vehicle.rear_rolling_a_n +
            mp.vehicle.rear_rolling_b_n_s2_per_m2 * r.v_est * r.v_est) *
           rr;
  };
  std::vector<std::size_t> use;
  double a_lo = 1e9, a_hi = -1e9;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    if (r.held || !r.inputs_ok || !r.v_ok || !r.t_ok || !r.t_to_ok || !r.v_est_ok) continue;
    if (ticks ? !(k < ticks->size() && (*ticks)[k])
              : r.v_est < opt.min_speed_mps || r.a <= opt.accel_threshold_mps2)
      continue;
    use.push_back(k);
    a_lo = std::min(a_lo, r.a);
    a_hi = std::max(a_hi, r.a);
  }
  // The acceleration (4.19) is checked at (max_radius_change_m): the 95th percentile.
  std::vector<double> accels;
  for (std::size_t k : use) accels.push_back(rows[k].a);
  std::sort(accels.begin(), accels.end());
  const double a_ref = accels.empty() ? 0.0 : accels[accels.size() * 95 / 100];
  a_ref_out = a_ref;
  const bool a_excited = use.size() >= opt.min_ticks && a_hi - a_lo >= opt.min_accel_span_mps2;
  if (use.size() < opt.min_ticks) {
    out.fits.push_back({"tires.longitudinal_stiffness_front_n", 0, false,
                        fmt::format("only {} accelerating ticks with the torque reference and "
                                    "T_to, {} needed",
                                    use.size(), opt.min_ticks)});
    return;
  }
  // The front fit needs torque through the clutch: with it open (2WD) T_f is zero throughout
  // and any C_f would be fitted to noise.
  const auto n_torque = std::count_if(use.begin(), use.end(), [&](std::size_t k) {
    return std::fabs(rows[k].t_ref) > opt.free_rolling_torque_nm;
  });
  if (static_cast<std::size_t>(n_torque) < opt.min_ticks) {
    out.fits.push_back({"tires.longitudinal_stiffness_front_n", 0, false,
                        fmt::format("the data do not excite C_f: {} accelerating ticks carry "
                                    "more than {} N*m through the clutch, {} needed",
                                    n_torque, opt.free_rolling_torque_nm, opt.min_ticks)});
    return;
  }
  const std::string span = fmt::format("a_x {:.2f}..{:.2f} m/s^2", a_lo, a_hi);
  struct Axle {
    double j_cfg;
    double resid_nm = 0.0;  // wheel-torque residual RMS of the accepted fit
  };
  Axle front{c.pipeline.vehicle.front_inertia_kgm2};
  Axle rear{c.pipeline.vehicle.rear_inertia_kgm2};
  // The inertia check: held, with the free fit's estimate against the range.
  auto inertia_note = [&](const std::string& key, const char* with, const auto& sol, int idx) {
    const Plausible r = *plausible(c, key);
    if (!sol)
      return fmt::format(
          "held at the design value {} kg m^2; the fit with it free is "
          "singular",
          fmt_value(r.design));
    const double j = sol->theta(idx), se = sol->se(idx);
    const bool in = j >= r.lo && j <= r.hi;
    return fmt::format(
        "held at the design value {} kg m^2; with it free jointly with {} the "
        "fit gives {:.3g} kg m^2, {}, plausible {}..{}{}",
        fmt_value(r.design), with, j, se_text(se), fmt_value(r.lo), fmt_value(r.hi),
        in ? ""
           : ": outside it, so a free inertia would absorb what (4.2) "
             "lacks at the design value (a sensor lag is one such term)");
  };
  auto stiffness_why = [&](const std::string& key, double v, double se) {
    return stiffness_refusal(c, key, v, se);
  };

  // Front: theta = [C_f, C n1, C n2, C n3] with J_f held; [C_f, J_f, ...] only as the check.
  // The slip regressors pass through the transient slip (R.2) at the configuration's sigma, the
  // one the rows were replayed with (relaxation_fit.hpp chooses it).
  {
    const std::string ckey = "tires.longitudinal_stiffness_front_n";
    const std::vector<Lagged> lf = lagged_regressors(rows, rf, &Row::w_f, sigma_f);
    Ls<5> free_j;
    Ls<2> fixed_j;       // [C_f, C n3] with J_f held and no acceleration terms
    Ls<4> fixed_j_comp;  // [C_f, C n1, C n2, C n3] with J_f held
    for (std::size_t k : use) {
      const Row& r = rows[k];
      const double wd = r.wd_f;
      const double y = ifd * r.t_ref - roll_f(r);
      const double x = lf[k].slip;
      Eigen::Matrix<double, 5, 1> v;
      v << x, wd, -lf[k].a2, -lf[k].a, -1.0;
      free_j.add(v, y);
      fixed_j.add(Eigen::Vector2d(x, -1.0), y - front.j_cfg * wd);
      fixed_j_comp.add(Eigen::Vector4d(x, -lf[k].a2, -lf[k].a, -1.0), y - front.j_cfg * wd);
    }
    const auto sj = free_j.solve();
    out.fits.push_back({"vehicle.front_inertia_kgm2", 0, false,
                        inertia_note("vehicle.front_inertia_kgm2", "C_f and (4.19)", sj, 1),
                        sj ? sj->se(1) : -1.0});
    const auto s4 = fixed_j_comp.solve();
    const auto s2 = fixed_j.solve();
    if (front_residual) {
      front_residual->ms_full = s4 ? s4->rms * s4->rms : -1.0;
      front_residual->ms_offset = s2 ? s2->rms * s2->rms : -1.0;
    }
    std::string why4 = !a_excited ? std::string("the accelerations do not excite (4.19)")
                       : !s4      ? std::string("the normal matrix is singular")
                                  : stiffness_why(ckey, s4->theta(0), s4->se(0));
    if (why4.empty()) why4 = compensation_refusal(c, 'f', *s4, 0, a_ref);
    if (why4.empty()) {
      const double cf = s4->theta(0);
      front.resid_nm = s4->rms;
      if (front_residual) front_residual->full = true;
      out.fits.push_back({ckey, cf, true,
                          fmt::format("(4.2)-(4.4) with J_f held, v (4.11) from the wheel "
                                      "speeds, against the shaft torque on {} accelerating "
                                      "ticks, {}, residual {:.1f} N*m RMS at the wheels, "
                                      "standard error {:.2g} N",
                                      fixed_j_comp.n, span, s4->rms, s4->se(0)),
                          s4->se(0)});
      for (int k = 0; k < 3; ++k)
        out.fits.push_back({std::string("estimators.radius_compensation.n_f") + kSuffix[k],
                            s4->theta(k + 1) / cf, true,
                            fmt::format("(4.19) jointly with C_f, {}", span), s4->se(k + 1) / cf});
    } else {
      const std::string why2 = accept_offset_fit(
          c, ckey, 'f', s2,
          [&](const auto& s) {
            return fmt::format(
                "with J_f held and a radius offset, v (4.11) from the "
                "wheel speeds, {} ticks, residual {:.1f} N*m (with "
                "(4.19): {})",
                fixed_j.n, s.rms, why4);
          },
          front.resid_nm, out.fits);
      if (!why2.empty())
        out.fits.push_back(
            {ckey, 0, false,
             fmt::format("with (4.19): {}; with a radius offset only: {}", why4, why2),
             s2 ? s2->se(0) : -1.0});
    }
  }

  if (front_residual) {
    front_residual->rms_nm = front.resid_nm;
    front_residual->n = use.size();
    front_residual->ticks.assign(rows.size(), 0);
    for (std::size_t k : use) front_residual->ticks[k] = 1;
  }

  // Rear: theta = [s, C_r, C n1, C n2, C n3] with J_r held; with J_r free only as the check.
  {
    const std::string ckey = "tires.longitudinal_stiffness_rear_n";
    const double s0 = c.pipeline.driveline.engine_torque_scale;
    const std::vector<Lagged> lr = lagged_regressors(rows, rr, &Row::w_r, sigma_r);
    Ls<6> free_j;
    Ls<5> fixed_j;
    Ls<3> small;  // [s, C_r, C n3]
    Ls<2> held;   // [C_r, C n3] with s held
    for (std::size_t k : use) {
      const Row& r = rows[k];
      const double wd = r.wd_r;
      const double y = ird * r.t_ref + roll_r(r);
      const double x = lr[k].slip;
      Eigen::Matrix<double, 6, 1> v;
      v << ird * r.t_to, -x, -wd, lr[k].a2, lr[k].a, 1.0;
      free_j.add(v, y);
      Eigen::Matrix<double, 5, 1> u;
      u << ird * r.t_to, -x, lr[k].a2, lr[k].a, 1.0;
      fixed_j.add(u, y + rear.j_cfg * wd);
      small.add(Eigen::Vector3d(ird * r.t_to, -x, 1.0), y + rear.j_cfg * wd);
      held.add(Eigen::Vector2d(x, -1.0),
               ird * (s0 * r.t_to - r.t_ref) - rear.j_cfg * wd - roll_r(r));
    }
    const auto sj = free_j.solve();
    out.fits.push_back({"vehicle.rear_inertia_kgm2", 0, false,
                        inertia_note("vehicle.rear_inertia_kgm2", "s, C_r and (4.19)", sj, 2),
                        sj ? sj->se(2) : -1.0});
    auto scale_why = [&](const auto& s) -> std::string {
      if (!s) return "the normal matrix is singular";
      const double v = s->theta(0), se = s->se(0);
      if (!(se < 0.05)) return fmt::format("not determined: estimate {:.3g}, {}", v, se_text(se));
      return implausible(c, "vehicle.engine_torque_scale", v, se);
    };
    auto push_rear = [&](double scale, double scale_se, double cr, double cr_se,
                         const double(&nn)[3], const double(&nn_se)[3], double rms, std::size_t n,
                         bool all_n) {
      rear.resid_nm = rms;
      out.fits.push_back({"vehicle.engine_torque_scale", scale, true,
                          fmt::format("T_r = s T_to - T_f through the rear tires, {} "
                                      "accelerating ticks, standard error {:.2g}",
                                      n, scale_se),
                          scale_se});
      out.fits.push_back({ckey, cr, true,
                          fmt::format("(4.2)-(4.4) of the rear axle with T_r = s T_to - T_f "
                                      "and J_r held, v (4.11) from the wheel speeds, {}, "
                                      "residual {:.1f} N*m RMS at the wheels, standard error "
                                      "{:.2g} N",
                                      span, rms, cr_se),
                          cr_se});
      for (int k = all_n ? 0 : 2; k < 3; ++k)
        out.fits.push_back({std::string("estimators.radius_compensation.n_r") + kSuffix[k], nn[k],
                            true, fmt::format("(4.19) jointly with C_r, {}", span), nn_se[k]});
    };
    const auto s5 = fixed_j.solve();
    std::string why5 =
        !a_excited ? std::string("the accelerations do not excite (4.19)") : scale_why(s5);
    if (why5.empty()) why5 = stiffness_why(ckey, s5->theta(1), s5->se(1));
    if (why5.empty()) why5 = compensation_refusal(c, 'r', *s5, 1, a_ref);
    if (why5.empty()) {
      const double cr = s5->theta(1);
      push_rear(s5->theta(0), s5->se(0), cr, s5->se(1),
                {s5->theta(2) / cr, s5->theta(3) / cr, s5->theta(4) / cr},
                {s5->se(2) / cr, s5->se(3) / cr, s5->se(4) / cr}, s5->rms, fixed_j.n, true);
    } else {
      const auto s3 = small.solve();
      std::string why3 = scale_why(s3);
      if (why3.empty()) why3 = stiffness_why(ckey, s3->theta(1), s3->se(1));
      if (why3.empty()) {
        const double cr = s3->theta(1);
        push_rear(s3->theta(0), s3->se(0), cr, s3->se(1), {0.0, 0.0, s3->theta(2) / cr},
                  {0.0, 0.0, s3->se(2) / cr}, s3->rms, small.n, false);
      } else {
        out.fits.push_back({"vehicle.engine_torque_scale", 0, false,
                            fmt::format("with (4.19): {}; with a radius offset only: {}; held "
                                        "at {}",
                                        why5, why3, fmt_value(s0)),
                            s3 ? s3->se(0) : -1.0});
        // C_r with the scale held at its configured value.
        const auto s2 = held.solve();
        const std::string why2 = accept_offset_fit(
            c, ckey, 'r', s2,
            [&](const auto& s) {
              return fmt::format(
                  "(4.2)-(4.4) of the rear axle with T_r = {} T_to - T_f and J_r "
                  "held, v (4.11) from the wheel speeds, {}, residual {:.1f} N*m RMS "
                  "at the wheels, standard error {:.2g} N",
                  s0, span, s.rms, s.se(0));
            },
            rear.resid_nm, out.fits);
        if (!why2.empty())
          out.fits.push_back(
              {ckey, 0, false, "with the scale held: " + why2, s2 ? s2->se(0) : -1.0});
      }
    }
  }

  // EKF-UI noise (5.15) from what the fits leave. Measurement: the wheel-speed noise from
  // second differences; the speed output's error against the reference, less the reference's
  // own noise. Process: the axle's torque residual turned into a speed error per step,
  // T_s * residual / J. The speed state's process noise is not identified here.
  const double ts = c.pipeline.ekf.sample_time_s;
  auto moving = [&](const Row& r) {
    return !r.held && r.inputs_ok && r.v_ok && r.v_ref > opt.min_speed_mps;
  };
  const auto [sd_w, n_w] = noise_sd(
      raw, [](const Row& r) { return r.w_f; }, moving);
  const auto [sd_g, n_g] = noise_sd(
      raw, [](const Row& r) { return r.v_ref; }, moving);
  double ev2 = 0.0;
  std::size_t n_v = 0;
  for (std::size_t k : use) {
    if (!raw[k].v_est_ok || !raw[k].v_ok) continue;
    const double e = raw[k].v_est - raw[k].v_ref;
    ev2 += e * e;
    ++n_v;
  }
  if (n_w >= opt.min_ticks)
    out.fits.push_back({"estimators.ekf_ui.meas_sd_w_f_radps", sd_w, true,
                        fmt::format("white part of the front wheel speed, {} ticks", n_w),
                        sd_w / std::sqrt(2.0 * double(n_w))});
  if (n_v >= opt.min_ticks && n_g >= opt.min_ticks) {
    const double sd_v = std::sqrt(std::max(ev2 / double(n_v) - sd_g * sd_g, 1e-6));
    out.fits.push_back({"estimators.ekf_ui.meas_sd_v_mps", sd_v, true,
                        fmt::format("speed (4.11) against the reference on {} accelerating "
                                    "ticks, less the reference's own {:.3f} m/s",
                                    n_v, sd_g),
                        sd_v / std::sqrt(2.0 * double(n_v))});
  }
  if (front.resid_nm > 0.0)
    out.fits.push_back({"estimators.ekf_ui.process_sd_w_f_radps", ts * front.resid_nm / front.j_cfg,
                        true,
                        fmt::format("T_s x {:.1f} N*m front residual / J_f", front.resid_nm)});
  if (rear.resid_nm > 0.0)
    out.fits.push_back({"estimators.ekf_ui.process_sd_w_r_radps", ts * rear.resid_nm / rear.j_cfg,
                        true, fmt::format("T_s x {:.1f} N*m rear residual / J_r", rear.resid_nm)});
}

}  // namespace tcestd::daemon::calibration
