#include <cmath>
#include <numbers>

#include "sections.hpp"

namespace tcestd::config::detail {

bool cam_polynomial(const YAML::Node& n, std::array<double, 4>& h) {
  if (!n.IsSequence() || n.size() != 4) return false;
  std::array<double, 4> read{};
  for (std::size_t i = 0; i < 4; ++i)
    if (!yaml::scalar_number(n[i], read[i]) || !std::isfinite(read[i])) return false;
  h = read;
  return true;
}

void parse_actuator(MapView& a, est::ActuatorParams& p) {
  number(a, "motor_inertia_kgm2", p.motor_inertia_kgm2, kInertiaKgm2);
  number(a, "motor_damping_nms", p.motor_damping_nms, non_negative(100.0));
  number(a, "motor_resistance_ohm", p.motor_resistance_ohm, positive(1000.0));
  number(a, "motor_inductance_h", p.motor_inductance_h, positive(10.0));
  number(a, "torque_constant_nm_per_a", p.torque_constant_nm_per_a, positive(100.0));
  number(a, "back_emf_v_s_per_rad", p.back_emf_v_s_per_rad, positive(100.0));
  number(a, "supply_voltage_v", p.supply_voltage_v, positive(1000.0));
  number(a, "reduction_ratio", p.reduction_ratio, positive(10'000.0));
  number(a, "reduction_efficiency", p.reduction_efficiency, kUnitInterval);
  number(a, "lever_ratio", p.lever_ratio, positive(1000.0));
  number(a, "lever_efficiency", p.lever_efficiency, kUnitInterval);
  number(a, "ramp_efficiency", p.ramp_efficiency, kUnitInterval);
  number(a, "cam_slope_m_per_rad", p.cam_slope_m_per_rad, positive(1.0));
  number(a, "cam_intercept_m", p.cam_intercept_m, closed(-1.0, 1.0));
  number(a, "ball_ramp_gain", p.ball_ramp_gain, positive(1000.0));
  number(a, "ball_ramp_offset_m", p.ball_ramp_offset_m, closed(-1.0, 1.0));
  number(a, "ball_orbit_radius_m", p.ball_orbit_radius_m, kRadiusM);
  double deg = p.ramp_angle_rad * 180.0 / std::numbers::pi;
  if (number(a, "ramp_angle_deg", deg, positive())) {
    if (deg >= 90.0)
      a.ctx().error(a.node()["ramp_angle_deg"].Mark(), "expected a ramp angle below 90 degrees");
    p.ramp_angle_rad = deg * std::numbers::pi / 180.0;
  }
  number(a, "clutch_stiffness_n_per_m", p.clutch_stiffness_n_per_m, positive(1e10));
  // Up to +100 % stiffer per mm of compression: beyond, a spring is a stop.
  number(a, "clutch_spring_progression_per_m", p.clutch_spring_progression_per_m,
         non_negative(1e3));
  // A knee beyond 1 mm is not a soft first contact but a second spring.
  number(a, "clutch_spring_knee_m", p.clutch_spring_knee_m, non_negative(1e-3));
  number(a, "nominal_touchpoint_m", p.nominal_touchpoint_m, kTravelM);
  number(a, "load_stiffness_nm_per_rad", p.load_stiffness_nm_per_rad, non_negative(1e6));
  const YAML::Node poly = a.take("cam_poly_m");
  if (poly) {
    const bool ok = cam_polynomial(poly, p.cam_poly_m) && p.cam_poly_m[1] > 0.0;
    if (!ok)
      a.ctx().error(poly.Mark(),
                    "expected four finite numbers [h0 (m), h1 (m/rad) > 0, h2 (m/rad^2), "
                    "h3 (m/rad^3)] for 'actuator.cam_poly_m'");
  }
  number(a, "operating_cam_rad", p.operating_cam_rad, positive(100.0));
  boolean(a, "lever_follows_cam", p.lever_follows_cam);
  number(a, "cam_sensor_offset_v", p.cam_sensor_offset_v, kVoltageV);
  number(a, "cam_sensor_gain_v_per_rad", p.cam_sensor_gain_v_per_rad, closed(-1000.0, 1000.0));
  if (p.cam_sensor_gain_v_per_rad == 0.0)
    a.ctx().error(a.mark(), "'actuator.cam_sensor_gain_v_per_rad' must not be zero");
  a.finish();
}

}  // namespace tcestd::config::detail
