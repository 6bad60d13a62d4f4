// The fits of `tcestd calibrate`, each adding its fitted and refused values to the report.
#pragma once

#include <vector>

#include "drives.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"

namespace tcestd::daemon::calibration {

/// The rolling radii from the reference speed over near-steady ticks (radius_fit.cpp).
/// Returns whether both are fitted and plausible.
bool fit_radii(const config::Config& c, const CalibrateOptions& opt, const std::vector<Row>& rows,
               CalibrateReport& out);

/// One driven axle: the undriven axle's (4.19) compensation and the driven axle's stiffness
/// with its compensation (single_axle_fits.cpp).
void fit_single_axle(const config::Config& c, const CalibrateOptions& opt,
                     const std::vector<Row>& rows, bool have_radius, bool have_torque_ref,
                     CalibrateReport& out);

/// The speed's stiffness pair of (4.10)-(4.11) and the wheel speeds' delay, from two replays:
/// `v1` at the configuration's pair, `v2` at twice it (speed_pair_fit.cpp).
void fit_speed_pair(const config::Config& c, const CalibrateOptions& opt,
                    const std::vector<Row>& v1, const std::vector<Row>& v2,
                    std::vector<FitResult>& fits);

/// The front fit's residuals for the relaxation length's profile (relaxation_fit.hpp): the
/// accepted fit's wheel-torque residual RMS (0 when C_f is refused), which of the two front
/// models it is, the mean square of each model whether accepted or not (negative: singular),
/// and the ticks of the rows the fit ran on.
struct FrontResidual {
  double rms_nm = 0.0;
  std::size_t n = 0;
  bool full = false;  ///< the accepted fit is [C_f, C n1, C n2, C n3] (else [C_f, C n3])
  double ms_full = -1.0, ms_offset = -1.0;  ///< (N m)^2 of [C_f, C n1, C n2, C n3], [C_f, C n3]
  std::vector<char> ticks;                  ///< per row, whether the fit ran on it
};

/// Both axles driven through the transfer case: the stiffnesses, (4.19), the torque scale and
/// the EKF-UI noise from what the fits leave (four_wheel_fit.cpp), with the slips through the
/// transient slip (R.2) at the relaxation lengths of `c` (those the rows were replayed with).
/// `a_ref_out` is the acceleration (4.19) is checked at; `front_residual`, when given, gets the
/// front fit's residual. `ticks`, when given, are the ticks the fits run on (those of another
/// replay's FrontResidual) in place of the fit's own selection by speed and acceleration, so
/// that fits on replays whose speeds differ compare on one tick set.
void fit_four_wheel(const config::Config& c, const CalibrateOptions& opt,
                    const std::vector<Row>& raw, CalibrateReport& out, double& a_ref_out,
                    FrontResidual* front_residual = nullptr,
                    const std::vector<char>* ticks = nullptr);

/// The EKF-UI's noise chosen on the replays of the drives with configuration `cc` against the
/// torque reference (ekf_noise_choice.cpp). False when a replay's ticks differ.
bool choose_ekf_noise(const config::Config& cc, Drives& d, std::vector<FitResult>& fits);

}  // namespace tcestd::daemon::calibration
