// The production "direct detection" touchpoint (1.2.2): when the ball passes the touchpoint
// the clutch starts to carry torque to the front axle, which shows as a change in the wheel
// speeds. Each engagement, the detector learns the slip speed (rear minus front propeller
// shaft, 4.20) while the ball is well below the touchpoint, and takes the ball position at
// the moment the slip has left that baseline by a threshold as that engagement's
// touchpoint; a detection lag (the wheel speeds answer the torque late) is compensated by the
// ball velocity times a configured lag. Successive detections are averaged exponentially.
// The same is done on release: slip learned while the ball is well beyond the touchpoint, the
// detection where the slip leaves it as the torque ends (launches from standstill show nothing
// in the wheel speeds on the way in).
// It is a baseline, kept as simple as the text describes it; docs/touchpoint.md says more.
#pragma once

#include <cstdint>
#include <limits>

#include "tcestd/estimators/tick_clock.hpp"

namespace tcestd::est {

struct DirectParams {
  double nominal_touchpoint_m = 1.5e-3;   ///< (m) x_c0, the start value and window centre
  double window_m = 0.3e-3;               ///< (m) search from x_c0 - window to x_c0 + window;
                                          ///< below the controller's open pre-position gap
  double baseline_tau_s = 0.2;            ///< (s) filter of the slip baseline below the window
  double slip_drop_rpm = 1.0;             ///< (rpm) |slip - baseline| that marks torque onset
                                          ///< or its end; assumed
  double min_ball_velocity_mps = 1.0e-4;  ///< (m/s) only while the ball moves through the
                                          ///< window in the direction it entered
  double min_vehicle_speed_mps = 2.0;     ///< (m/s) detections need wheel speeds that mean it
  double detection_lag_s = 0.0;           ///< (s) wheel-speed response lag compensated
  double average_gain = 0.3;              ///< (1) x <- x + gain (detection - x), in (0, 1]
  double period_s = 0.01;                 ///< (s) tick period
};

struct DirectInput {
  std::int64_t time_ns = 0;  ///< tick time: the baseline filter needs one period between steps
  double ball_m = 0.0;
  double ball_velocity_mps = 0.0;
  bool ball_valid = false;
  double slip_rpm = 0.0;
  bool slip_valid = false;
  double vehicle_speed_mps = 0.0;
  bool vehicle_speed_valid = false;
};

enum class DirectState : std::uint8_t { kIdle, kBaseline, kSearching, kDone };

/// Bits of DirectOutput::health.
namespace direct_health {
/// Not one period since the last usable step (docs/touchpoint.md "Ticks and gaps"): the
/// baseline and a search restarted from this sample.
inline constexpr std::uint8_t kTickGap = 1u << 0;
}  // namespace direct_health

struct DirectOutput {
  double x_ct_m = std::numeric_limits<double>::quiet_NaN();
  double last_detection_m = std::numeric_limits<double>::quiet_NaN();
  DirectState state = DirectState::kIdle;
  std::uint32_t detections = 0;
  std::uint32_t misses = 0;  ///< engagements that passed the window without a detection
  bool detected = false;     ///< a detection this tick
  bool valid = false;        ///< at least one detection since reset
  std::uint8_t health = 0;   ///< direct_health
};

class DirectDetection {
 public:
  using Params = DirectParams;
  explicit DirectDetection(const Params& p) : p_(p), clock_(p.period_s) { reset(); }
  DirectOutput step(const DirectInput& in);
  void reset();
  const Params& params() const { return p_; }

 private:
  Params p_;
  DirectState state_ = DirectState::kIdle;
  double baseline_ = 0.0;
  double baseline_s_ = 0.0;
  int side_ = 0;  ///< +1 baseline learned below the window (engaging), -1 above (releasing)
  double x_ = 0.0;
  double last_ = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t detections_ = 0;
  std::uint32_t misses_ = 0;
  TickClock clock_;  ///< the last usable step's time, against period_s
};

}  // namespace tcestd::est
