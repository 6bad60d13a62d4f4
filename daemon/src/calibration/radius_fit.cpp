#include <fmt/format.h>

#include <cmath>

#include "fits.hpp"
#include "plausibility.hpp"
#include "tcestd/estimators/torque/tire_radius.hpp"

namespace tcestd::daemon::calibration {

using est::Role;

bool fit_radii(const config::Config& c, const CalibrateOptions& opt, const std::vector<Row>& rows,
               CalibrateReport& out) {
  const bool front_driven = opt.driven_front;
  auto w_undriven = [&](const Row& r) { return front_driven ? r.w_r : r.w_f; };

  // 1. Rolling radii from the reference speed (the only use of it in the 4WD fits):
  // r = sum(v w) / sum(w^2) over near-steady ticks, per axle.
  double sfv = 0, sff = 0, srv = 0, srr = 0, suv = 0, suu = 0;
  std::size_t n_steady = 0;
  const bool linear = c.role(Role::kWheelSpeedFl).source.speed_radius_m > 0.0;
  const double conv_r = c.role(Role::kWheelSpeedFl).source.speed_radius_m;
  std::size_t n_front_free = 0;
  auto steady = [&](const Row& r) {
    return !r.held && r.inputs_ok && r.v_ok && r.v_ref >= opt.min_speed_mps &&
           std::fabs(r.a) <= opt.steady_accel_mps2;
  };
  auto front_free = [&](const Row& r) {
    // Four-wheel drive: the front axle rolls free only while the clutch passes no torque.
    return !opt.four_wheel || (r.t_ok && std::fabs(r.t_ref) < opt.free_rolling_torque_nm);
  };
  for (const Row& r : rows) {
    if (!steady(r)) continue;
    if (front_free(r)) {
      sfv += r.v_ref * r.w_f;
      sff += r.w_f * r.w_f;
      ++n_front_free;
    }
    srv += r.v_ref * r.w_r;
    srr += r.w_r * r.w_r;
    const double u = 0.5 * (r.w_f + r.w_r) * conv_r;  // the car's own mean wheel speed
    suv += r.v_ref * u;
    suu += u * u;
    ++n_steady;
  }
  const est::TireRadius tire(c.pipeline.tire);
  const est::TireRadiusOutput stat = tire.step(est::TireRadiusInput{});
  bool have_radius = false;
  if (n_steady >= opt.min_ticks && n_front_free >= opt.min_ticks && sff > 0 && srr > 0) {
    have_radius = true;
    out.rolling_radius_front_m = sfv / sff;
    out.rolling_radius_rear_m = srv / srr;
    double e2 = 0.0, ef2 = 0.0, er2 = 0.0;
    for (const Row& r : rows) {
      if (!steady(r)) continue;
      const double ru = front_driven ? out.rolling_radius_rear_m : out.rolling_radius_front_m;
      const double e = (ru * w_undriven(r) - r.v_ref) / r.v_ref;
      e2 += e * e;
      if (front_free(r)) ef2 += std::pow(r.v_ref - out.rolling_radius_front_m * r.w_f, 2);
      er2 += std::pow(r.v_ref - out.rolling_radius_rear_m * r.w_r, 2);
    }
    out.radius_residual_pct = 100.0 * std::sqrt(e2 / double(n_steady));
    if (linear && suu > 0) out.speed_ref_over_wheel_speed = suv / suu;
    // Standard error of r = sum(v w)/sum(w^2): sqrt(residual variance / sum(w^2)).
    const double se_f = std::sqrt(ef2 / double(n_front_free - 1) / sff);
    const double se_r = std::sqrt(er2 / double(n_steady - 1) / srr);
    // (4.12): the configured tire model gives r_e = r_w - z/3; the undeformed radius that
    // makes it equal the measured rolling radius at the nominal pressure.
    const std::string note = fmt::format(
        "rolling radius {{:.5f}} m from {} near-steady ticks, "
        "residual {:.3f} % RMS",
        n_steady, out.radius_residual_pct);
    out.fits.push_back({"tires.undeformed_radius_front_m",
                        out.rolling_radius_front_m + stat.deflection_front_m / 3.0, true,
                        fmt::format(fmt::runtime(note), out.rolling_radius_front_m), se_f});
    out.fits.push_back({"tires.undeformed_radius_rear_m",
                        out.rolling_radius_rear_m + stat.deflection_rear_m / 3.0, true,
                        fmt::format(fmt::runtime(note), out.rolling_radius_rear_m), se_r});
    vet(c, 0.0, out.fits);
    for (const FitResult& f : out.fits) have_radius = have_radius && f.fitted;
  } else {
    out.fits.push_back(
        {"tires.undeformed_radius_front_m", 0, false,
         fmt::format("needs {} ticks above {} m/s with |a_x| < {} m/s^2; the "
                     "data have {}",
                     opt.min_ticks, opt.min_speed_mps, opt.steady_accel_mps2, n_steady)});
  }
  return have_radius;
}

}  // namespace tcestd::daemon::calibration
