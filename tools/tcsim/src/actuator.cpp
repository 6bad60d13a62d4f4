#include "tcestd/tcsim/actuator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tcestd::sim {

ClutchActuator::ClutchActuator(const ActuatorTruth& p) : p_(p), temp_c_(p.reference_temp_c) {}

double ClutchActuator::cam_stroke() const {
  const double t = theta2();
  return ((p_.cam_h3 * t + p_.cam_h2) * t + p_.cam_h1) * t + p_.cam_h0;  // eq. (3.3)
}

double ClutchActuator::cam_slope(double t) const {
  return (3.0 * p_.cam_h3 * t + 2.0 * p_.cam_h2) * t + p_.cam_h1;
}

double ClutchActuator::ball_position_at(double t) const {
  const double s = ((p_.cam_h3 * t + p_.cam_h2) * t + p_.cam_h1) * t + p_.cam_h0;
  return p_.ball_ramp_gain * s + p_.ball_ramp_offset_m;  // eq. (2.7)
}

double ClutchActuator::ball_position() const {
  return ball_position_at(theta2());
}

double ClutchActuator::ball_velocity() const {
  return p_.ball_ramp_gain * cam_slope(theta2()) * s_.omega1_radps / p_.reduction_ratio;
}

double ClutchActuator::touchpoint() const {
  // eq. (2.8): x_0 is the wear since new plus the thermal growth of the pack (which closes
  // the gap, so the touchpoint moves towards the balls as the pack warms).
  return p_.touchpoint_initial_m + wear_m_ +
         p_.touchpoint_temp_coeff_m_per_k * (temp_c_ - p_.reference_temp_c);
}

double ClutchActuator::spring_force(double e) const {
  // (2.11) is piecewise linear; the real pack is soft at first contact (separator springs,
  // plate waviness) and reaches k_c beyond a knee e_k: F = k_c (e - e_k (1 - exp(-e/e_k))),
  // times the progression (1 + e p) of a pack whose discs stiffen as they flatten.
  if (e <= 0.0) return 0.0;
  const double ek = p_.spring_knee_m;
  return p_.clutch_stiffness_n_per_m * (e - ek * (1.0 - std::exp(-e / ek))) *
         (1.0 + e * p_.spring_progression_per_m);
}

double ClutchActuator::normal_force() const {
  return spring_force(ball_position() - touchpoint());
}

void ClutchActuator::add_slip_energy(double joules) {
  slip_energy_j_ += joules;
  wear_m_ += p_.wear_per_kj_m * joules / 1000.0;
}

void ClutchActuator::set_theta2(double theta2_rad) {
  s_ = ActuatorState{};
  s_.theta1_rad = std::clamp(theta2_rad, p_.theta2_min_rad, p_.theta2_max_rad) * p_.reduction_ratio;
  engaged_ = normal_force() > 50.0;
}

