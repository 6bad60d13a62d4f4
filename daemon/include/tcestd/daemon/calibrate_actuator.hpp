// `tcestd calibrate-actuator`: the clutch actuator's load stiffness K and d (2.16)-(2.19)
// identified from the motor voltage and cam position on CAN, on a bench-like drive (vehicle at
// rest, clutch stepped to several loads). The fit itself is est::ActuatorIdentifier.
#pragma once

#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/estimators/touchpoint/identify.hpp"

namespace tcestd::daemon {

struct CalibrateActuatorReport {
  est::ActuatorIdentifyResult fit;
  std::uint64_t ticks = 0;
  std::string fragment;  ///< the fitted key as a configuration fragment (YAML), or a refusal
};

/// Returns 0, or 1 with `error` set (unreadable log, missing actuator roles).
/// `operating_theta2_rad` finite: K is the tangent of a quadratic fit at that cam angle (the
/// angle where the trigger fires on the vehicle's drives); NaN: a straight line.
int run_calibrate_actuator(const config::Config& c, const std::vector<std::string>& logs,
                           double operating_theta2_rad, CalibrateActuatorReport& out,
                           std::string& error);

}  // namespace tcestd::daemon
