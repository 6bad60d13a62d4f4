// The transfer-case clutch actuator as a plant (Chapter 2, Fig. 2.2), and the production-like
// position controller that drives it from a clutch-torque request.
//
// The plant keeps what the estimators' linear model (2.19) leaves out: the cubic cam (3.3),
// a clutch spring that stiffens near the touchpoint, a return spring, efficiencies that depend
// on the direction of power flow, ball-ramp friction with real stiction (GKF, 2.32; the MGKF
// of 2.33 is the estimator's reading of it), the H-bridge's saturation and the motor brake.
#pragma once

#include <cstdint>

#include "tcestd/tcsim/params.hpp"

namespace tcestd::sim {

struct ActuatorState {
  double current_a = 0.0;   ///< i of (2.1)
  double theta1_rad = 0.0;  ///< motor angle
  double omega1_radps = 0.0;
  bool brake_engaged = false;
  bool stuck = false;  ///< ball ramp held by stiction this step
};

class ClutchActuator {
 public:
  explicit ClutchActuator(const ActuatorTruth& p);

  /// One step of dt: `u_cmd` volts (saturated here), `brake` the motor-brake command.
  void step(double dt, double u_cmd, bool brake);

  /// Set the cam angle at rest (scenario start); current and speed zero.
  void set_theta2(double theta2_rad);

  // Touchpoint drift (2.8): x_ct = x_c0 + x_0.
  void set_clutch_temperature(double temp_c) { temp_c_ = temp_c; }
  void add_slip_energy(double joules);
  void add_wear(double metres) { wear_m_ += metres; }

  double theta2() const { return s_.theta1_rad / p_.reduction_ratio; }
  double cam_stroke() const;     ///< s = g(theta_2), eq. (3.3)
  double ball_position() const;  ///< x_b of (2.7)
  double touchpoint() const;     ///< x_ct of (2.8), true
  double normal_force() const;   ///< F_N, stiffening spring (2.11)
  double applied_voltage() const { return u_; }
  double ball_velocity() const;  ///< dx_b/dt
  const ActuatorState& state() const { return s_; }
  std::uint32_t engagements() const { return engagements_; }
  double wear() const { return wear_m_; }
  const ActuatorTruth& params() const { return p_; }

  /// F_N of the stiffening spring at an effective displacement e = x_b - x_ct.
  double spring_force(double e) const;
  /// x_b at a cam angle (true profile).
  double ball_position_at(double theta2) const;

 private:
  double cam_slope(double theta2) const;  ///< g'(theta_2)

  ActuatorTruth p_;
  ActuatorState s_;
  double u_ = 0.0;
  double temp_c_ = 60.0;
  double wear_m_ = 0.0;
  double slip_energy_j_ = 0.0;
  std::uint32_t engagements_ = 0;
  bool engaged_ = false;
  double i_decay_ = 0.0;  ///< exp(-R dt / L), cached per dt
  double cached_dt_ = 0.0;
};

/// What the 4WD torque-split logic asks of the clutch.
enum class ClutchRequest : std::uint8_t { kOpen, kTorque, kLock };

/// The clutch controller of a production transfer case: a 10 Hz torque request turned into a
/// cam-angle reference through the controller's own nominal model, low-pass filtered (Ch. 3
/// notes the 10 Hz reference resampled and filtered), a PID position loop on the cam sensor
/// at 1 kHz with anti-windup, and a motor brake that holds a settled position without current.
class ActuatorController {
 public:
  ActuatorController(const ControllerTruth& c, const ActuatorTruth& a);

  /// Called at the controller rate with the measured cam volts; returns the voltage command.
  double update(double dt, double cam_v_measured, ClutchRequest req, double torque_nm);
  bool brake() const { return brake_; }
  double reference_theta2() const { return ref_; }
  /// The cam angle the 4WD logic last requested (before the reference low-pass).
  double target_theta2() const { return target_; }
  void reset(double theta2);
  /// Start the end-stop learn (ControllerTruth::home_at_start): requests are ignored until
  /// the cam has stalled at its 0 end stop and been held there.
  void start_homing();
  bool homing() const { return homing_ != Homing::kOff; }

 private:
  double target_for(ClutchRequest req, double torque_nm) const;
  /// One controller period of the end-stop learn; the voltage command.
  double homing_update(double dt, double meas);

  enum class Homing : std::uint8_t { kOff, kDriving, kHolding };
  Homing homing_ = Homing::kOff;
  double home_timer_ = 0.0, home_still_timer_ = 0.0, home_still_at_ = 0.0, home_lp_ = 0.0;

  ControllerTruth c_;
  double sensor_offset_v_, sensor_gain_v_per_rad_;
  double touchpoint_believed_m_;  ///< production calibration of the touchpoint
  double target_ = 0.0, ref_ = 0.0;
  double request_timer_ = 0.0;
  double integ_ = 0.0, deriv_ = 0.0, prev_meas_ = 0.0;
  bool have_prev_ = false;
  bool brake_ = false;
  double settle_timer_ = 0.0;
  bool returning_ = false;  ///< ReleaseStrategy::kSpringReturn: the springs are opening it
  double return_timer_ = 0.0;
  double u_max_;
};

}  // namespace tcestd::sim
