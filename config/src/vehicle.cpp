#include <cmath>

#include "sections.hpp"

namespace tcestd::config::detail {

namespace {

// vehicle.converter (docs/configuration.md): the converter's TR against SR as its maker
// draws it, 2 to 16 points, SR strictly increasing in [0, 1], TR in [1, 10]; each refusal at
// the key or at the point it concerns.
void parse_converter(MapView& v, est::ConverterParams& out) {
  const YAML::Node node = v.take("converter");
  if (!node) return;
  MapView c(v.ctx(), node, "vehicle.converter");
  const YAML::Node sr = c.take("speed_ratio");
  const YAML::Node tr = c.take("torque_ratio");
  c.finish();
  const std::string n_max = std::to_string(est::kMaxConverterPoints);
  const auto list = [&](const YAML::Node& n, const char* key) {
    if (!n) {
      c.ctx().error(c.mark(), std::string("missing required key 'vehicle.converter.") + key + "'");
      return false;
    }
    if (!n.IsSequence() || n.size() < 2 || n.size() > est::kMaxConverterPoints) {
      c.ctx().error(n.Mark(), "expected a list of 2 to " + n_max +
                                  " numbers for "
                                  "'vehicle.converter." +
                                  key + "'");
      return false;
    }
    return true;
  };
  const bool sr_ok = list(sr, "speed_ratio");
  const bool tr_ok = list(tr, "torque_ratio");
  if (!sr_ok || !tr_ok) return;
  if (sr.size() != tr.size()) {
    c.ctx().error(tr.Mark(), "expected as many torque ratios as speed ratios (" +
                                 std::to_string(sr.size()) + ") in 'vehicle.converter', got " +
                                 std::to_string(tr.size()));
    return;
  }
  est::ConverterParams p = out;
  bool ok = true;
  const auto value = [](const YAML::Node& n, double& x) {
    return yaml::scalar_number(n, x) && std::isfinite(x);
  };
  for (std::size_t i = 0; i < sr.size(); ++i) {
    double x = 0.0, y = 0.0;
    if (!value(sr[i], x) || x < 0.0 || x > 1.0) {
      c.ctx().error(sr[i].Mark(),
                    "expected a speed ratio (turbine / engine speed) in [0, 1] "
                    "for 'vehicle.converter.speed_ratio'");
      ok = false;
    } else if (i > 0 && !(x > p.speed_ratio[i - 1])) {
      c.ctx().error(sr[i].Mark(),
                    "expected 'vehicle.converter.speed_ratio' strictly "
                    "increasing: " +
                        format_bound(x) + " follows " + format_bound(p.speed_ratio[i - 1]));
      ok = false;
    }
    if (!value(tr[i], y) || y < 1.0 || y > 10.0) {
      c.ctx().error(tr[i].Mark(),
                    "expected a torque ratio (turbine / pump torque) in [1, 10] "
                    "for 'vehicle.converter.torque_ratio'");
      ok = false;
    }
    p.speed_ratio[i] = x;
    p.torque_ratio[i] = y;
  }
  if (!ok) return;
  p.points = static_cast<std::uint8_t>(sr.size());
  out = p;
}

}  // namespace

void parse_vehicle(MapView& v, Config& c) {
  est::PipelineParams& p = c.pipeline;
  string(v, "name", c.vehicle_name);
  number(v, "mass_kg", p.vehicle.mass_kg, kMassKg);
  number(v, "cg_to_front_axle_m", p.tire.cg_to_front_axle_m, kVehicleLengthM);
  number(v, "cg_to_rear_axle_m", p.tire.cg_to_rear_axle_m, kVehicleLengthM);
  number(v, "front_diff_ratio", p.vehicle.front_diff_ratio, kRatio);
  number(v, "rear_diff_ratio", p.vehicle.rear_diff_ratio, kRatio);
  number(v, "front_inertia_kgm2", p.vehicle.front_inertia_kgm2, kInertiaKgm2);
  number(v, "rear_inertia_kgm2", p.vehicle.rear_inertia_kgm2, kInertiaKgm2);
  number(v, "engine_torque_scale", p.driveline.engine_torque_scale, kRatio);
  number(v, "drag_product_kg_per_m", p.vehicle.drag_product_kg_per_m, non_negative(100.0));
  number(v, "rolling_a", p.vehicle.rolling_a, non_negative(1.0));
  number(v, "rolling_b_s2_per_m2", p.vehicle.rolling_b_s2_per_m2, non_negative(1.0));
  constexpr Range kEfficiency = closed(0.5, 1.0);
  number(v, "front_diff_efficiency", p.vehicle.front_diff_efficiency, kEfficiency);
  number(v, "rear_diff_efficiency", p.vehicle.rear_diff_efficiency, kEfficiency);
  choice(v, "rolling_resistance",
         std::array<std::pair<const char*, bool>, 2>{{{"body", false}, {"wheels", true}}},
         p.vehicle.rolling_at_wheels);
  number(v, "gravity_mps2", p.vehicle.gravity_mps2, positive(100.0));
  const YAML::Node gears = v.take("gear_ratios");
  if (gears) {
    if (!gears.IsSequence() || gears.size() > est::kMaxGears) {
      v.ctx().error(gears.Mark(), "expected a list of at most " + std::to_string(est::kMaxGears) +
                                      " gear ratios for 'vehicle.gear_ratios'");
    } else {
      std::uint8_t n = 0;
      for (const auto& gn : gears) {
        double r = 0.0;
        const bool ok = yaml::scalar_number(gn, r);
        if (!ok || !std::isfinite(r) || !kRatio.contains(r)) {
          v.ctx().error(gn.Mark(), "expected a gear ratio in (0, 100]");
          continue;
        }
        p.driveline.gear_ratios[++n] = r;
      }
      p.driveline.gear_count = n;
    }
  }
  parse_converter(v, p.driveline.converter);
  v.finish();
}

void parse_tires(MapView& t, est::PipelineParams& p) {
  number(t, "undeformed_radius_front_m", p.tire.undeformed_radius_front_m, kRadiusM);
  number(t, "undeformed_radius_rear_m", p.tire.undeformed_radius_rear_m, kRadiusM);
  number(t, "lumped_param", p.tire.lumped_tire_param, positive(1e6));
  number(t, "stiffness_a_front", p.tire.stiffness_a_front, kAny);
  number(t, "stiffness_b_front", p.tire.stiffness_b_front, kAny);
  number(t, "stiffness_a_rear", p.tire.stiffness_a_rear, kAny);
  number(t, "stiffness_b_rear", p.tire.stiffness_b_rear, kAny);
  number(t, "stiffness_unit_n_per_m", p.tire.stiffness_unit_n_per_m, positive(1e8));
  double kpa = p.tire.nominal_pressure_front_pa * 1e-3;
  if (number(t, "nominal_pressure_front_kpa", kpa, positive(10'000.0)))
    p.tire.nominal_pressure_front_pa = kpa * 1e3;
  kpa = p.tire.nominal_pressure_rear_pa * 1e-3;
  if (number(t, "nominal_pressure_rear_kpa", kpa, positive(10'000.0)))
    p.tire.nominal_pressure_rear_pa = kpa * 1e3;
  // C_f, C_r of the torque models (4.2), (5.1) and the EKF-UI; the speed (4.10)-(4.11) takes
  // the same pair unless the speed pair is given (docs/torque.md "The speed pair").
  number(t, "longitudinal_stiffness_front_n", p.vehicle.stiffness_front_n, positive(1e8));
  number(t, "longitudinal_stiffness_rear_n", p.vehicle.stiffness_rear_n, positive(1e8));
  p.speed.stiffness_front_n = p.vehicle.stiffness_front_n;
  p.speed.stiffness_rear_n = p.vehicle.stiffness_rear_n;
  number(t, "speed_stiffness_front_n", p.speed.stiffness_front_n, positive(1e8));
  number(t, "speed_stiffness_rear_n", p.speed.stiffness_rear_n, positive(1e8));
  // sigma of the transient slip (R.1): a tire's relaxation length is a fraction of its
  // circumference; 0 is the text's quasi-static law.
  number(t, "relaxation_length_front_m", p.vehicle.relaxation_length_front_m, non_negative(2.0));
  number(t, "relaxation_length_rear_m", p.vehicle.relaxation_length_rear_m, non_negative(2.0));
  t.finish();
}

}  // namespace tcestd::config::detail