void ClutchActuator::step(double dt, double u_cmd, bool brake) {
  if (dt != cached_dt_) {
    cached_dt_ = dt;
    i_decay_ = std::exp(-p_.motor_resistance_ohm * dt / p_.motor_inductance_h);
  }
  u_ = std::clamp(u_cmd, -p_.supply_voltage_v, p_.supply_voltage_v);
  s_.brake_engaged = brake;
  // Electrical part (2.1), integrated exactly over the step for the speed at its start: the
  // L/R time constant (about 2 ms) is the stiffest mode of the actuator.
  const double i_inf = (u_ - p_.back_emf_v_s_per_rad * s_.omega1_radps) / p_.motor_resistance_ohm;
  s_.current_a = i_inf + (s_.current_a - i_inf) * i_decay_;

  // Load reflected to the motor by virtual work through cam (3.3), lever and ball ramp (2.7):
  // dx_b/dtheta_1 = k_br g'(theta_2) / i_r.
  const double t2 = theta2();
  const double lever = p_.ball_ramp_gain * cam_slope(t2) / p_.reduction_ratio;  // m per rad
  const double xb = ball_position();
  const double fn = spring_force(xb - touchpoint());
  const double f_ret = p_.return_spring_preload_n +
                       p_.return_spring_rate_n_per_m * std::max(0.0, xb - ball_position_at(0.0));
  const double t_ideal = (fn + f_ret) * lever;  // >= 0, resists engaging
  // Dry friction levels grow with the load the balls carry (docs/tcsim.md, "Choices where the
  // dissertation is silent").
  const double f_s = p_.friction_stiction_n + p_.friction_stiction_per_load * fn;
  const double f_c = p_.friction_coulomb_n + p_.friction_coulomb_per_load * fn;
  const double v = lever * s_.omega1_radps;  // ball speed
  const double vr = std::fabs(v / p_.stribeck_velocity_mps);
  const double vd = p_.stribeck_exponent == 2.0 ? vr * vr : std::pow(vr, p_.stribeck_exponent);
  const double f_kin = f_c + (f_s - f_c) * std::exp(-vd) +
                       p_.viscous_n_s_per_m * std::fabs(v);  // eq. (2.32), decaying Stribeck term
  // Efficiency as a friction: engaging, the motor supplies t_ideal / eta_f; releasing, the
  // springs deliver t_ideal * eta_b. Both losses oppose motion, like the ball friction.
  const double loss_fwd = t_ideal * (1.0 / p_.efficiency_forward - 1.0);
  const double loss_bwd = t_ideal * (1.0 - p_.efficiency_backward);

  const double j = p_.motor_inertia_kgm2;
  const double t_net = p_.torque_constant_nm_per_a * s_.current_a -
                       p_.motor_damping_nms * s_.omega1_radps - t_ideal;  // (2.2) w/o friction
  const double w_stick = p_.stick_velocity_mps / std::max(lever, 1e-12);
  double w = s_.omega1_radps;
  s_.stuck = false;
  if (brake) {
    w = 0.0;  // the motor brake holds whatever the springs push
  } else if (std::fabs(w) <= w_stick) {
    // At rest: stays stuck while the net torque is inside the static band (2.32, |v| = 0).
    const double hold = (t_net >= 0 ? loss_fwd : loss_bwd) + f_s * lever;
    if (std::fabs(t_net) <= hold) {
      w = 0.0;
      s_.stuck = true;
    } else {
      const double fr = (t_net >= 0 ? loss_fwd : loss_bwd) + f_kin * lever;
      w += dt * (t_net - std::copysign(fr, t_net)) / j;
    }
  } else {
    const double fr = (w > 0 ? loss_fwd : loss_bwd) + f_kin * lever;
    const double w_new = w + dt * (t_net - std::copysign(fr, w)) / j;
    // Friction can stop the motion, never reverse it within a step.
    w = (w_new * w < 0.0 && std::fabs(t_net) <= fr) ? 0.0 : w_new;
  }
  s_.theta1_rad += dt * w;
  const double lo = p_.theta2_min_rad * p_.reduction_ratio;
  const double hi = p_.theta2_max_rad * p_.reduction_ratio;
  if (s_.theta1_rad < lo) {
    s_.theta1_rad = lo;
    w = std::max(0.0, w);
  } else if (s_.theta1_rad > hi) {
    s_.theta1_rad = hi;
    w = std::min(0.0, w);
  }
  s_.omega1_radps = w;

  // An engagement is counted when the balls first load the pack; each costs wear.
  const double fn_now = normal_force();
  if (!engaged_ && fn_now > 50.0) {
    engaged_ = true;
    ++engagements_;
    wear_m_ += p_.wear_per_engagement_m;
  } else if (engaged_ && fn_now <= 0.0) {
    engaged_ = false;
  }
}

ActuatorController::ActuatorController(const ControllerTruth& c, const ActuatorTruth& a)
    : c_(c),
      sensor_offset_v_(a.cam_sensor_offset_v),
      sensor_gain_v_per_rad_(a.cam_sensor_gain_v_per_rad),
      // The production method learned the touchpoint coarsely: 20 um short of the truth.
      touchpoint_believed_m_(a.touchpoint_initial_m + c.touchpoint_belief_error_m),
      u_max_(a.supply_voltage_v) {
  reset(c.standby_theta2_rad);
}

void ActuatorController::reset(double theta2) {
  target_ = ref_ = theta2;
  integ_ = deriv_ = 0.0;
  have_prev_ = false;
  brake_ = false;
  settle_timer_ = 0.0;
  request_timer_ = 0.0;
  returning_ = false;
  return_timer_ = 0.0;
}

double ActuatorController::target_for(ClutchRequest req, double torque_nm) const {
  if (req == ClutchRequest::kOpen || (req == ClutchRequest::kTorque && torque_nm <= 0.0))
    return c_.standby_theta2_rad;
  const double t = req == ClutchRequest::kLock ? c_.lock_request_nm : torque_nm;
  // The controller's nominal chain: T = n mu F_N R (6.1), F_N = k_c e (2.11), affine cam (2.6)
  // and ball ramp (2.7): x_b = gain * theta_2 + offset.
  const double fn = t / (c_.nominal_surfaces * c_.nominal_mu * c_.nominal_radius_m);
  const double xb = touchpoint_believed_m_ + fn / c_.nominal_stiffness_n_per_m;
  return std::clamp((xb - c_.nominal_ball_offset_m) / c_.nominal_ball_gain_m_per_rad,
                    c_.standby_theta2_rad, c_.max_theta2_rad);
}

void ActuatorController::start_homing() {
  homing_ = Homing::kDriving;
  home_timer_ = home_still_timer_ = 0.0;
  home_still_at_ = home_lp_ = std::numeric_limits<double>::quiet_NaN();
  brake_ = false;
}

