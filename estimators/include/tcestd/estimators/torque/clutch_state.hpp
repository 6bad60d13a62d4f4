// Clutch state from the propeller-shaft slip speed, eqs. (4.20)-(4.21), Fig. 4.3.
#pragma once

#include <cstdint>
#include <limits>

#include "tcestd/estimators/torque/vehicle_params.hpp"

namespace tcestd::est {

enum class ClutchState : std::uint8_t { kUnknown = 0, kOpen = 1, kOvertaken = 2, kSlip = 3 };

struct ClutchStateParams {
  VehicleParams vehicle;            ///< i_fd, i_rd of (4.20)
  double slip_threshold_rpm = 5.0;  ///< (rpm) Delta_0 of (4.21)
  double hysteresis_rpm = 1.0;      ///< (rpm) half-width of the band around Delta_0; assumed
  /// (V) cam sensor voltage at the touchpoint; below it the clutch is open (Fig. 4.3 step 1)
  /// while there is no estimated touchpoint to follow (or following is off).
  /// Assumed: the nominal touchpoint in cam-sensor volts as Table 2.2 reports it.
  double open_below_cam_v = 2.30;
  /// The open threshold follows the estimated touchpoint: open below x_ct_v - open_margin_v.
  bool open_follows_touchpoint = true;
  /// (V) how far below the estimated touchpoint's cam volts the clutch counts as open: about
  /// three SDs of a converged estimate (5 um, docs/touchpoint.md) through the cam's slope.
  double open_margin_v = 0.02;
};

struct ClutchStateInput {
  double w_f_radps = 0.0;
  double w_r_radps = 0.0;
  double cam_v = 0.0;
  bool cam_valid = false;
  /// (V) the estimated touchpoint in cam-sensor volts the threshold follows (the previous
  /// tick's: the touchpoint stage runs after this one); NaN: none, open_below_cam_v is used.
  double touchpoint_cam_v = std::numeric_limits<double>::quiet_NaN();
};

struct ClutchStateOutput {
  ClutchState state = ClutchState::kUnknown;
  double slip_rpm = 0.0;            ///< Delta rpm of (4.20), propeller-shaft side, rear minus front
  double open_below_cam_v = 0.0;    ///< (V) the open threshold used at this tick
  bool follows_touchpoint = false;  ///< that threshold came from the estimated touchpoint
  bool valid = false;               ///< slip_rpm finite and the state known (not kUnknown)
};

class ClutchStateDetector {
 public:
  using Params = ClutchStateParams;
  explicit ClutchStateDetector(const Params& p) : p_(p) {}
  ClutchStateOutput step(const ClutchStateInput& in);
  void reset() { slipping_ = false; }
  const Params& params() const { return p_; }

 private:
  Params p_;
  bool slipping_ = false;  ///< hysteresis memory
};

}  // namespace tcestd::est
