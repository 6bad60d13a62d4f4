// `tcestd calibrate` as a list of steps: the drives read and replayed with the design values,
// the rolling radii, then either the fits of one driven axle or the chain of replays and fits
// of both (docs/torque.md, calibration), and the fragment. The steps are in calibration/.
#include "tcestd/daemon/calibrate.hpp"

#include <vector>

#include "calibration/drives.hpp"
#include "calibration/fits.hpp"
#include "calibration/fitted_config.hpp"
#include "calibration/fragment.hpp"
#include "calibration/plausibility.hpp"
#include "calibration/relaxation_fit.hpp"
#include "calibration/validation.hpp"

namespace tcestd::daemon {
namespace {

using calibration::Drives;
using calibration::Row;

// A fit accepted or refused: the values outside their plausible range (or fitted jointly with
// a refused one) refused, and the configuration a replay with the rest runs with.
config::Config vetted(const config::Config& c, double a_ref, std::vector<FitResult>& fits) {
  calibration::vet(c, a_ref, fits);
  return calibration::with_fits(c, fits);
}

// The speed pair first, on the fitted radii: the torque fits then see the speed the replay
// computes with it. Returns the configuration with the radii and the pair.
bool fit_speed_pair_on_radii(const config::Config& c, const CalibrateOptions& opt, Drives& d,
                             CalibrateReport& out, config::Config& cc) {
  const config::Config c1 = calibration::with_fits(c, out.fits);
  config::Config c2 = c1;
  c2.pipeline.speed.stiffness_front_n *= 2.0;
  c2.pipeline.speed.stiffness_rear_n *= 2.0;
  std::vector<Row> v1, v2;
  if (!d.replay(c1, v1) || !d.replay(c2, v2)) return false;
  calibration::fit_speed_pair(c, opt, v1, v2, out.fits);
  cc = vetted(c, 0.0, out.fits);
  return true;
}

// The torque fits run on the replay's own signal chain: a replay with the fitted radii gives
// v (4.11) and the compensated radii, the fit on it; a second replay with that fit's values
// and the fit again, so that the speed the fit saw is the one the replay will compute with
// the values written.
bool fit_torque_chain(const config::Config& c, const CalibrateOptions& opt, Drives& d,
                      CalibrateReport& out, config::Config& cc) {
  const std::vector<FitResult> radii = out.fits;
  std::vector<Row> chain;
  double a_ref = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    if (!d.replay(cc, chain)) return false;
    out.fits = radii;
    calibration::fit_four_wheel(c, opt, chain, out, a_ref);
    cc = vetted(c, a_ref, out.fits);
  }
  return true;
}

// Both axles driven: the speed pair, the torque fits, the EKF-UI's noise, the held-back
// validation. False when the replays of the logs differ in their ticks.
bool calibrate_four_wheel(const config::Config& c, const CalibrateOptions& opt, Drives& d,
                          CalibrateReport& out) {
  config::Config cc;
  if (!fit_speed_pair_on_radii(c, opt, d, out, cc)) return false;
  // The relaxation length (R.1) on replays with the pair; the torque fits then run at it.
  if (!calibration::choose_relaxation_by_replay(c, opt, d, cc, out)) return false;
  // Kept only if it does not make the held-back speed worse (the speed (R.3) takes it).
  if (!calibration::validate_relaxation_speed(cc, opt, d, out)) return false;
  const config::Config c_sigma = calibration::with_fits(c, out.fits);
  config::Config c_fit = c;
  c_fit.pipeline.vehicle.relaxation_length_front_m =
      c_sigma.pipeline.vehicle.relaxation_length_front_m;
  c_fit.pipeline.vehicle.relaxation_length_rear_m =
      c_sigma.pipeline.vehicle.relaxation_length_rear_m;
  est::share_vehicle(c_fit.pipeline);
  cc = vetted(c, 0.0, out.fits);
  if (!fit_torque_chain(c_fit, opt, d, out, cc)) return false;
  if (c.pipeline.torque.model == est::TorqueModel::kEkfUi) {
    if (!calibration::choose_ekf_noise(cc, d, out.fits)) return false;
    cc = calibration::with_fits(c, out.fits);
  }
  return calibration::validate_held_back(cc, opt, d, out);
}

}  // namespace

int run_calibrate(const config::Config& c, const CalibrateOptions& opt, CalibrateReport& out,
                  std::string& error) {
  Drives d;
  if (!calibration::read_drives(c, opt, d, error)) return 1;
  out.ticks = d.n_fit_rows;
  out.span_s = d.span_s;
  const bool have_radius = calibration::fit_radii(c, opt, d.rows, out);
  if (!opt.four_wheel) {
    calibration::fit_single_axle(c, opt, d.rows, have_radius, d.torque_ref.has_value(), out);
  } else if (!have_radius) {
    out.fits.push_back(
        {"tires.longitudinal_stiffness_front_n", 0, false, "needs the rolling radius first"});
  } else if (!calibrate_four_wheel(c, opt, d, out)) {
    error = "calibrate: the replays of the logs differ in their ticks";
    return 1;
  }
  out.fragment = calibration::calibration_fragment(opt, out);
  return 0;
}

}  // namespace tcestd::daemon
