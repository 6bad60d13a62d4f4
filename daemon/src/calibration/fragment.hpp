// The configuration fragment `tcestd calibrate` writes: the fitted keys grouped by section,
// each with its note, and the refused ones as comments.
#pragma once

#include <string>

#include "tcestd/daemon/calibrate.hpp"

namespace tcestd::daemon::calibration {

std::string calibration_fragment(const CalibrateOptions& opt, const CalibrateReport& out);

}  // namespace tcestd::daemon::calibration
