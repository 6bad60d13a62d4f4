#include "tcestd/estimators/touchpoint/cam_reference.hpp"

#include <cmath>

namespace tcestd::est {

void CamReference::reset() {
  have_prev_ = false;
  last_ns_ = 0;
  filtered_v_ = anchor_v_ = 0.0;
  stall_s_ = sum_v_ = 0.0;
  n_ = 0;
  stop_sum_v_ = 0.0;
  stops_ = 0;
}

void CamReference::end_stall() {
  // A stall held long enough is one measurement of the stop; a shorter one (a stop touched
  // in passing, a controller that stalls elsewhere in the window) is dropped.
  if (static_cast<double>(n_) * p_.period_s >= p_.min_stall_s - 0.5 * p_.period_s) {
    stop_sum_v_ += sum_v_ / static_cast<double>(n_);
    ++stops_;
  }
  stall_s_ = sum_v_ = 0.0;
  n_ = 0;
}

CamReferenceOutput CamReference::step(const CamReferenceInput& in) {
  CamReferenceOutput out;
  if (!std::isfinite(p_.home_stop_v)) {
    out.health = cam_reference_health::kNoReference;
    return out;
  }
  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(p_.period_s * 1e9));
  const bool ok = in.valid && std::isfinite(in.cam_v) && std::isfinite(in.motor_v);
  const bool contiguous =
      ok && have_prev_ && in.time_ns - last_ns_ > 0 && in.time_ns - last_ns_ < period_ns * 3 / 2;
  if (contiguous) {
    const double alpha =
        p_.filter_tau_s > 0.0 ? 1.0 - std::exp(-p_.period_s / p_.filter_tau_s) : 1.0;
    filtered_v_ += alpha * (in.cam_v - filtered_v_);
  } else {
    filtered_v_ = in.cam_v;
  }
  // The stall: driven towards the stop, the reading in the capture window and steady (the
  // low-passed reading within still_band_v of where the stall began; leaving the band starts
  // a new one, so the slow end of an approach is not averaged with the stop).
  const bool driven = contiguous && in.motor_v <= -p_.stall_voltage_v &&
                      std::fabs(in.cam_v - p_.home_stop_v) <= p_.capture_v;
  if (driven && stall_s_ > 0.0 && std::fabs(filtered_v_ - anchor_v_) > p_.still_band_v) end_stall();
  if (driven) {
    if (stall_s_ == 0.0) anchor_v_ = filtered_v_;
    stall_s_ += p_.period_s;
    if (stall_s_ > p_.settle_s + 0.5 * p_.period_s) {
      sum_v_ += in.cam_v;
      ++n_;
    }
    out.health |= cam_reference_health::kAtStop;
  } else if (stall_s_ > 0.0) {
    end_stall();
  }
  if (ok) last_ns_ = in.time_ns;
  have_prev_ = ok;

  if (stops_ > 0) {
    out.valid = true;
    out.stops = stops_;
    out.stop_v = stop_sum_v_ / static_cast<double>(stops_);
    out.offset_v = out.stop_v - p_.home_stop_v;
    out.health |= cam_reference_health::kMeasured;
    if (std::fabs(out.offset_v) > p_.tolerance_v) out.health |= cam_reference_health::kDrift;
    if (p_.compensate) {
      out.correction_v = out.offset_v;
      out.health |= cam_reference_health::kCompensating;
    }
  }
  return out;
}

}  // namespace tcestd::est
