// Held-back validation (docs/torque.md, calibration): the published T_f with the values a
// calibration writes and with the design values, on the ticks no fit saw.
#pragma once

#include <string>
#include <vector>

#include "drives.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"

namespace tcestd::daemon::calibration {

/// Per row, whether it is inside a gear change's window: from 0.1 s before to 0.5 s after a
/// tick whose gear input differs from the last valid one before it in the same log (ticks
/// without a valid gear pass over), edges included, in the log's integer ns. The window is
/// tools/compare-truth's (docs/results.md, "Across the vehicle family"), on the gear input in
/// place of the truth's gear; the T_f scores leave it out.
std::vector<char> gear_change_window(const std::vector<Row>& rows);

/// The published speed (4.11) against the reference speed (--speed-ref, the reference of the
/// radii and the speed pair) on the held-back ticks with every input valid and the reference
/// at least `min_speed_mps`; the published speed is the row's v_est (at the wheel speeds'
/// time) plus `wheel_speed_lag_s` a_x.
struct SpeedScore {
  double rms_mps = 0.0;
  std::size_t ticks = 0;
};
SpeedScore held_back_speed(const std::vector<Row>& rows, double wheel_speed_lag_s,
                           double min_speed_mps);

/// The relaxation length is refused when its held-back speed error is more than this
/// fraction above sigma 0's (docs/torque.md, the calibration of sigma).
inline constexpr double kMaxSpeedWorsening = 0.10;

/// Why the relaxation length `sigma_m` is refused by the held-back speed, its error
/// `at_sigma` against `at_zero` at sigma 0 (empty: kept).
std::string relaxation_speed_refusal(const SpeedScore& at_sigma, const SpeedScore& at_zero,
                                     double sigma_m);

/// The held-back speed replayed with `cc` (the radii and the speed pair written) at the
/// relaxation length the profile chose and at sigma 0, into out.validation.speed; the
/// relaxation lengths refused when the chosen one makes it worse (relaxation_speed_refusal).
/// Nothing to do when no sigma is fitted. False when a replay's ticks differ.
bool validate_relaxation_speed(const config::Config& cc, const CalibrateOptions& opt, Drives& d,
                               CalibrateReport& out);

/// Score the replay with configuration `cc` (the values written) on the held-back ticks into
/// out.validation, and refuse the torque calibration when it does not carry to them. False
/// when the replay's ticks differ from the design replay's.
bool validate_held_back(const config::Config& cc, const CalibrateOptions& opt, Drives& d,
                        CalibrateReport& out);

}  // namespace tcestd::daemon::calibration
