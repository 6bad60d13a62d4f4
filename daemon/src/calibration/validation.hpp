// Held-back validation (docs/torque.md, calibration): the published T_f with the values a
// calibration writes and with the design values, on the ticks no fit saw.
#pragma once

#include "drives.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"

namespace tcestd::daemon::calibration {

/// Score the replay with configuration `cc` (the values written) on the held-back ticks into
/// out.validation, and refuse the torque calibration when it does not carry to them. False
/// when the replay's ticks differ from the design replay's.
bool validate_held_back(const config::Config& cc, const CalibrateOptions& opt, Drives& d,
                        CalibrateReport& out);

}  // namespace tcestd::daemon::calibration
