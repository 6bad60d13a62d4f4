// A configuration with fitted values set in it, as the loader would set them, so that a replay
// runs with them.
#pragma once

#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"

namespace tcestd::daemon::calibration {

/// A key of the speed's own stiffness pair of (4.10)-(4.11).
bool speed_pair_key(const std::string& key);

/// `c` with every fitted value of `fits` set in it.
config::Config with_fits(const config::Config& c, const std::vector<FitResult>& fits);

}  // namespace tcestd::daemon::calibration
