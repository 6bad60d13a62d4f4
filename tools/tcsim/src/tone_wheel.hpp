#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "tcestd/tcsim/params.hpp"
#include "tcestd/tcsim/rng.hpp"

namespace tcestd::sim {

// An ABS wheel-speed channel: a tone wheel with pitch errors and once-per-revolution runout
// (both in fractions of a pitch), edge times stamped by a timer, speed by the module's
// AbsSpeedMethod: from the tooth intervals between the last edge of the previous window and
// the last edge of this one, or between the first and last edge inside the window (either
// way the value lags by half the window), then the module's optional low-pass.
class ToneWheel {
 public:
  ToneWheel(const SensorTruth& p, Rng& rng)
      : p_(p),
        teeth_(p.tone_wheel_teeth),
        runout_rad_(p.runout_amplitude * (2.0 * std::numbers::pi / p.tone_wheel_teeth)) {
    pitch_err_.resize(teeth_);
    double mean = 0.0;
    for (double& e : pitch_err_) mean += (e = p.tooth_pitch_error_sd * rng.normal());
    mean /= teeth_;
    for (double& e : pitch_err_) e -= mean;  // the errors close over a revolution
    phase_ = rng.uniform(0.0, 2.0 * std::numbers::pi);
    next_ = boundary(1);
  }

  // Advance to wheel angle `phi` (rad, any sign: the ABS sees only tooth passings).
  void advance(double t0, double dt, double phi, Rng& rng) {
    const double d = std::fabs(phi - prev_phi_);
    const double a0 = abs_angle_, a1 = abs_angle_ + d;
    while (next_ <= a1 && d > 0.0) {
      const double t = t0 + dt * (next_ - a0) / d + p_.edge_jitter_sd_s * rng.normal();
      prev_edge_t_ = last_edge_t_;
      last_edge_t_ = std::floor(t / p_.edge_timer_resolution_s) * p_.edge_timer_resolution_s;
      if (++count_ == 1) first_edge_t_ = last_edge_t_;
      if (count_ == window_count_ + 1) window_first_edge_t_ = last_edge_t_;
      next_ = boundary(count_ + 1);
    }
    abs_angle_ = a1;
    prev_phi_ = phi;
  }

  // The module's speed computation at time t, once per transmitted frame.
  double measure(double t) {
    if (p_.abs_method == AbsSpeedMethod::kCountingWindow)
      count_in_window(t);
    else
      edge_period(t);
    if (p_.abs_filter_tau_s <= 0.0) return est_;
    filtered_ += (est_ - filtered_) * std::min(1.0, (t - filter_t_) / p_.abs_filter_tau_s);
    filter_t_ = t;
    return filtered_;
  }

 private:
  // The edges inside this report's window alone: the teeth between its first and last edge
  // over their time; with one edge in the window, the last tooth interval. Without an edge
  // the speed is at most one pitch over the time since the last edge, and 0 after the
  // zero-speed timeout.
  void count_in_window(double t) {
    const double pitch = 2.0 * std::numbers::pi / teeth_;
    const std::uint64_t k = count_ - window_count_;
    if (k >= 2 && last_edge_t_ > window_first_edge_t_)
      est_ = static_cast<double>(k - 1) * pitch / (last_edge_t_ - window_first_edge_t_);
    else if (k == 1 && count_ >= 2 && last_edge_t_ > prev_edge_t_)
      est_ = pitch / (last_edge_t_ - prev_edge_t_);
    else if (count_ > 0 && t - last_edge_t_ > p_.abs_zero_speed_timeout_s)
      est_ = 0.0;
    else if (count_ > 0)
      est_ = std::min(est_, pitch / std::max(t - last_edge_t_, 1e-6));
    window_count_ = count_;
  }

  void edge_period(double t) {
    const double pitch = 2.0 * std::numbers::pi / teeth_;
    if (calc_count_ == 0 && count_ >= 2 && last_edge_t_ > first_edge_t_) {
      // First window after power-up: the intervals between this window's own edges.
      est_ = static_cast<double>(count_ - 1) * pitch / (last_edge_t_ - first_edge_t_);
    } else if (count_ > calc_count_ && calc_count_ > 0 && last_edge_t_ > calc_edge_t_) {
      est_ = static_cast<double>(count_ - calc_count_) * pitch / (last_edge_t_ - calc_edge_t_);
    } else if (count_ == calc_count_ && count_ > 0) {
      // No edge in this window: the speed is at most one pitch over the time since the last.
      if (t - last_edge_t_ > p_.abs_zero_speed_timeout_s)
        est_ = 0.0;
      else
        est_ = std::min(est_, pitch / std::max(t - last_edge_t_, 1e-6));
    }
    if (count_ > calc_count_) {
      calc_count_ = count_;
      calc_edge_t_ = last_edge_t_;
    }
  }

  double boundary(std::uint64_t n) const {
    const double pitch = 2.0 * std::numbers::pi / teeth_;
    const double theta = static_cast<double>(n) * pitch;
    return theta + pitch_err_[n % teeth_] * pitch + runout_rad_ * std::sin(theta + phase_);
  }

  const SensorTruth& p_;
  int teeth_;
  double runout_rad_;  ///< (rad) the runout's amplitude in wheel angle
  std::vector<double> pitch_err_;
  double phase_ = 0.0;
  double abs_angle_ = 0.0, prev_phi_ = 0.0, next_ = 0.0;
  std::uint64_t count_ = 0, calc_count_ = 0;
  double last_edge_t_ = 0.0, calc_edge_t_ = 0.0, first_edge_t_ = 0.0, est_ = 0.0;
  std::uint64_t window_count_ = 0;          ///< kCountingWindow: edges up to this window's start
  double window_first_edge_t_ = 0.0;        ///< kCountingWindow: this window's first edge
  double prev_edge_t_ = 0.0;                ///< the last edge but one
  double filtered_ = 0.0, filter_t_ = 0.0;  ///< abs_filter_tau_s's state
};

}  // namespace tcestd::sim
