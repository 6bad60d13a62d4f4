#include "tcestd/estimators/torque/compensation.hpp"

#include <algorithm>
#include <cmath>

namespace tcestd::est {

void AccelerationPhase::reset() {
  have_ = false;
  on_ = false;
  a_f_ = 0.0;
  last_ns_ = 0;
}

AccelPhaseOutput AccelerationPhase::step(const AccelPhaseInput& in) {
  AccelPhaseOutput out;
  if (!in.a_x_valid || !std::isfinite(in.a_x_mps2)) {
    reset();
    return out;
  }
  const double dt = static_cast<double>(in.time_ns - last_ns_) * 1e-9;
  if (!have_ || !(dt > 0.0) || dt > p_.max_dt_s) {
    a_f_ = in.a_x_mps2;
  } else {
    const double alpha = dt / (p_.filter_tau_s + dt);
    a_f_ += alpha * (in.a_x_mps2 - a_f_);
  }
  have_ = true;
  last_ns_ = in.time_ns;
  if (in.brake || a_f_ < p_.off_mps2)
    on_ = false;
  else if (a_f_ > p_.on_mps2)
    on_ = true;
  out.accelerating = on_;
  out.a_x_filtered_mps2 = a_f_;
  out.valid = true;
  return out;
}

RadiusCompensationOutput RadiusCompensation::step(double r_ef_m, double r_er_m, double a_x_mps2,
                                                  bool accelerating) const {
  RadiusCompensationOutput out;
  out.r_efc_m = r_ef_m;  // eq. (4.18), coasting down
  out.r_erc_m = r_er_m;
  if (accelerating && std::isfinite(a_x_mps2)) {
    const double a = a_x_mps2;
    // eq. (4.19): dr = n_i1 a_x^2 + n_i2 a_x + n_i3; (4.18): r_eic = r_ei - dr.
    out.r_efc_m -= p_.n_f1_s4_per_m * a * a + p_.n_f2_s2 * a + p_.n_f3_m;
    out.r_erc_m -= p_.n_r1_s4_per_m * a * a + p_.n_r2_s2 * a + p_.n_r3_m;  // (4.31)
  }
  out.valid = std::isfinite(out.r_efc_m) && std::isfinite(out.r_erc_m) && out.r_efc_m > 0.0 &&
              out.r_erc_m > 0.0;
  return out;
}

void SlipCompensation::reset() {
  have_ = false;
  weight_ = 0.0;
  last_ns_ = 0;
}

SlipCompensationOutput SlipCompensation::step(const SlipCompensationInput& in) {
  SlipCompensationOutput out;
  const double target = in.clutch == ClutchState::kSlip ? 1.0 : 0.0;
  const double dt = static_cast<double>(in.time_ns - last_ns_) * 1e-9;
  if (!have_ || !(dt > 0.0) || dt > p_.max_dt_s || !(p_.blend_time_s > 0.0))
    weight_ = target;
  else
    weight_ += std::clamp(target - weight_, -dt / p_.blend_time_s, dt / p_.blend_time_s);
  have_ = true;
  last_ns_ = in.time_ns;
  out.weight = weight_;
  if (!std::isfinite(in.slip_radps)) return out;
  out.slip_radps = weight_ * in.slip_radps;
  // eq. (4.22) as (5.10): the propeller-shaft speed is turned into a wheel-side speed by 1/i_fd.
  out.delta_v_f_mps =
      p_.slip_speed_factor * in.r_efc_m * out.slip_radps / p_.vehicle.front_diff_ratio;
  out.valid = true;
  return out;
}

}  // namespace tcestd::est
