#include "tcestd/estimators/torque/vehicle_speed.hpp"

#include "tcestd/estimators/torque/transient_slip.hpp"

#include <algorithm>
#include <cmath>

namespace tcestd::est {

VehicleSpeedOutput VehicleSpeed::step(const VehicleSpeedInput& in) {
  VehicleSpeedOutput out;
  const double vf = in.front_tire_speed_mps;
  const double vr = in.rear_tire_speed_mps;
  if (!in.inputs_valid || !std::isfinite(vf) || !std::isfinite(vr) || !std::isfinite(in.a_x_mps2) ||
      vf < p_.min_tire_speed_mps || vr < p_.min_tire_speed_mps) {
    have_ = false;
    return out;
  }

  const double m = p_.vehicle.mass_kg;
  const double g = p_.vehicle.gravity_mps2;
  // (R.2) over this step: slip_i = (1 - g_i) slip_i,prev + g_i lambda_i(v). The first step, a
  // gap of more than 0.1 s or time going backwards starts relaxed (g_i = 1); g_i takes the last
  // step's speed, so that v stays the root of a quadratic.
  const double dt = static_cast<double>(in.time_ns - last_ns_) * 1e-9;
  const bool lagged = have_ && dt > 0.0 && dt <= 0.1;
  const double gf =
      lagged ? relaxation_gain(dt, last_v_, p_.vehicle.relaxation_length_front_m) : 1.0;
  const double gr =
      lagged ? relaxation_gain(dt, last_v_, p_.vehicle.relaxation_length_rear_m) : 1.0;
  // (4.11), and (R.3) with the transient slips: sum_i C_i slip_i = F(v) with lambda_i(v) =
  // 1 - v / v_i is (4.11) with the stiffnesses g_i C_i and the force less the part the tires
  // still carry, sum_i (1 - g_i) C_i slip_i,prev. g_i = 1 is (4.11) exactly.
  const double cf = p_.stiffness_front_n * gf;
  const double cr = p_.stiffness_rear_n * gr;
  const double carried = lagged ? (1.0 - gf) * p_.stiffness_front_n * slip_f_ +
                                      (1.0 - gr) * p_.stiffness_rear_n * slip_r_
                                : 0.0;
  // (4.9) with (4.6)-(4.7): F(v) = m a_x + a_r m g + q v^2, q = C_a rho_a A_a / 2 + b_r m g.
  const double q = 0.5 * p_.vehicle.drag_product_kg_per_m + p_.vehicle.rolling_b_s2_per_m2 * m * g;
  const double b = cf + cr + carried - m * in.a_x_mps2 - p_.vehicle.rolling_a * m * g;
  // (4.11) reads v = K (C_f + C_r - F) with K = v_f v_r / (C_f v_r + C_r v_f). F depends on v
  // through drag and rolling resistance, so instead of lagging F by a step we solve
  // K q v^2 + v - K b = 0 for its positive root, written without cancellation:
  // v = 2 K b / (1 + sqrt(1 + 4 K^2 q b)).
  const double k = vf * vr / (cf * vr + cr * vf);
  const double disc = 1.0 + 4.0 * k * k * q * b;
  if (!(disc >= 0.0)) {
    have_ = false;
    return out;
  }
  const double v = 2.0 * k * b / (1.0 + std::sqrt(disc));
  if (!(v > 0.0) || !std::isfinite(v)) {
    have_ = false;
    return out;
  }
  out.v_mps = v;
  out.v_current_mps = v + p_.wheel_speed_lag_s * in.a_x_mps2;
  out.total_force_n = m * in.a_x_mps2 + p_.vehicle.rolling_a * m * g + q * v * v;
  const double lf = 1.0 - v / vf, lr = 1.0 - v / vr;
  slip_f_ = lagged ? slip_f_ + gf * (lf - slip_f_) : lf;
  slip_r_ = lagged ? slip_r_ + gr * (lr - slip_r_) : lr;
  out.slip_front = slip_f_;
  out.slip_rear = slip_r_;
  have_ = true;
  last_ns_ = in.time_ns;
  last_v_ = v;
  out.valid = true;
  return out;
}

}  // namespace tcestd::est
