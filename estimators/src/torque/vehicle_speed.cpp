#include "tcestd/estimators/torque/vehicle_speed.hpp"

#include <cmath>

namespace tcestd::est {

VehicleSpeedOutput VehicleSpeed::step(const VehicleSpeedInput& in) const {
  VehicleSpeedOutput out;
  const double vf = in.front_tire_speed_mps;
  const double vr = in.rear_tire_speed_mps;
  if (!in.inputs_valid || !std::isfinite(vf) || !std::isfinite(vr) || !std::isfinite(in.a_x_mps2))
    return out;
  if (vf < p_.min_tire_speed_mps || vr < p_.min_tire_speed_mps) return out;

  const double m = p_.vehicle.mass_kg;
  const double g = p_.vehicle.gravity_mps2;
  const double cf = p_.stiffness_front_n;
  const double cr = p_.stiffness_rear_n;
  // (4.9) with (4.6)-(4.7): F(v) = m a_x + a_r m g + q v^2, q = C_a rho_a A_a / 2 + b_r m g.
  const double q = 0.5 * p_.vehicle.drag_product_kg_per_m + p_.vehicle.rolling_b_s2_per_m2 * m * g;
  const double b = cf + cr - m * in.a_x_mps2 - p_.vehicle.rolling_a * m * g;
  // (4.11) reads v = K (C_f + C_r - F) with K = v_f v_r / (C_f v_r + C_r v_f). F depends on v
  // through drag and rolling resistance, so instead of lagging F by a step we solve
  // K q v^2 + v - K b = 0 for its positive root, written without cancellation:
  // v = 2 K b / (1 + sqrt(1 + 4 K^2 q b)).
  const double k = vf * vr / (cf * vr + cr * vf);
  const double disc = 1.0 + 4.0 * k * k * q * b;
  if (!(disc >= 0.0)) return out;
  const double v = 2.0 * k * b / (1.0 + std::sqrt(disc));
  if (!(v > 0.0) || !std::isfinite(v)) return out;
  out.v_mps = v;
  out.v_current_mps = v + p_.wheel_speed_lag_s * in.a_x_mps2;
  out.total_force_n = m * in.a_x_mps2 + p_.vehicle.rolling_a * m * g + q * v * v;
  out.valid = true;
  return out;
}

}  // namespace tcestd::est
