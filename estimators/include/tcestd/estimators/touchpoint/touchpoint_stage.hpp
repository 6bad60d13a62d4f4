// The touchpoint stage of the pipeline: cam volts to angles and ball position, the ball
// velocity, the trigger of Table 2.1, and the scheme the configuration selects: the adaptive
// estimator (Ch. 2, default), deadbeat adaptive backstepping (Ch. 3, estimation only), or
// the production direct detection (1.2.2).
#pragma once

#include <cstdint>
#include <limits>

#include "tcestd/estimators/inputs.hpp"
#include "tcestd/estimators/tick_clock.hpp"
#include "tcestd/estimators/touchpoint/adaptive.hpp"
#include "tcestd/estimators/touchpoint/backstepping.hpp"
#include "tcestd/estimators/touchpoint/direct.hpp"
#include "tcestd/estimators/touchpoint/trigger.hpp"

namespace tcestd::est {

enum class TouchpointScheme : std::uint8_t { kAdaptive, kBackstepping, kDirect, kOff };

/// Bits of TouchpointStageOutput::health (and Outputs::touchpoint_health).
namespace touchpoint_health {
inline constexpr std::uint8_t kActive = 1u << 0;         ///< trigger active: estimating now
inline constexpr std::uint8_t kHeld = 1u << 1;           ///< valid estimate, held (not estimating)
inline constexpr std::uint8_t kConverged = 1u << 2;      ///< the estimator reports convergence
inline constexpr std::uint8_t kAtBound = 1u << 3;        ///< the projection clipped the estimate
inline constexpr std::uint8_t kRejectedInput = 1u << 4;  ///< actuator inputs invalid this tick
/// No convergence since reset: x_ct is the prior (docs/touchpoint.md "Outputs"), the
/// scheme's value until it first converges, with the scheme's SD.
inline constexpr std::uint8_t kPrior = 1u << 5;
/// The actuator's signals are valid but this tick is not one period after the last valid one
/// (docs/touchpoint.md "Ticks and gaps"): nothing is estimated from it (kRejectedInput too), the
/// filters restart at the next tick.
inline constexpr std::uint8_t kGap = 1u << 6;
}  // namespace touchpoint_health

/// Bits of TouchpointStageOutput::command_health (control mode, docs/touchpoint.md).
namespace command_health {
inline constexpr std::uint8_t kIssued = 1u << 0;         ///< a voltage command was computed
inline constexpr std::uint8_t kSaturated = 1u << 1;      ///< clipped to the supply voltage
inline constexpr std::uint8_t kActuatorStale = 1u << 2;  ///< refused: cam or voltage stale
inline constexpr std::uint8_t kRequestStale = 1u << 3;   ///< refused: no fresh position request
inline constexpr std::uint8_t kNotFinite = 1u << 4;      ///< refused: the law gave no finite value
inline constexpr std::uint8_t kAdapting = 1u << 5;       ///< the estimate adapted this tick
}  // namespace command_health

struct TouchpointParams {
  TouchpointScheme scheme = TouchpointScheme::kAdaptive;
  ActuatorParams actuator;          ///< from the `actuator:` section
  BallRampFrictionParams friction;  ///< used by the adaptive and backstepping schemes
  TriggerParams trigger;            ///< Table 2.1
  AdaptiveParams adaptive;          ///< its actuator, friction, period and bounds are set from here
  BacksteppingParams backstepping;
  DirectParams direct;
  double period_s = 0.01;            ///< (s) tick period
  double touchpoint_min_m = 1.0e-3;  ///< (m) projection bounds of both schemes; assumed
  double touchpoint_max_m = 2.5e-3;  ///< (m)
  double initial_touchpoint_m = std::numeric_limits<double>::quiet_NaN();  ///< (m) NaN: x_c0
  double velocity_filter_tau_s = 0.05;  ///< (s) low-pass of the ball velocity derivative
  /// Control mode (bench/HIL, Ch. 3): the backstepping scheme also computes the motor voltage
  /// command of (3.15)-(3.16) that tracks the clutch position request. Off: estimation only,
  /// beside the vehicle's own controller.
  bool control = false;
};

struct TouchpointStageInput {
  std::int64_t time_ns = 0;
  Sample motor_voltage;
  Sample cam_position;  ///< volts
  Sample motor_brake;
  bool motor_brake_configured = false;
  Sample steering_angle;
  bool steering_configured = false;
  Sample brake_switch;
  bool brake_configured = false;
  double vehicle_speed_mps = 0.0;
  bool vehicle_speed_valid = false;
  double slip_rpm = 0.0;
  bool slip_valid = false;
  Sample position_request;  ///< (m) desired ball position; control mode only
};

struct TouchpointStageOutput {
  double x_ct_m = std::numeric_limits<double>::quiet_NaN();
  double x_0_m = std::numeric_limits<double>::quiet_NaN();
  double x_ct_v = std::numeric_limits<double>::quiet_NaN();  ///< in cam-sensor volts
  double sd_m = std::numeric_limits<double>::quiet_NaN();    ///< SD of x_ct_m (NaN: direct)
  double ball_m = std::numeric_limits<double>::quiet_NaN();
  double ball_velocity_mps = std::numeric_limits<double>::quiet_NaN();
  std::uint16_t trigger_conditions = 0;  ///< trigger_condition bits that hold
  std::uint8_t health = 0;               ///< touchpoint_health
  bool valid = false;                    ///< x_ct is published: an estimate, or the prior (kPrior)
  // Control mode: the command for the next period, NaN when refused or off.
  double command_v = std::numeric_limits<double>::quiet_NaN();
  std::uint8_t command_health = 0;  ///< command_health
};

class TouchpointStage {
 public:
  using Params = TouchpointParams;
  explicit TouchpointStage(const Params& p);
  TouchpointStageOutput step(const TouchpointStageInput& in);
  void reset();
  const Params& params() const { return p_; }

