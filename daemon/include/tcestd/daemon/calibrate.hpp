// `tcestd calibrate`: least-squares fits of the parameters the dissertation calls "to be
// calibrated", from logs that carry a reference signal: the car's own speed, a torque sensor
// channel, or the car's own wheel-torque estimate. A parameter the data do not excite is
// refused, with the reason, rather than fitted to noise.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"

namespace tcestd::daemon {

struct CalibrateOptions {
  std::vector<std::string> logs;
  std::string speed_ref;   ///< "Message.Signal" of a vehicle speed in the configuration's DBCs
  std::string torque_ref;  ///< "Message.Signal" of the driven axle's torque ("" = none)
  bool torque_at_wheels = true;  ///< the torque reference is at the wheels (else at the shaft)
  bool driven_front = true;      ///< which axle carries the drive torque
  /// Both axles driven through the transfer case (--driven both): torque_ref is the front
  /// propeller-shaft torque, the rear torque T_to - T_f (docs/torque.md, calibration).
  bool four_wheel = false;
  double free_rolling_torque_nm = 10.0;   ///< (N m) |T_f| below this: the front rolls free
  std::size_t smoothing_half_ticks = 15;  ///< zero-phase moving average +-this (4WD fits)
  // Selection of the data (defaults as docs/real-vehicles.md explains).
  double min_speed_mps = 3.0;         ///< below this the slip ratio (4.3) is meaningless
  double steady_accel_mps2 = 0.3;     ///< |a_x| below this: near free rolling, for the radii
  double accel_threshold_mps2 = 0.1;  ///< a_x above this: "accelerating" of (4.18)
  double min_accel_span_mps2 = 0.5;   ///< spread of a_x needed to identify (4.19)'s n_i1
  std::size_t min_ticks = 100;
  /// Held-back validation (docs/torque.md, calibration): this fraction of the ticks, at the
  /// end of the last log, is left out of the fits and the published T_f scored on it. 0 =
  /// none; ignored when validation_log is given (then every tick of `logs` is fitted).
  double hold_back = 0.25;
  std::string validation_log;  ///< a second drive to score the fit on ("" = hold back)
  /// A calibration whose held-back T_f error (N m RMS) exceeds this many times its error on
  /// the fitted ticks, or the design values' error on the held-back ticks, is refused.
  double max_held_back_ratio = 2.0;
};

/// One fitted (or refused) parameter.
struct FitResult {
  std::string key;  ///< configuration key, e.g. "tires.undeformed_radius_front_m"
  double value = 0.0;
  bool fitted = false;
  std::string note;  ///< what it was fitted from and how well, or why it was refused
  double se = -1.0;  ///< standard error of the estimate (negative: not estimated)
  std::string text =
      {};  ///< a choice rather than a number (an input model): written in place of value
};

/// The published T_f scored against the torque reference over the ticks the pipeline calls
/// accelerating with the clutch engaged and |T_ref| >= 20 N m: the RMS error (AMSE, 5.32)
/// and the relative RMSE (4.30).
struct TorqueScore {
  std::size_t ticks = 0;
  double rms_nm = 0.0;
  double rmse_pct = 0.0;
};

/// Held-back validation: the fitted ticks and the held-back ones replayed with the fitted
/// values, and the held-back ones with the design values (the configuration given).
struct Validation {
  bool done = false;
  std::string what;  ///< which ticks were held back
  TorqueScore fitted, held_back, held_back_design;
  bool refused = false;
  std::string note;  ///< the figures, and why the calibration was refused if it was
  /// The held-back speed at the fitted relaxation length and at sigma 0, and why sigma was
  /// refused if it was ("" when no sigma is fitted).
  std::string speed;
};

struct CalibrateReport {
  std::vector<FitResult> fits;
  std::uint64_t ticks = 0;
  double span_s = 0.0;
  double rolling_radius_front_m = 0.0;
  double rolling_radius_rear_m = 0.0;
  double radius_residual_pct = 0.0;  ///< RMS of (r w - v_ref) / v_ref over the radius ticks
  /// v_ref / (mean wheel speed as the car sends it), when the wheel speeds are linear
  /// speeds (0 otherwise): a speedometer offset shows here.
  double speed_ref_over_wheel_speed = 0.0;
  Validation validation;
  std::string fragment;  ///< the fitted values as a configuration fragment (YAML)
};

/// Run the fits. Returns 0, or 1 with `error` set (unreadable log, unknown reference).
int run_calibrate(const config::Config& c, const CalibrateOptions& opt, CalibrateReport& out,
                  std::string& error);

}  // namespace tcestd::daemon
