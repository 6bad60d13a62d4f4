// The maker's design data of vehicle n (family.hpp write_design_yaml): the example
// configuration with the vehicle's design values within their drawing tolerances, its inputs
// on the drawn bus.
#include "tcestd/tcsim/family.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "family_draw.hpp"

namespace tcestd::sim {

using namespace family;

namespace {

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

void set(YAML::Node parent, const char* key, const std::string& value, const std::string& where) {
  if (!parent[key]) throw std::runtime_error("example configuration has no " + where + "." + key);
  parent[key] = value;
}

// The bus's counters and checksums as the configuration's `integrity` list; not a sequence when
// the bus has none.
YAML::Node design_integrity(const BusLayout& bus) {
  YAML::Node list;
  for (const BusMessage& m : bus.messages) {
    YAML::Node e(YAML::NodeType::Map);
    for (const BusSignal& s : m.signals) {
      YAML::Node field(YAML::NodeType::Map);
      field.SetStyle(YAML::EmitterStyle::Flow);
      if (s.role == "integrity:counter") {
        field["signal"] = s.name;
        e["counter"] = field;
      } else if (s.role == "integrity:checksum") {
        field["algorithm"] = m.checksum;
        field["signal"] = s.name;
        if (m.checksum_init != 0) field["init"] = m.checksum_init;
        if (m.checksum_id_length) {
          field["include_id"] = true;
          field["include_length"] = true;
        }
        e["checksum"] = field;
      }
    }
    if (e.size() == 0) continue;
    YAML::Node entry(YAML::NodeType::Map);
    entry["message"] = m.name;
    for (const char* k : {"counter", "checksum"})
      if (e[k]) entry[k] = e[k];
    list.push_back(entry);
  }
  return list;
}

}  // namespace

std::string write_design_yaml(std::uint64_t n, const PlantParams& p, const BusLayout& bus,
                              const std::string& example_yaml, const std::string& dbc_file) {
  YAML::Node root = YAML::Load(example_yaml);
  for (const char* k : {"vehicle", "tires", "actuator", "inputs", "estimators"})
    if (!root[k] || !root[k].IsMap())
      throw std::runtime_error(std::string("example configuration has no '") + k + "' mapping");
  Rng r = vstream(n, kDesign);
  root["dbc"] = dbc_file;

  // Inputs: every role by the DBC's message and signal (period from GenMsgCycleTime), but
  // TRANS_SPEEDS's: the bus has a torque ratio, and the drive's frames stay those of a bus
  // without them (docs/tcsim.md, "The vehicle family").
  YAML::Node inputs(YAML::NodeType::Map);
  for (const BusMessage& m : bus.messages)
    for (const BusSignal& s : m.signals) {
      if (s.role.rfind("ref:", 0) == 0 || s.role.rfind("integrity:", 0) == 0 ||
          m.name == "TRANS_SPEEDS")
        continue;
      YAML::Node e(YAML::NodeType::Map);
      e.SetStyle(YAML::EmitterStyle::Flow);
      e["message"] = m.name;
      e["signal"] = s.name;
      if (s.role == "accel_x") e["timeout_ms"] = 5 * m.period_ms;
      if (s.role == "tire_pressure_front" || s.role == "tire_pressure_rear")
        e["timeout_ms"] = 3 * m.period_ms;
      inputs[s.role] = e;
    }
  root["inputs"] = inputs;
  if (const YAML::Node integrity = design_integrity(bus); integrity.IsSequence())
    root["integrity"] = integrity;

  // Vehicle: design values within their drawing tolerance of the plant's.
  const TireBodyTruth& tb = p.tire;
  YAML::Node v = root["vehicle"];
  char name[64];
  std::snprintf(name, sizeof name, "tcsim-vehicle-%llu", static_cast<unsigned long long>(n));
  set(v, "name", name, "vehicle");
  set(v, "mass_kg", num(tol(r, tb.mass_kg, 0.03)), "vehicle");
  const double wb = tb.cg_to_front_axle_m + tb.cg_to_rear_axle_m;
  const double lf = tol(r, tb.cg_to_front_axle_m, 0.03);
  set(v, "cg_to_front_axle_m", num(lf), "vehicle");
  set(v, "cg_to_rear_axle_m", num(wb - lf), "vehicle");  // the wheelbase is exact
  set(v, "front_diff_ratio", num(p.driveline.front_diff_ratio), "vehicle");
  set(v, "rear_diff_ratio", num(p.driveline.rear_diff_ratio), "vehicle");
  // J_f of (4.2) per axle: both wheels with the shaft behind the differential.
  const double jf = 2.0 * p.driveline.wheel_inertia_kgm2;
  set(v, "front_inertia_kgm2", num(tol(r, jf, 0.10)), "vehicle");
  set(v, "rear_inertia_kgm2", num(tol(r, jf, 0.10)), "vehicle");
  set(v, "drag_product_kg_per_m", num(tol(r, tb.drag_product_kg_per_m, 0.05)), "vehicle");
  set(v, "rolling_a", num(tol(r, tb.rolling_f0, 0.10)), "vehicle");
  set(v, "rolling_b_s2_per_m2", num(tol(r, tb.rolling_f2_s2_per_m2, 0.10)), "vehicle");
  // A tire's rolling resistance is a moment at its wheel (the plant's M_y): physics the maker
  // states, not a value with a tolerance. The differentials are lossless in the plant, so
  // their efficiencies stay the example's 1.
  set(v, "rolling_resistance", "wheels", "vehicle");
  YAML::Node gears(YAML::NodeType::Sequence);
  gears.SetStyle(YAML::EmitterStyle::Flow);
  for (int k = 1; k <= p.powertrain.gear_count; ++k)
    gears.push_back(num(p.powertrain.gear_ratios[k]));
  v["gear_ratios"] = gears;
  // The converter's characteristic as its maker draws it: the speed ratios exact, TR - 1
  // within 5 % of the plant's (one factor for the whole curve), from a stream of its own.
  Rng rc = vstream(n, kConverterDesign);
  const double tr_scale = tol(rc, 1.0, 0.05);
  YAML::Node conv(YAML::NodeType::Map), sr(YAML::NodeType::Sequence), tr(YAML::NodeType::Sequence);
  sr.SetStyle(YAML::EmitterStyle::Flow);
  tr.SetStyle(YAML::EmitterStyle::Flow);
  for (std::size_t k = 0; k < p.powertrain.tc_sr.size(); ++k) {
    sr.push_back(num(p.powertrain.tc_sr[k]));
    tr.push_back(num(1.0 + (p.powertrain.tc_ratio[k] - 1.0) * tr_scale));
  }
  conv["speed_ratio"] = sr;
  conv["torque_ratio"] = tr;
  v["converter"] = conv;

  // Tires: the size's radius (unworn), (4.16)'s coefficients, the placard pressure.
  YAML::Node t = root["tires"];
  double r_new = 0.0, p_cold = 0.0;
  for (int k = 0; k < 4; ++k) {
    r_new = std::max(r_new, tb.unloaded_radius_m[k]);
    p_cold += 0.25 * tb.cold_pressure_kpa[k];
  }
  r_new = tol(r, r_new + 0.0015, 0.005);
  set(t, "undeformed_radius_front_m", num(r_new), "tires");
  set(t, "undeformed_radius_rear_m", num(r_new), "tires");
  const double a_f = tol(r, tb.stiffness_a, 0.05), b_f = tol(r, tb.stiffness_b, 0.05);
  set(t, "stiffness_a_front", num(a_f), "tires");
  set(t, "stiffness_b_front", num(b_f), "tires");
  set(t, "stiffness_a_rear", num(a_f), "tires");
  set(t, "stiffness_b_rear", num(b_f), "tires");
  const double placard = std::round(tol(r, p_cold, 0.03));
  set(t, "nominal_pressure_front_kpa", num(placard), "tires");
  set(t, "nominal_pressure_rear_kpa", num(placard), "tires");
  // C_f, C_r: the tire's slip stiffness at the static axle loads, +-15 %.
  const double fz_f = tb.mass_kg * kGravity * tb.cg_to_rear_axle_m / wb;
  const double fz_r = tb.mass_kg * kGravity * tb.cg_to_front_axle_m / wb;
  set(t, "longitudinal_stiffness_front_n", num(tol(r, tb.slip_stiffness_per_load * fz_f, 0.15)),
      "tires");
  set(t, "longitudinal_stiffness_rear_n", num(tol(r, tb.slip_stiffness_per_load * fz_r, 0.15)),
      "tires");

  // Actuator: the motor's datasheet (within its tolerance of the unit), the cam drawing, the
  // nominal spring rate, the pack's coordinate; no wear, no drift.
  const ActuatorTruth& a = p.actuator;
  YAML::Node ac = root["actuator"];
  set(ac, "motor_inertia_kgm2", num(tol(r, a.motor_inertia_kgm2, 0.10)), "actuator");
  set(ac, "motor_damping_nms", num(tol(r, a.motor_damping_nms, 0.15)), "actuator");
  set(ac, "motor_resistance_ohm", num(tol(r, a.motor_resistance_ohm, 0.07)), "actuator");
  set(ac, "motor_inductance_h", num(tol(r, a.motor_inductance_h, 0.10)), "actuator");
  const double kt = tol(r, a.torque_constant_nm_per_a, 0.05);
  set(ac, "torque_constant_nm_per_a", num(kt), "actuator");
  set(ac, "back_emf_v_s_per_rad", num(kt), "actuator");
  set(ac, "supply_voltage_v", num(a.supply_voltage_v), "actuator");
  set(ac, "reduction_ratio", num(a.reduction_ratio), "actuator");
  const double eta = tol(r, 0.5 * (a.efficiency_forward + a.efficiency_backward), 0.05);
  const double eta3 = std::cbrt(eta);
  set(ac, "reduction_efficiency", num(eta3), "actuator");
  set(ac, "lever_efficiency", num(eta3), "actuator");
  set(ac, "ramp_efficiency", num(eta3), "actuator");
  set(ac, "lever_ratio", "1", "actuator");
  const double lift = tol(r, 1.0, 0.01);  // profile tolerance: the lift within +-1 %
  YAML::Node cam(YAML::NodeType::Sequence);
  cam.SetStyle(YAML::EmitterStyle::Flow);
  for (double h : {a.cam_h0, a.cam_h1, a.cam_h2, a.cam_h3}) cam.push_back(num(lift * h));
  ac["cam_poly_m"] = cam;
  const double k_br = tol(r, a.ball_ramp_gain, 0.02);
  const double b_br = a.ball_ramp_offset_m + 0.05e-3 * r.uniform(-1.0, 1.0);
  set(ac, "ball_ramp_gain", num(k_br), "actuator");
  set(ac, "ball_ramp_offset_m", num(b_br), "actuator");
  // The design touchpoint (an unworn pack: 0-0.1 mm short of this unit's) and the cam angle there.
  const double x_c0 = a.touchpoint_initial_m - r.uniform(0.0, 0.1e-3);
  const auto xb_design = [&](double th) {
    return k_br * lift * (((a.cam_h3 * th + a.cam_h2) * th + a.cam_h1) * th + a.cam_h0) + b_br;
  };
  const double th_c0 = invert(xb_design, x_c0, a.theta2_min_rad, a.theta2_max_rad);
  const double g1 = lift * cam_slope_at(a, th_c0);
  set(ac, "cam_slope_m_per_rad", num(g1), "actuator");
  set(ac, "cam_intercept_m", num((xb_design(th_c0) - b_br) / k_br - g1 * th_c0), "actuator");
  set(ac, "operating_cam_rad", num(th_c0), "actuator");
  const double k_c = tol(r, a.clutch_stiffness_n_per_m, 0.10);
  set(ac, "clutch_stiffness_n_per_m", num(k_c), "actuator");
  // The spring drawing's progression k_c2 of F_N = k_c e (1 + k_c2 e), +-10 % like its rate.
  Rng rsp = vstream(n, kDesignSpring);
  set(ac, "clutch_spring_progression_per_m", num(tol(rsp, a.spring_progression_per_m, 0.10)),
      "actuator");
  // The drawing's knee e_k of the soft first contact, +-20 %: a knee is less sharp a figure
  // than a rate. Drawn last on the spring's stream, so no other design value moves.
  set(ac, "clutch_spring_knee_m", num(tol(rsp, a.spring_knee_m, 0.20)), "actuator");
  set(ac, "nominal_touchpoint_m", num(x_c0), "actuator");
  // (2.15) with r_b tan(beta) / i_s = k_br k_cam, so it equals the load stiffness by virtual
  // work, K = k_c (k_br g')^2 / (i_r^2 eta), at the operating angle.
  const double r_b = 0.05;
  set(ac, "ball_orbit_radius_m", num(r_b), "actuator");
  set(ac, "ramp_angle_deg", num(std::atan(k_br * g1 / r_b) * 180.0 / kPi), "actuator");
  set(ac, "load_stiffness_nm_per_rad",
      num(k_c * (k_br * g1) * (k_br * g1) / (a.reduction_ratio * a.reduction_ratio * eta)),
      "actuator");
  const double cam_off = a.cam_sensor_offset_v + 0.010 * r.uniform(-1.0, 1.0);
  const double cam_gain = tol(r, a.cam_sensor_gain_v_per_rad, 0.01);
  set(ac, "cam_sensor_offset_v", num(cam_off), "actuator");
  set(ac, "cam_sensor_gain_v_per_rad", num(cam_gain), "actuator");

  // Estimators: the example's (the project's defaults), with the keys that are this
  // vehicle's geometry.
  YAML::Node es = root["estimators"];
  set(es["clutch_state"], "open_below_cam_v", num(cam_off + cam_gain * th_c0),
      "estimators.clutch_state");
  YAML::Node tp = es["touchpoint"];
  set(tp, "touchpoint_min_m", num(x_c0 - 0.5e-3), "estimators.touchpoint");
  set(tp, "touchpoint_max_m", num(x_c0 + 1.0e-3), "estimators.touchpoint");
  const ClutchTruth& c = p.clutch;
  YAML::Node fr = es["friction"];
  set(fr, "surfaces", num(c.surfaces), "estimators.friction");
  set(fr, "inner_radius_m", num(c.inner_radius_m + 0.2e-3 * r.uniform(-1.0, 1.0)),
      "estimators.friction");
  set(fr, "outer_radius_m", num(c.outer_radius_m + 0.2e-3 * r.uniform(-1.0, 1.0)),
      "estimators.friction");
  set(fr["table"], "initial_value", num(tol(r, 0.5 * (c.mu0 + c.mu1), 0.10)),
      "estimators.friction.table");

  YAML::Emitter em;
  em << root;
  std::string refs;
  for (const BusMessage& m : bus.messages)
    for (const BusSignal& s : m.signals) {
      if (s.role == "ref:speed") refs += "#   --speed-ref " + m.name + "." + s.name + "\n";
      if (s.role == "ref:torque") refs += "#   --torque-ref " + m.name + "." + s.name + "\n";
    }
  std::snprintf(name, sizeof name, "%llu", static_cast<unsigned long long>(n));
  return std::string("# tcsim vehicle ") + name + ": the maker's design data (tcsim --vehicle " +
         name +
         " --write-vehicle DIR), values within their\n"
         "# drawing tolerances of the vehicle's own (docs/tcsim.md, The vehicle family). The "
         "estimator sections\n# are config/examples/example_4wd.yaml's, with this vehicle's "
         "geometry.\n# The calibration car's reference instruments, for tcestd calibrate:\n" +
         refs + em.c_str() + "\n";
}

}  // namespace tcestd::sim