  /// The adaptive scheme's learned state (the other schemes have none in the file).
  AdaptiveTouchpoint::LearnedState learned_state() const { return adaptive_.learned_state(); }
  bool set_learned_state(const AdaptiveTouchpoint::LearnedState& s) {
    return p_.scheme == TouchpointScheme::kAdaptive && adaptive_.set_learned_state(s);
  }
  /// The backstepping scheme's (used when it is the configured scheme).
  DeadbeatBackstepping::LearnedState backstepping_learned_state() const {
    return backstepping_.learned_state();
  }
  bool set_backstepping_learned_state(const DeadbeatBackstepping::LearnedState& s) {
    return p_.scheme == TouchpointScheme::kBackstepping && backstepping_.set_learned_state(s);
  }

  /// The parameters each estimator is built from (shared fields copied in).
  static AdaptiveParams adaptive_params(const Params& p);
  static BacksteppingParams backstepping_params(const Params& p);
  static DirectParams direct_params(const Params& p);
  /// (m) where the schemes start: initial_touchpoint_m, else x_c0.
  static double start_touchpoint_m(const Params& p);

 private:
  void control_step(const TouchpointStageInput& in, double theta1, bool inputs_ok, bool adapted,
                    TouchpointStageOutput& out);

  Params p_;
  ActuatorModel model_;
  TouchpointTrigger trigger_;
  AdaptiveTouchpoint adaptive_;
  DeadbeatBackstepping backstepping_;
  DirectDetection direct_;
  double vel_alpha_ = 1.0;
  double ball_prev_ = 0.0;
  double ball_vel_ = 0.0;
  double theta1_prev_ = 0.0;  ///< motor angle of the last tick (control mode's x_2)
  TickClock clock_;           ///< the last tick with valid actuator signals

  double estimate_m_ = 0.0;  ///< (m) the scheme's x_ct of the last tick (release-slip trigger)
};

}  // namespace tcestd::est
