#include "tcestd/estimators/touchpoint/direct.hpp"

#include <cmath>

namespace tcestd::est {

void DirectDetection::reset() {
  state_ = DirectState::kIdle;
  baseline_ = 0.0;
  baseline_s_ = 0.0;
  side_ = 0;
  x_ = p_.nominal_touchpoint_m;
  last_ = std::numeric_limits<double>::quiet_NaN();
  detections_ = 0;
  misses_ = 0;
  clock_.reset();
}

DirectOutput DirectDetection::step(const DirectInput& in) {
  DirectOutput out;
  const bool usable = in.ball_valid && in.slip_valid && in.vehicle_speed_valid &&
                      std::isfinite(in.ball_m) && std::isfinite(in.ball_velocity_mps) &&
                      std::isfinite(in.slip_rpm) && std::isfinite(in.vehicle_speed_mps) &&
                      in.vehicle_speed_mps > p_.min_vehicle_speed_mps;
  const double lo = p_.nominal_touchpoint_m - p_.window_m;
  const double hi = p_.nominal_touchpoint_m + p_.window_m;
  // Outside the window the clutch is surely open (below) or surely carrying torque (above):
  // learn the slip there. Entering the window from that side starts the search for the
  // change that marks torque onset (engaging) or its end (releasing). Launches from standstill
  // give no wheel-speed signature (the wheels do not turn before the clutch catches, and the
  // ABS reads 0 at a crawl), so the release, at speed, is where such a drive shows it.
  const int side = in.ball_m < lo ? 1 : (in.ball_m > hi ? -1 : 0);
  // The baseline's filter and its time are discretized for the period: after a gap the
  // baseline (and a search that rests on it) restarts from this sample.
  if (usable) {
    const bool gap = clock_.step(in.time_ns) == TickSpacing::kGap;
    if (gap) {
      out.health |= direct_health::kTickGap;
      state_ = DirectState::kIdle;
    }
  } else {
    clock_.reset();
  }
  if (!usable) {
    state_ = DirectState::kIdle;
  } else if (side != 0) {
    if (state_ == DirectState::kSearching) {
      if (side != side_) ++misses_;  // passed the window without a detection
    }
    if (state_ != DirectState::kBaseline || side != side_) {
      baseline_ = in.slip_rpm;
      baseline_s_ = 0.0;
    }
    state_ = DirectState::kBaseline;
    side_ = side;
    const double a = 1.0 - std::exp(-p_.period_s / p_.baseline_tau_s);
    baseline_ += a * (in.slip_rpm - baseline_);
    baseline_s_ += p_.period_s;
  } else if (state_ == DirectState::kBaseline && baseline_s_ >= p_.baseline_tau_s) {
    state_ = DirectState::kSearching;
  } else if (state_ == DirectState::kBaseline) {
    state_ = DirectState::kIdle;  // entered the window without a baseline: skip it
  }
  if (usable && side == 0 && state_ == DirectState::kSearching) {
    // Moving through the window in the direction it was entered, the slip leaves the baseline.
    if (side_ * in.ball_velocity_mps >= p_.min_ball_velocity_mps &&
        std::fabs(in.slip_rpm - baseline_) > p_.slip_drop_rpm) {
      // The ball was at the touchpoint a lag ago.
      last_ = in.ball_m - in.ball_velocity_mps * p_.detection_lag_s;
      x_ = detections_ == 0 ? last_ : x_ + p_.average_gain * (last_ - x_);
      ++detections_;
      out.detected = true;
      state_ = DirectState::kDone;
    }
  }
  out.state = state_;
  out.detections = detections_;
  out.misses = misses_;
  out.last_detection_m = last_;
  out.valid = detections_ > 0;
  out.x_ct_m = x_;
  return out;
}

}  // namespace tcestd::est
