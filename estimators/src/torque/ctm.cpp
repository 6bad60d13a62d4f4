#include "tcestd/estimators/torque/ctm.hpp"

#include <cmath>

namespace tcestd::est {

void CtmTorque::reset() {
  have_prev_ = false;
  prev_time_ns_ = 0;
  prev_w_f_ = 0.0;
  w_f_dot_ = 0.0;
  slip_.reset();
}

CtmOutput CtmTorque::step(const CtmInput& in) {
  CtmOutput out;
  if (!in.inputs_valid || !std::isfinite(in.w_f_radps)) {
    reset();
    return out;
  }
  // w_f-dot: backward difference through a first-order low-pass (time constant tau). The
  // wheel speed is quantised by the CAN scaling and the tone wheel, so the raw difference
  // would put that noise straight into T_f through J_f.
  if (have_prev_) {
    const double dt = static_cast<double>(in.time_ns - prev_time_ns_) * 1e-9;
    if (dt > 0.0 && dt <= p_.max_dt_s) {
      const double raw = (in.w_f_radps - prev_w_f_) / dt;
      const double alpha = dt / (p_.accel_filter_tau_s + dt);
      w_f_dot_ += alpha * (raw - w_f_dot_);
    } else {
      w_f_dot_ = 0.0;  // a gap (or time going backwards): restart the derivative
    }
  }
  have_prev_ = true;
  prev_time_ns_ = in.time_ns;
  prev_w_f_ = in.w_f_radps;
  out.w_f_dot_radps2 = w_f_dot_;

  // eq. (4.23): v_fc = r_efc w_f + Delta v_f (Delta v_f = 0 reduces it to CTM-1/2's r_ef w_f).
  const double front_tire_speed = in.r_ef_m * in.w_f_radps + in.delta_v_f_mps;
  const bool rolling = std::isfinite(in.delta_v_f_mps) && in.v_mps >= p_.min_speed_mps &&
                       front_tire_speed >= p_.min_speed_mps;
  // eqs. (4.3)-(4.4), acceleration branch, and (4.25): lambda_f = (v_fc - v) / v_fc, through
  // the transient slip (R.1)-(R.2), F_f = C_f lambda_f. The lag runs whenever the tire rolls,
  // with the clutch open too, so that it is settled when torque comes through.
  if (rolling)
    out.slip_ratio_front =
        slip_.step(in.time_ns, (front_tire_speed - in.v_mps) / front_tire_speed, in.v_mps);
  else
    slip_.reset();
  if (in.clutch == ClutchState::kOpen) {  // Fig. 4.3 step 1
    out.t_f_nm = 0.0;
    out.valid = true;
    return out;
  }
  if (in.clutch == ClutchState::kUnknown || !rolling) return out;
  const double f_f = p_.vehicle.stiffness_front_n * out.slip_ratio_front;
  // eq. (4.2), (4.26): T_f i_fd = J_f w_f-dot + F_f r_ef, with the differential's efficiency
  // and the rolling moment when configured: eta T_f i_fd = J_f w_f-dot + (F_f + F_roll) r_ef.
  const double f_roll =
      p_.vehicle.front_rolling_a_n + p_.vehicle.front_rolling_b_n_s2_per_m2 * in.v_mps * in.v_mps;
  out.t_f_nm = (p_.vehicle.front_inertia_kgm2 * w_f_dot_ + (f_f + f_roll) * in.r_ef_m) /
               (p_.vehicle.front_diff_ratio * p_.vehicle.front_diff_efficiency);
  out.valid = std::isfinite(out.t_f_nm);
  return out;
}

}  // namespace tcestd::est
