#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fit_text.hpp"
#include "fits.hpp"
#include "least_squares.hpp"
#include "plausibility.hpp"

namespace tcestd::daemon::calibration {

void fit_single_axle(const config::Config& c, const CalibrateOptions& opt,
                     const std::vector<Row>& rows, bool have_radius, bool have_torque_ref,
                     CalibrateReport& out) {
  const bool front_driven = opt.driven_front;
  auto w_driven = [&](const Row& r) { return front_driven ? r.w_f : r.w_r; };
  auto w_undriven = [&](const Row& r) { return front_driven ? r.w_r : r.w_f; };
  const std::string dn = front_driven ? "front" : "rear";
  const std::string un = front_driven ? "rear" : "front";
  const double r_u =
      have_radius ? (front_driven ? out.rolling_radius_rear_m : out.rolling_radius_front_m) : 0.0;
  const double r_d =
      have_radius ? (front_driven ? out.rolling_radius_front_m : out.rolling_radius_rear_m) : 0.0;

  // Accelerating ticks, (4.18): the compensation applies only there.
  std::vector<const Row*> acc;
  double a_lo = 1e9, a_hi = -1e9;
  for (const Row& r : rows) {
    if (r.held || !r.inputs_ok || !r.v_ok || r.v_ref < opt.min_speed_mps ||
        r.a <= opt.accel_threshold_mps2)
      continue;
    acc.push_back(&r);
    a_lo = std::min(a_lo, r.a);
    a_hi = std::max(a_hi, r.a);
  }
  const bool a_excited = acc.size() >= opt.min_ticks && a_hi - a_lo >= opt.min_accel_span_mps2;
  const std::string a_why =
      acc.size() < opt.min_ticks
          ? fmt::format("only {} accelerating ticks (a_x > {} m/s^2), {} needed", acc.size(),
                        opt.accel_threshold_mps2, opt.min_ticks)
          : fmt::format(
                "accelerating ticks span a_x {:.2f}..{:.2f} m/s^2, a spread of {} m/s^2 "
                "is needed to identify the quadratic term",
                a_lo, a_hi, opt.min_accel_span_mps2);

  // 2. Undriven-axle compensation (4.19), (4.31): a free-rolling axle's apparent radius
  // v_ref / w changes with acceleration only through its load, so dr = r - v_ref / w.
  const std::string ukey = std::string("estimators.radius_compensation.n_") + un[0];
  if (have_radius && a_excited) {
    Ls<3> ls;
    for (const Row* r : acc) {
      const double dr = r_u - r->v_ref / w_undriven(*r);
      ls.add(Eigen::Vector3d(r->a * r->a, r->a, 1.0), dr);
    }
    if (const auto sol = ls.solve()) {
      for (int k = 0; k < 3; ++k)
        out.fits.push_back({ukey + kSuffix[k], sol->theta(k), true,
                            fmt::format("(4.19) on {} accelerating ticks, a_x {:.2f}..{:.2f} "
                                        "m/s^2, residual {:.3f} mm RMS, standard error {:.2g}",
                                        ls.n, a_lo, a_hi, sol->rms * 1e3, sol->se(k))});
    }
  } else {
    out.fits.push_back(
        {ukey + "1..3", 0, false,
         have_radius ? "the data do not excite them: " + a_why : "needs the rolling radius first"});
  }

  // 3. Driven-axle tire stiffness C and compensation: from the torque reference through
  // (4.2)-(4.4), T_w - J w-dot = C (r - v / w) - C dr(a), with v from the free-rolling axle;
  // without one, from the force balance (4.9).
  const std::string ckey = "tires.longitudinal_stiffness_" + dn + "_n";
  const std::string dkey = std::string("estimators.radius_compensation.n_") + dn[0];
  if (!have_radius) {
    out.fits.push_back({ckey, 0, false, "needs the rolling radius first"});
  } else if (have_torque_ref) {
    const double j = c.pipeline.vehicle.front_inertia_kgm2;
    const double ratio =
        front_driven ? c.pipeline.vehicle.front_diff_ratio : c.pipeline.vehicle.rear_diff_ratio;
    Ls<4> full;
    Ls<1> conly;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row& r = rows[k];
      if (!r.inputs_ok || !r.v_ok || !r.t_ok || r.v_ref < opt.min_speed_mps ||
          r.a <= opt.accel_threshold_mps2 || k < 3 || k + 3 >= rows.size())
        continue;
      const Row& p = rows[k - 3];
      const Row& q = rows[k + 3];
      if (p.log != r.log || q.log != r.log || !p.inputs_ok || !q.inputs_ok) continue;
      const double wdot = (w_driven(q) - w_driven(p)) / (q.t_s - p.t_s);
      const double t_w = opt.torque_at_wheels ? r.t_ref : r.t_ref * ratio;
      const double y = t_w - j * wdot;  // (4.2) at the wheels: J_f w-dot + F r
      const double v = r_u * w_undriven(r);
      const double x0 = r_d - v / w_driven(r);
      full.add(Eigen::Vector4d(x0, -r.a * r.a, -r.a, -1.0), y);
      conly.add(Eigen::Matrix<double, 1, 1>(x0), y);
    }
    // The (4.19) compensation and the stiffness trade against each other (a radius offset
    // looks like a stiffness change), so they are fitted jointly; when acceleration does not
    // excite the compensation, C is fitted alone and the compensation refused.
    const auto sol = full.solve();
    const auto sol_c = conly.solve();
    const bool joint_ok = a_excited && sol && determined(sol->theta(0), sol->se(0));
    if (joint_ok) {
      out.fits.push_back({ckey, sol->theta(0), true,
                          fmt::format("jointly with (4.19) from (4.2)-(4.4) against {} on {} "
                                      "accelerating ticks, residual {:.1f} N*m RMS (C alone: "
                                      "{:.4g} N, {:.1f} N*m)",
                                      opt.torque_ref, full.n, sol->rms,
                                      sol_c ? sol_c->theta(0) : 0.0, sol_c ? sol_c->rms : 0.0)});
      for (int k = 0; k < 3; ++k)
        out.fits.push_back(
            {dkey + kSuffix[k], sol->theta(k + 1) / sol->theta(0), true,
             fmt::format("(4.19) jointly with C, a_x {:.2f}..{:.2f} m/s^2", a_lo, a_hi)});
    } else if (sol_c && determined(sol_c->theta(0), sol_c->se(0))) {
      out.fits.push_back({ckey, sol_c->theta(0), true,
                          fmt::format("from (4.2)-(4.4) against {} on {} accelerating ticks, "
                                      "residual {:.1f} N*m RMS, standard error {:.2g} N",
                                      opt.torque_ref, conly.n, sol_c->rms, sol_c->se(0))});
      out.fits.push_back({dkey + "1..3", 0, false,
                          a_excited ? "C is not determined jointly with them"
                                    : "the data do not excite them: " + a_why});
    } else {
      out.fits.push_back({ckey, 0, false,
                          sol_c ? fmt::format("the data do not excite C: estimate {:.3g} N with "
                                              "standard error {:.2g} N over {} ticks",
                                              sol_c->theta(0), sol_c->se(0), conly.n)
                                : fmt::format("too few accelerating ticks with the torque "
                                              "reference ({})",
                                              conly.n)});
      out.fits.push_back({dkey + "1..3", 0, false, "needs C"});
    }
  } else {
    const auto& sp = c.pipeline.speed;
    Ls<1> ls;
    for (const Row* r : acc) {
      const double v = r_u * w_undriven(*r);
      const double force = sp.vehicle.mass_kg * r->a +
                           0.5 * sp.vehicle.drag_product_kg_per_m * v * v +
                           (sp.vehicle.rolling_a + sp.vehicle.rolling_b_s2_per_m2 * v * v) *
                               sp.vehicle.mass_kg * sp.vehicle.gravity_mps2;
      ls.add(Eigen::Matrix<double, 1, 1>((r_d - v / w_driven(*r)) / r_d), force);
    }
    const auto sol = ls.solve();
    if (sol && determined(sol->theta(0), sol->se(0)) && a_excited) {
      out.fits.push_back({ckey, sol->theta(0), true,
                          fmt::format("from the force balance (4.9) on {} accelerating ticks, "
                                      "residual {:.0f} N RMS",
                                      ls.n, sol->rms)});
    } else {
      out.fits.push_back({ckey, 0, false, "the data do not excite C: " + a_why});
    }
  }
  std::vector<double> accels;
  for (const Row* r : acc) accels.push_back(r->a);
  std::sort(accels.begin(), accels.end());
  vet(c, accels.empty() ? 0.0 : accels[accels.size() * 95 / 100], out.fits);
}

}  // namespace tcestd::daemon::calibration