double ActuatorController::homing_update(double dt, double meas) {
  // End-stop learn: a modest voltage towards the 0 stop. The reading, low-passed (20 ms), stays
  // within a sixth of the brake's hold band (5 mV of the sensor) for home_stall_s: the stall
  // (while the cam moves, or its reading jumps, the band is left every few ms). Then held against
  // the stop for home_hold_s, and the position loop starts from the stop with the reference there.
  home_timer_ += dt;
  if (homing_ == Homing::kDriving) {
    home_lp_ =
        std::isfinite(home_lp_) ? home_lp_ + (meas - home_lp_) * std::min(1.0, dt / 0.02) : meas;
    if (!(std::fabs(home_lp_ - home_still_at_) < c_.brake_hold_band_rad / 6.0)) {
      home_still_at_ = home_lp_;
      home_still_timer_ = 0.0;
    } else {
      home_still_timer_ += dt;
    }
    if (home_still_timer_ >= c_.home_stall_s) {
      homing_ = Homing::kHolding;
      home_timer_ = 0.0;
    } else if (home_timer_ > c_.home_timeout_s) {
      homing_ = Homing::kHolding;  // no stall seen: the learn ends as if it had
      home_timer_ = c_.home_hold_s;
    }
  } else if (home_timer_ >= c_.home_hold_s) {
    homing_ = Homing::kOff;
    const double keep_target = target_;
    reset(meas);
    target_ = keep_target;
    request_timer_ = 0.0;  // the next period takes the 4WD logic's request
    return 0.0;
  }
  return -c_.home_voltage_v;
}

double ActuatorController::update(double dt, double cam_v, ClutchRequest req, double torque_nm) {
  if (homing_ != Homing::kOff)
    return homing_update(dt, (cam_v - sensor_offset_v_) / sensor_gain_v_per_rad_);
  // The 4WD logic publishes its request at 10 Hz; the reference follows it through a low-pass.
  request_timer_ -= dt;
  if (request_timer_ <= 0.0) {
    request_timer_ += 1.0 / c_.request_rate_hz;
    const double target = target_for(req, torque_nm);
    if (c_.release == ReleaseStrategy::kSpringReturn &&
        target < target_ - c_.spring_return_band_rad) {
      returning_ = true;
      return_timer_ = 0.0;
    }
    target_ = target;
  }
  if (c_.profile == ReferenceProfile::kRateLimited)
    ref_ +=
        std::clamp(target_ - ref_, -c_.release_rate_rad_per_s * dt, c_.engage_rate_rad_per_s * dt);
  else
    ref_ += (target_ - ref_) * std::min(1.0, dt / c_.reference_tau_s);
  const double meas = (cam_v - sensor_offset_v_) / sensor_gain_v_per_rad_;
  const double e = ref_ - meas;

  // Spring return: after a request to open further, the motor is left unpowered and the
  // springs open the clutch until the cam is within the band of the reference (or 0.3 s
  // have passed, when friction holds the balls); the loop restarts from a clean state.
  if (returning_) {
    return_timer_ += dt;
    if (e >= -c_.spring_return_band_rad || return_timer_ > 0.3) {
      returning_ = false;
    } else {
      integ_ = deriv_ = 0.0;
      have_prev_ = false;
      brake_ = false;
      settle_timer_ = 0.0;
      return 0.0;
    }
  }

  // Motor brake: engaged once the position has settled on a steady reference, released as
  // soon as the reference moves away.
  if (brake_) {
    if (std::fabs(target_ - ref_) > c_.brake_hold_band_rad ||
        std::fabs(e) > 3 * c_.brake_hold_band_rad) {
      brake_ = false;
      settle_timer_ = 0.0;
    } else {
      prev_meas_ = meas;
      return 0.0;
    }
  } else if (std::fabs(e) < c_.brake_hold_band_rad &&
             std::fabs(target_ - ref_) < 0.5 * c_.brake_hold_band_rad) {
    settle_timer_ += dt;
    if (settle_timer_ >= c_.brake_settle_s) {
      brake_ = true;
      prev_meas_ = meas;
      return 0.0;
    }
  } else {
    settle_timer_ = 0.0;
  }

  // PID on the measurement's derivative (no kick on reference steps), filtered.
  const double d_raw = have_prev_ ? (meas - prev_meas_) / dt : 0.0;
  have_prev_ = true;
  prev_meas_ = meas;
  deriv_ += (d_raw - deriv_) * std::min(1.0, dt / c_.derivative_tau_s);
  const double u_pd = c_.kp_v_per_rad * e - c_.kd_v_s_per_rad * deriv_;
  double u = u_pd + integ_;
  // Anti-windup: integrate only while the output is not pushing further into saturation.
  if (!((u >= u_max_ && e > 0) || (u <= -u_max_ && e < 0))) integ_ += c_.ki_v_per_rad_s * e * dt;
  integ_ = std::clamp(integ_, -u_max_, u_max_);
  u = std::clamp(u_pd + integ_, -u_max_, u_max_);
  return u;
}

}  // namespace tcestd::sim
