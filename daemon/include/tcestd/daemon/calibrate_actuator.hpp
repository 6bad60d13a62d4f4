// `tcestd calibrate-actuator`: the clutch actuator's load stiffness K and d (2.16)-(2.19)
// identified from the motor voltage and cam position on CAN, on a bench-like drive (vehicle at
// rest, clutch stepped to several loads). The fit itself is est::ActuatorIdentifier.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/estimators/touchpoint/identify.hpp"

namespace tcestd::daemon {

struct CalibrateActuatorReport {
  est::ActuatorIdentifyResult fit;
  std::uint64_t ticks = 0;
  int passes = 0;        ///< fits made (1, or 3 with the friction taken out)
  std::string fragment;  ///< the fitted key as a configuration fragment (YAML), or a refusal
};

struct CalibrateActuatorOptions {
  /// (rad) cam angle at which K and d are given (the tangent of 2.16); NaN: the median cam
  /// angle of the bench samples, printed as `operating_cam_rad`.
  double operating_theta2_rad = std::numeric_limits<double>::quiet_NaN();
  /// A quadratic in x_b and its tangent there (default); false: a straight line.
  bool quadratic = true;
  /// Take the configured friction model's torque (2.28) out of the load before fitting.
  bool with_friction = true;
};

/// Returns 0, or 1 with `error` set (unreadable log, missing actuator roles).
int run_calibrate_actuator(const config::Config& c, const std::vector<std::string>& logs,
                           const CalibrateActuatorOptions& opt, CalibrateActuatorReport& out,
                           std::string& error);

}  // namespace tcestd::daemon
