// The relaxation length sigma of the transient slip (R.1)-(R.2) (docs/equations.md), chosen
// for one axle of the four-wheel fit: the slip regressors of its least-squares model pass
// through the lag (R.2) at each sigma of a grid, and sigma is where the fit's residual is least
// (a profile least squares: the model is linear in every parameter but sigma).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "drives.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"

namespace tcestd::daemon::calibration {

/// Per row, the lagged slip regressor `r - v/w` and the lagged (4.19) regressors a^2 and a of
/// the axle (wheel speed `w` of the row, rolling radius `radius_m`), through (R.2) with
/// relaxation length `sigma_m` over consecutive rows of one log (restarted at a gap of more
/// than 0.1 s or a row whose inputs are not valid). sigma 0 gives the rows' own values.
struct Lagged {
  double slip = 0.0, a2 = 0.0, a = 0.0;
};
std::vector<Lagged> lagged_regressors(const std::vector<Row>& rows, double radius_m, double Row::*w,
                                      double sigma_m);

/// The profile of the residual RMS over sigma and the chosen sigma with its standard error.
struct RelaxationChoice {
  double sigma_m = 0.0;  ///< the chosen sigma (0: the quasi-static law fits best)
  double se_m = -1.0;    ///< its standard error from the profile's curvature (negative: none)
  double rms_at_zero = 0.0, rms = 0.0;  ///< the residual RMS at sigma 0 and at the choice
  std::size_t n = 0;                    ///< ticks of the fit
  bool at_grid_end = false;             ///< the residual still falls at the grid's longest sigma
};

/// `residual(sigma)` returns the fit's residual RMS and its number of ticks at sigma, or
/// nothing when the fit is singular there. The grid is 0, 0.05, ..., `max_m`; the sigmas are
/// compared by the mean square, the minimum refined by the parabola through it and its
/// neighbours, and `n` is the minimum's ticks.
std::optional<RelaxationChoice> choose_relaxation(
    const std::function<std::optional<std::pair<double, std::size_t>>(double)>& residual,
    double max_m, int n_params);

/// The longest relaxation length the profile considers (m): about half a large tire's
/// circumference; tires measure 0.2-0.5 m.
inline constexpr double kMaxRelaxationM = 1.0;

/// Whether calibrate fits sigma for the T_f the configuration publishes, and its torque fits
/// lag the slips by it: for the CTM models. The EKF-UI runs the configured sigma as a design
/// value (the tire's data sheet) over the quasi-static fits: fitted for it, sigma comes out
/// longer than the tires' and does worse on the tuning vehicles (docs/torque.md "The
/// transient tire in the EKF-UI").
bool takes_relaxation(const config::Config& c);

/// The relaxation length of the choice as a fit of `key` (written when determined and below
/// the grid's end; else refused with the reason and the profile). Returns the sigma the fits
/// then run with: the choice, or `configured_m` when refused.
double accept_relaxation(const config::Config& c, const std::string& key,
                         const std::optional<RelaxationChoice>& ch, double configured_m,
                         std::vector<FitResult>& fits);

/// `c` with the relaxation length `sigma_m` on both axles, shared with every stage.
config::Config with_relaxation(config::Config c, double sigma_m);

/// One sigma for both axles, chosen by profile least squares over replays: for each sigma of
/// the grid the drives are replayed with `cc` at that sigma (the speed (R.3) and the torque
/// models take it) and the four-wheel fit run on the replay; the front fit's residual is the
/// profile, of the front model the fit accepts at sigma 0 on the ticks it selects there (the
/// selection by speed would move with sigma). The choice is added to `out.fits` for both
/// axles. False when a replay's ticks differ.
bool choose_relaxation_by_replay(const config::Config& c, const CalibrateOptions& opt, Drives& d,
                                 const config::Config& cc, CalibrateReport& out);

}  // namespace tcestd::daemon::calibration
