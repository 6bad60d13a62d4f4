#include "plausibility.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fit_text.hpp"
#include "fitted_config.hpp"
#include "tcestd/estimators/torque/tire_radius.hpp"

namespace tcestd::daemon::calibration {
namespace {

// (4.19): the radius change the compensation makes may not exceed the one of the axle's whole
// static load, z_0/3 by (4.12) with the configured tire model at its nominal pressure: a load
// transfer that large would lift the axle off or double its load. It is checked at the 95th
// percentile of the fitted ticks' acceleration (the largest a_x of a drive is a spike, where
// (4.19)'s quadratic is extrapolated).
double max_radius_change_m(const config::Config& c, char axle) {
  const est::TireRadiusOutput s = est::TireRadius(c.pipeline.tire).step(est::TireRadiusInput{});
  return (axle == 'f' ? s.deflection_front_m : s.deflection_rear_m) / 3.0;
}

std::string range_text(const Plausible& r) {
  return fmt::format("design {}, plausible {}..{}", fmt_value(r.design), fmt_value(r.lo),
                     fmt_value(r.hi));
}

}  // namespace

bool determined(double v, double se) {
  return v > 0.0 && se < 0.2 * v;
}

std::optional<Plausible> plausible(const config::Config& c, const std::string& key) {
  const est::PipelineParams& p = c.pipeline;
  auto rel = [](double d, double lo, double hi) { return Plausible{d, lo * d, hi * d}; };
  // A tire's rolling radius: manufacturing tolerance and the inflation range about 1.5 %,
  // tread wear up to 2 %; 4 % either way is a different tire size.
  if (key == "tires.undeformed_radius_front_m")
    return rel(p.tire.undeformed_radius_front_m, 0.96, 1.04);
  if (key == "tires.undeformed_radius_rear_m")
    return rel(p.tire.undeformed_radius_rear_m, 0.96, 1.04);
  // Slip stiffness follows load, pressure, wear, temperature and surface; for one tire size
  // it stays within a factor of two of its nominal value.
  if (key == "tires.longitudinal_stiffness_front_n")
    return rel(p.vehicle.stiffness_front_n, 0.5, 2.0);
  if (key == "tires.longitudinal_stiffness_rear_n")
    return rel(p.vehicle.stiffness_rear_n, 0.5, 2.0);
  if (key == "tires.speed_stiffness_front_n") return rel(p.speed.stiffness_front_n, 0.5, 2.0);
  if (key == "tires.speed_stiffness_rear_n") return rel(p.speed.stiffness_rear_n, 0.5, 2.0);
  // An ABS speed's delay: half its measuring window (10-40 ms), its filter and the bus; a
  // wheel speed more than 100 ms old is a fault, not a delay to predict over.
  if (key == "estimators.vehicle_speed.wheel_speed_lag_s")
    return Plausible{p.speed.wheel_speed_lag_s, 0.0, 0.1};
  // An axle's inertia is the sum of drawn parts (wheels, tires, discs, shafts, differential
  // referred to the wheel); a tire or wheel size change moves it by tens of percent, never
  // by a factor of two.
  if (key == "vehicle.front_inertia_kgm2") return rel(p.vehicle.front_inertia_kgm2, 0.5, 2.0);
  if (key == "vehicle.rear_inertia_kgm2") return rel(p.vehicle.rear_inertia_kgm2, 0.5, 2.0);
  // An ECM torque model more than 15 % off is a fault to report, not a scale to calibrate: a
  // fit outside says the rear balance misses something (the converter's and the engine's
  // inertia in launches, shift torque cuts), not that the ECM is that far off.
  if (key == "vehicle.engine_torque_scale")
    return Plausible{p.driveline.engine_torque_scale, 0.85, 1.15};
  // Noise: the design values are 5.5.1's initial tuning, not a property of a part, so only
  // the range applies. A wheel-speed sensor noisier than 0.5 rad/s (0.2 m/s at the tire) is
  // broken, one below 1e-4 rad/s is below any CAN scaling; a speed noise outside 1 mm/s..0.5
  // m/s likewise; a process noise above 5 rad/s per step is a wheel the model does not
  // describe at all.
  if (key == "estimators.ekf_ui.meas_sd_w_f_radps")
    return Plausible{p.ekf.meas_sd_w_f_radps, 1e-4, 0.5};
  if (key == "estimators.ekf_ui.meas_sd_v_mps") return Plausible{p.ekf.meas_sd_v_mps, 1e-3, 0.5};
  if (key == "estimators.ekf_ui.process_sd_w_f_radps")
    return Plausible{p.ekf.process_sd_w_f_radps, 1e-4, 5.0};
  if (key == "estimators.ekf_ui.process_sd_w_r_radps")
    return Plausible{p.ekf.process_sd_w_r_radps, 1e-4, 5.0};
  return std::nullopt;
}

// Empty when `v` (standard error `se`) is a value to accept for `key`; else why not.
std::string implausible(const config::Config& c, const std::string& key, double v, double se) {
  const auto r = plausible(c, key);
  if (!r) return {};
  if (std::isfinite(v) && v >= r->lo && v <= r->hi) return {};
  return fmt::format("fitted {}, {}, {}: outside the plausible range, held at the design value",
                     fmt_value(v), se_text(se), range_text(*r));
}

// Empty when (4.19)'s coefficients `n` of an axle make a plausible radius change over
// 0..a_ref (see max_radius_change_m); else why not, with the design values' change.
std::string compensation_why(const config::Config& c, char axle, const double (&n)[3],
                             double a_ref) {
  const est::RadiusCompensationParams& d = c.pipeline.radius_comp;
  const double dn[3] = {axle == 'f' ? d.n_f1_s4_per_m : d.n_r1_s4_per_m,
                        axle == 'f' ? d.n_f2_s2 : d.n_r2_s2, axle == 'f' ? d.n_f3_m : d.n_r3_m};
  double worst = 0.0, at = 0.0;
  const double top = std::max(a_ref, 0.0);
  for (int i = 0; i <= 20; ++i) {
    const double a = top * i / 20.0;
    const double dr = n[0] * a * a + n[1] * a + n[2];
    if (!(std::fabs(dr) <= std::fabs(worst))) {
      worst = dr;
      at = a;
    }
  }
  const double bound = max_radius_change_m(c, axle);
  if (std::fabs(worst) <= bound) return {};
  return fmt::format(
      "the fitted (4.19) changes the radius by {:.2f} mm at a_x {:.2f} m/s^2 "
      "(design {:.2f} mm), plausible -{:.2f}..{:.2f} mm (the static deflection's "
      "z_0/3, 4.12)",
      worst * 1e3, at, (dn[0] * at * at + dn[1] * at + dn[2]) * 1e3, bound * 1e3, bound * 1e3);
}

void withdraw(FitResult& f, const std::string& why, const char* joint) {
  f.fitted = false;
  f.note = fmt::format("fitted {}, {}{}{}", fmt_value(f.value), se_text(f.se), joint, why);
}

// Every fitted value against its plausible range (plausible()); (4.19)'s three coefficients
// of an axle together, by the radius change they make over the fitted accelerations. A
// refused stiffness takes its (4.19) terms with it (they are fitted as C n, divided by C).
void vet(const config::Config& c, double a_ref, std::vector<FitResult>& fits) {
  for (FitResult& f : fits) {
    if (!f.fitted) continue;
    const std::string why = implausible(c, f.key, f.value, f.se);
    if (!why.empty()) {
      f.fitted = false;
      f.note = why + " (" + f.note + ")";
    }
  }
  // The speed pair and the delay are one fit: one refused, all three go.
  const auto joint = [](const std::string& k) {
    return speed_pair_key(k) || k == "estimators.vehicle_speed.wheel_speed_lag_s";
  };
  const auto refused = std::find_if(fits.begin(), fits.end(),
                                    [&](const FitResult& f) { return joint(f.key) && !f.fitted; });
  if (refused != fits.end()) {
    const std::string why = "fitted jointly with " + refused->key + ", which is refused";
    for (FitResult& f : fits)
      if (f.fitted && joint(f.key)) withdraw(f, why);
  }
  // The relaxation length (R.1) is fitted jointly with the front stiffness: one refused, it goes.
  const auto cf_refused = std::find_if(fits.begin(), fits.end(), [](const FitResult& f) {
    return f.key == "tires.longitudinal_stiffness_front_n" && !f.fitted;
  });
  if (cf_refused != fits.end())
    for (FitResult& f : fits)
      if (f.fitted && f.key.rfind("tires.relaxation_length", 0) == 0)
        withdraw(f, "fitted jointly with tires.longitudinal_stiffness_front_n, which is refused");
  for (const char axle : {'f', 'r'}) {
    const std::string prefix = std::string("estimators.radius_compensation.n_") + axle;
    const std::string ckey =
        std::string("tires.longitudinal_stiffness_") + (axle == 'f' ? "front" : "rear") + "_n";
    double n[3] = {0, 0, 0};
    bool any = false, c_refused = false;
    for (const FitResult& f : fits) {
      if (f.key == ckey && !f.fitted) c_refused = true;
      for (int k = 0; k < 3; ++k)
        if (f.fitted && f.key == prefix + kSuffix[k]) {
          n[k] = f.value;
          any = true;
        }
    }
    if (!any) continue;
    const std::string why = c_refused ? "fitted jointly with " + ckey + ", which is refused"
                                      : compensation_why(c, axle, n, a_ref);
    if (why.empty()) continue;
    for (FitResult& f : fits)
      if (f.fitted && f.key.rfind(prefix, 0) == 0) withdraw(f, why);
  }
}

}  // namespace tcestd::daemon::calibration
