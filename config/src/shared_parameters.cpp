#include "sections.hpp"

namespace tcestd::config::detail {

// The vehicle's values several estimators share are configured once (vehicle, tires) into
// PipelineParams::vehicle and copied whole into each estimator's Params (est::share_vehicle);
// the tick's period and the slip compensation's factor reach the EKF-UI here.
void share_parameters(Config& c) {
  est::PipelineParams& p = c.pipeline;
  est::VehicleParams& v = p.vehicle;
  if (v.rolling_at_wheels) {
    // (4.7) per axle at the static loads, as moments at the wheels; none on the body.
    const double l = p.tire.cg_to_front_axle_m + p.tire.cg_to_rear_axle_m;
    const double weight = v.mass_kg * v.gravity_mps2;
    const double fz_f = weight * p.tire.cg_to_rear_axle_m / l, fz_r = weight - fz_f;
    v.front_rolling_a_n = v.rolling_a * fz_f;
    v.front_rolling_b_n_s2_per_m2 = v.rolling_b_s2_per_m2 * fz_f;
    v.rear_rolling_a_n = v.rolling_a * fz_r;
    v.rear_rolling_b_n_s2_per_m2 = v.rolling_b_s2_per_m2 * fz_r;
    v.rolling_a = v.rolling_b_s2_per_m2 = 0.0;
  }
  est::share_vehicle(p);
  p.ekf.model.slip_speed_factor = p.slip_comp.slip_speed_factor;
  p.ekf.sample_time_s = static_cast<double>(c.tick.period_ns) * 1e-9;
}

}  // namespace tcestd::config::detail
