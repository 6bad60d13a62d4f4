// `tcestd calibrate-actuator`: the clutch actuator's spring (the load stiffness K and d of
// (2.16)) and the ball-ramp friction levels of (2.32)-(2.33), fitted apart from the engaging and
// back-driven samples of a bench-like drive (vehicle at rest, clutch stepped to several
// loads), from the motor voltage and cam position on CAN. The fit itself is
// est::ActuatorIdentifier; this checks each value against its design value and the bench
// touchpoint against x_c0, and writes the fragment (docs/touchpoint.md).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/estimators/touchpoint/cam_reference.hpp"
#include "tcestd/estimators/touchpoint/identify.hpp"

namespace tcestd::daemon {

struct CalibrateActuatorReport {
  est::ActuatorIdentifyResult fit;            ///< the fit the fragment is made of
  est::ActuatorIdentifyResult one_direction;  ///< back-driven samples alone, for comparison
  /// the fit with the constant level free, when that level was refused and held (else empty)
  est::ActuatorIdentifyResult unconstrained;
  std::uint64_t ticks = 0;
  /// (N m/rad) the spring's K at the operating angle by virtual work through the configured
  /// cam, ball ramp and reduction (2.12)-(2.16), mean of the two directions with the configured
  /// efficiency (docs/touchpoint.md)
  double design_k_nm_per_rad = 0.0;
  /// (V) the cam reading at the home (0) end stop, averaged over the bench's end-stop learns
  /// (est::CamReference); NaN when the bench run never stalls there.
  double home_stop_v = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t home_stops = 0;  ///< stalls at the home stop measured
  std::string refused;           ///< why the fit was refused (empty: accepted)
  std::string fragment;  ///< the fitted keys as a configuration fragment (YAML), or a refusal
};

struct CalibrateActuatorOptions {
  /// (rad) cam angle at which K and d are given (the tangent of 2.16); NaN: the median cam
  /// angle of the bench samples, printed as `operating_cam_rad`.
  double operating_theta2_rad = std::numeric_limits<double>::quiet_NaN();
  /// A quadratic in x_b and its tangent there (default); false: a straight line.
  bool quadratic = true;
  /// Spring and friction apart from both directions (default); false: the back-driven samples
  /// alone, K with the release friction in it and no friction levels (`--no-friction`).
  bool with_friction = true;
};

/// Returns 0, or 1 with `error` set (unreadable log, missing actuator roles).
int run_calibrate_actuator(const config::Config& c, const std::vector<std::string>& logs,
                           const CalibrateActuatorOptions& opt, CalibrateActuatorReport& out,
                           std::string& error);

}  // namespace tcestd::daemon
