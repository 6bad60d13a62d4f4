// The cam sensor's frame checked against the actuator's home stop (docs/touchpoint.md, "Cam
// sensor drift"). At key-on the actuator's controller drives the cam towards its 0 end stop
// until the motor stalls there (an end-stop learn). The stop is a mechanical reference: the
// sensor reads the same voltage there on every drive unless its output has shifted. This
// estimator recognises the stall from the signals the daemon has (a motor voltage driving
// towards the stop, the cam reading steady, near the configured stop voltage), averages the
// cam reading over it, and compares the mean with the calibration's `home_stop_v`: the
// difference is the sensor's offset, flagged as drift beyond a tolerance.
// It cannot see a change of the sensor's gain, nor anything between the stop and the balls
// (wear moves the physical touchpoint, which is no sensor error); the doc says more.
#pragma once

#include <cstdint>
#include <limits>

namespace tcestd::est {

/// Bits of CamReferenceOutput::health.
namespace cam_reference_health {
inline constexpr std::uint8_t kNoReference = 1u << 0;   ///< home_stop_v not configured: off
inline constexpr std::uint8_t kAtStop = 1u << 1;        ///< a stall at the home stop this tick
inline constexpr std::uint8_t kMeasured = 1u << 2;      ///< the stop measured since reset
inline constexpr std::uint8_t kDrift = 1u << 3;         ///< |offset| above the tolerance
inline constexpr std::uint8_t kCompensating = 1u << 4;  ///< the offset is taken off the reading
}  // namespace cam_reference_health

struct CamReferenceParams {
  /// (V) the cam sensor's reading at the home (0) end stop, from the calibration
  /// (`tcestd calibrate-actuator`); NaN: no reference, the check is off.
  double home_stop_v = std::numeric_limits<double>::quiet_NaN();
  double tolerance_v = 0.05;     ///< (V) |offset| beyond this is drift
  double capture_v = 0.3;        ///< (V) a stall counts within home_stop_v +- this
  double stall_voltage_v = 1.0;  ///< (V) the motor drives towards the stop: u <= -this
  /// (V) still: the low-passed reading stays this close to its value at the stall's start
  double still_band_v = 0.015;
  double filter_tau_s = 0.02;  ///< (s) low-pass of the reading for the still test
  double settle_s = 0.05;      ///< (s) the first part of a stall is not averaged
  double min_stall_s = 0.1;    ///< (s) averaged time a stall needs to count
  bool compensate = false;     ///< the touchpoint stage sees the reading minus the offset
  double period_s = 0.01;      ///< (s) tick period
};

struct CamReferenceInput {
  std::int64_t time_ns = 0;
  double cam_v = 0.0;    ///< (V) cam sensor reading
  double motor_v = 0.0;  ///< (V) motor voltage
  bool valid = false;    ///< both readings valid and finite
};

struct CamReferenceOutput {
  bool valid = false;  ///< offset_v and stop_v measured: at least one stall at the stop counted
  /// (V) estimated sensor offset: the stop's reading minus home_stop_v; NaN until measured.
  double offset_v = std::numeric_limits<double>::quiet_NaN();
  double stop_v = std::numeric_limits<double>::quiet_NaN();  ///< (V) mean reading at the stop
  double correction_v = 0.0;  ///< (V) what the touchpoint stage takes off the cam reading
  std::uint32_t stops = 0;    ///< stalls at the stop measured since reset
  std::uint8_t health = 0;    ///< cam_reference_health
};

class CamReference {
 public:
  using Params = CamReferenceParams;
  explicit CamReference(const Params& p) : p_(p) { reset(); }
  CamReferenceOutput step(const CamReferenceInput& in);
  void reset();
  const Params& params() const { return p_; }

 private:
  void end_stall();

  Params p_;
  bool have_prev_ = false;
  std::int64_t last_ns_ = 0;
  double filtered_v_ = 0.0;  ///< (V) the reading, low-passed
  double anchor_v_ = 0.0;    ///< (V) the low-passed reading at the current stall's start
  double stall_s_ = 0.0;     ///< time in the current stall
  double sum_v_ = 0.0;       ///< readings averaged in the current stall
  std::uint32_t n_ = 0;
  double stop_sum_v_ = 0.0;  ///< mean over every counted stall since reset
  std::uint32_t stops_ = 0;
};

}  // namespace tcestd::est
