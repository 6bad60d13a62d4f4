#include "sections.hpp"

namespace tcestd::config::detail {

// Parameters that several estimators share are configured once (vehicle, tires, tick) and
// copied here into each estimator's Params.
void share_parameters(Config& c) {
  est::PipelineParams& p = c.pipeline;
  est::ekf_ui::ModelParams& m = p.ekf.model;
  m.front_inertia_kgm2 = p.ctm.front_inertia_kgm2;
  m.front_diff_ratio = p.clutch.front_diff_ratio;
  m.rear_diff_ratio = p.clutch.rear_diff_ratio;
  m.mass_kg = p.speed.mass_kg;
  m.drag_product_kg_per_m = p.speed.drag_product_kg_per_m;
  m.rolling_a = p.speed.rolling_a;
  m.rolling_b_s2_per_m2 = p.speed.rolling_b_s2_per_m2;
  m.gravity_mps2 = p.speed.gravity_mps2;
  m.front_diff_efficiency = p.ctm.front_diff_efficiency = p.driveline.front_diff_efficiency;
  m.rear_diff_efficiency = p.driveline.rear_diff_efficiency;
  if (p.driveline.rolling_at_wheels) {
    // (4.7) per axle at the static loads, as moments at the wheels; none on the body.
    const double l = p.tire.cg_to_front_axle_m + p.tire.cg_to_rear_axle_m;
    const double weight = p.speed.mass_kg * p.speed.gravity_mps2;
    const double fz_f = weight * p.tire.cg_to_rear_axle_m / l, fz_r = weight - fz_f;
    m.front_rolling_a_n = p.ctm.front_rolling_a_n = p.speed.rolling_a * fz_f;
    m.front_rolling_b_n_s2_per_m2 = p.ctm.front_rolling_b_n_s2_per_m2 =
        p.speed.rolling_b_s2_per_m2 * fz_f;
    m.rear_rolling_a_n = p.speed.rolling_a * fz_r;
    m.rear_rolling_b_n_s2_per_m2 = p.speed.rolling_b_s2_per_m2 * fz_r;
    m.rolling_a = m.rolling_b_s2_per_m2 = 0.0;
    p.speed.rolling_a = p.speed.rolling_b_s2_per_m2 = 0.0;
  }
  m.slip_speed_factor = p.slip_comp.slip_speed_factor;
  p.slip_comp.front_diff_ratio = p.clutch.front_diff_ratio;
  p.ekf.sample_time_s = static_cast<double>(c.tick.period_ns) * 1e-9;
}

}  // namespace tcestd::config::detail
