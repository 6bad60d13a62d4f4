#include "tcestd/estimators/torque/clutch_state.hpp"

#include <cmath>
#include <numbers>

namespace tcestd::est {

ClutchStateOutput ClutchStateDetector::step(const ClutchStateInput& in) {
  ClutchStateOutput out;
  // The open threshold of Fig. 4.3 step 1. The touchpoint moves with wear and temperature, so
  // it is the estimated touchpoint less a margin when there is an estimate, the configured
  // fixed voltage otherwise.
  out.follows_touchpoint = p_.open_follows_touchpoint && std::isfinite(in.touchpoint_cam_v);
  out.open_below_cam_v =
      out.follows_touchpoint ? in.touchpoint_cam_v - p_.open_margin_v : p_.open_below_cam_v;
  // eq. (4.20): propeller-shaft speed difference, converted from rad/s to rpm.
  constexpr double kRadpsToRpm = 60.0 / (2.0 * std::numbers::pi);
  out.slip_rpm =
      (in.w_r_radps * p_.vehicle.rear_diff_ratio - in.w_f_radps * p_.vehicle.front_diff_ratio) *
      kRadpsToRpm;
  if (!std::isfinite(out.slip_rpm)) {
    out.state = ClutchState::kUnknown;
    return out;
  }
  // Fig. 4.3 step 1: an actuator below the touchpoint cannot transmit torque.
  out.valid = true;
  if (in.cam_valid && in.cam_v < out.open_below_cam_v) {
    slipping_ = false;
    out.state = ClutchState::kOpen;
    return out;
  }
  // eq. (4.21) with a hysteresis band so wheel-speed noise at Delta_0 does not chatter.
  const double mag = std::fabs(out.slip_rpm);
  if (slipping_) {
    if (mag < p_.slip_threshold_rpm - p_.hysteresis_rpm) slipping_ = false;
  } else {
    if (mag > p_.slip_threshold_rpm + p_.hysteresis_rpm) slipping_ = true;
  }
  out.state = slipping_ ? ClutchState::kSlip : ClutchState::kOvertaken;
  return out;
}

}  // namespace tcestd::est
