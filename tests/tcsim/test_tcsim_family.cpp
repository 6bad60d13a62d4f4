// The vehicle family (docs/tcsim.md "The vehicle family"): vehicle 0 is the default plant,
// the draws lie in the documented ranges, differ and repeat, each vehicle is consistent and
// drivable, its bus covers its signals, its maker data loads and keeps the truth out.
#include <catch2/catch.hpp>

#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tcestd/can/signal_codec.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/tcsim/family.hpp"
#include "tcestd/tcsim/simulator.hpp"
#include "tcsim_test_support.hpp"

using namespace tcestd::sim;
using tcestd::est::Role;
using tcsim_test::config;
using tcsim_test::inline_scenario;

namespace {

struct Collect : Sink {
  std::vector<TruthRow> rows;
  std::vector<std::pair<std::int64_t, tcestd::can::Frame>> frames;
  void on_frame(std::int64_t t, const tcestd::can::Frame& f) override { frames.push_back({t, f}); }
  void on_truth(const TruthRow& r) override { rows.push_back(r); }
};

double ball_at(const ActuatorTruth& a, double t) {
  return a.ball_ramp_gain * (((a.cam_h3 * t + a.cam_h2) * t + a.cam_h1) * t + a.cam_h0) +
         a.ball_ramp_offset_m;
}

// A short drive with one engagement: standing, a locked launch, a slipping pull, stop; without
// the key-on end-stop learn, which takes longer than the drive on a slow actuator.
const char* kOneEngagement = R"(
name: family-short
plant: {home_at_start: false}
segments:
  - {duration_s: 0.5, brake: 0.4, clutch: open}
  - {duration_s: 3.0, pedal: 0.45, clutch: lock}
  - {duration_s: 1.5, pedal: 0.2, clutch: open}
)";

}  // namespace

TEST_CASE("vehicle 0 is the default plant, field by field and in its drive") {
  CHECK(draw_vehicle(0) == PlantParams{});
  CHECK(!(draw_vehicle(1) == PlantParams{}));
  const auto run = [](const PlantParams& p) {
    Collect sink;
    Simulator sim(p, inline_scenario(kOneEngagement), 3, config());
    sim.run(sink);
    return sink;
  };
  const Collect a = run(PlantParams{}), b = run(draw_vehicle(0));
  REQUIRE(a.frames.size() == b.frames.size());
  bool same = true;
  for (std::size_t k = 0; k < a.frames.size(); ++k)
    same &= a.frames[k].first == b.frames[k].first &&
            a.frames[k].second.data == b.frames[k].second.data;
  CHECK(same);
}

TEST_CASE("draws are deterministic and independent of each other's order") {
  const PlantParams p7 = draw_vehicle(7);
  draw_vehicle(3);
  CHECK(draw_vehicle(7) == p7);
  const BusLayout b1 = draw_bus(7, p7), b2 = draw_bus(7, draw_vehicle(7));
  CHECK(write_dbc(7, b1) == write_dbc(7, b2));
}

TEST_CASE("vehicles 1-200 lie inside the documented ranges, differ, and vary in structure") {
  std::set<double> masses;
  std::set<int> teeth;
  int counting = 0, expo = 0, ramp = 0, spring = 0, six = 0, above2 = 0, extended = 0, motorola = 0,
      filtered = 0;
  for (std::uint64_t n = 1; n <= 200; ++n) {
    INFO("vehicle " << n);
    const PlantParams p = draw_vehicle(n);
    const auto& t = p.tire;
    const auto& a = p.actuator;
    const auto& c = p.controller;
    const auto& s = p.sensors;
    const auto& pt = p.powertrain;
    const double wb = t.cg_to_front_axle_m + t.cg_to_rear_axle_m;
    // The table of docs/tcsim.md "The vehicle family".
    CHECK(t.mass_kg >= 1750.0);
    CHECK(t.mass_kg <= 3300.0);
    CHECK(wb >= 2.60);
    CHECK(wb <= 3.70);
    CHECK(t.cg_to_rear_axle_m / wb >= 0.50);  // the front axle's static share
    CHECK(t.cg_to_rear_axle_m / wb <= 0.60);
    for (double r : t.unloaded_radius_m) {
      CHECK(r >= 0.327);
      CHECK(r <= 0.420);
    }
    CHECK(t.slip_stiffness_per_load >= 13.0);
    CHECK(t.slip_stiffness_per_load <= 22.0);
    CHECK(t.slip_stiffness_load_sens >= -0.20);
    CHECK(t.slip_stiffness_load_sens <= -0.05);
    CHECK(t.relaxation_length_m >= 0.20);
    CHECK(t.relaxation_length_m <= 0.50);
    CHECK(p.driveline.wheel_inertia_kgm2 >= 0.50);
    CHECK(p.driveline.wheel_inertia_kgm2 <= 1.46);
    CHECK(p.driveline.front_diff_ratio == p.driveline.rear_diff_ratio);
    CHECK(p.driveline.front_diff_ratio >= 2.5);
    CHECK(p.driveline.front_diff_ratio <= 5.0);
    CHECK((pt.gear_count == 6 || pt.gear_count == 8));
    CHECK(pt.gear_ratios[1] >= 3.5);
    CHECK(pt.gear_ratios[1] <= 5.0);
    CHECK(pt.gear_ratios[pt.gear_count] >= 0.62 - 1e-9);
    CHECK(pt.gear_ratios[pt.gear_count] <= 0.87 + 1e-9);
    for (int k = 2; k <= pt.gear_count; ++k) CHECK(pt.gear_ratios[k] < pt.gear_ratios[k - 1]);
    CHECK(pt.tc_ratio[0] >= 1.8);
    CHECK(pt.tc_ratio[0] <= 2.4);
    CHECK(a.theta2_max_rad >= 1.2);
    CHECK(a.theta2_max_rad <= 3.2);
    CHECK(a.ball_ramp_gain >= 0.15);
    CHECK(a.ball_ramp_gain <= 0.40);
    CHECK(a.clutch_stiffness_n_per_m >= 1.2e7);
    CHECK(a.clutch_stiffness_n_per_m <= 3.0e7);
    CHECK(a.spring_knee_m >= 0.01e-3);
    CHECK(a.spring_knee_m <= 0.08e-3);
    CHECK(a.efficiency_forward >= 0.55);
    CHECK(a.efficiency_forward <= 0.80);
    CHECK(a.efficiency_backward >= 0.40);
    CHECK(a.efficiency_backward < a.efficiency_forward);
    CHECK(a.torque_constant_nm_per_a >= 0.015 * 0.95);
    CHECK(a.torque_constant_nm_per_a <= 0.080 * 1.05);
    CHECK(p.clutch.mu0 >= 0.08);
    CHECK(p.clutch.mu0 <= 0.12);
    CHECK(p.clutch.mu1 > p.clutch.mu0);
    CHECK(s.tone_wheel_teeth >= 44);
    CHECK(s.tone_wheel_teeth <= 100);
    CHECK(s.runout_amplitude >= 0.005);
    CHECK(s.runout_amplitude <= 0.06);
    CHECK((s.cam_adc_step_v == 5.0 / 1024.0 || s.cam_adc_step_v == 5.0 / 4096.0));
    CHECK(std::fabs(s.engine_torque_gain_error) <= 0.06);
    CHECK(c.kp_v_per_rad > 0.0);
    // The rest of the table, as (value, low, high).
    const auto& cl = p.clutch;
    const auto& d = p.driveline;
    const double w_pitch = std::sqrt(t.pitch_stiffness_nm_per_rad / t.pitch_inertia_kgm2);
    const double rows[][3] = {
        {t.sprung_fraction, 0.82, 0.90},
        {t.sprung_cg_height_m, 0.55, 0.90},
        {t.unsprung_cg_height_m, 0.30, 0.42},
        {w_pitch / (2.0 * std::numbers::pi), 1.0, 1.6},
        {t.drag_product_kg_per_m, 0.60, 1.50},
        {t.rolling_f0, 0.008, 0.015},
        {t.rolling_f2_s2_per_m2, 3.0e-7, 8.0e-7},
        {t.radius_growth_coeff, 0.5e-3, 2.0e-3},
        {t.stiffness_a, 3.8e-4, 5.0e-4},
        {t.stiffness_b, 3.0, 4.2},
        {t.effective_radius_factor, 0.28, 0.34},
        {t.cold_pressure_kpa[0], 210.0 * 0.97, 290.0 * 1.03},
        {t.mf_c, 1.45, 1.75},
        {t.mf_e, -0.20, 0.40},
        {t.mf_mu_peak, 0.95, 1.15},
        {pt.engine_inertia_kgm2, 0.12, 0.30},
        {*std::max_element(pt.full_load_nm.begin(), pt.full_load_nm.end()) / t.mass_kg, 0.14, 0.21},
        {pt.turbine_inertia_kgm2, 0.04, 0.09},
        {pt.output_inertia_kgm2, 0.03, 0.07},
        {d.front_shaft_inertia_kgm2, 0.015, 0.045},
        {d.brake_lag_s, 0.08, 0.16},
        {static_cast<double>(cl.surfaces), 8.0, 16.0},
        {cl.inner_radius_m, 0.045, 0.065},
        {cl.outer_radius_m - cl.inner_radius_m, 0.012, 0.022},
        {cl.mu1 - cl.mu0, 0.010, 0.040},
        {cl.mu_s0_rpm, 3.0, 10.0},
        {cl.mu_per_rpm, 0.0, 2.0e-4},
        {cl.mu_temp_coeff_per_k, 0.5e-3, 2.5e-3},
        {cl.mu_static - cl.mu0, 0.0, 0.015},
        {a.spring_progression_per_m, 0.0, 200.0},
        {a.touchpoint_initial_m, 1.0e-3, 2.2e-3},
        {a.friction_coulomb_n, 20.0, 80.0},
        {a.wear_per_engagement_m, 0.2e-6, 0.8e-6},
        {a.wear_per_kj_m, 0.02e-6, 0.10e-6},
        {a.touchpoint_temp_coeff_m_per_k, -0.40e-6, -0.10e-6},
        {a.motor_resistance_ohm, 0.15 * 0.93, 0.40 * 1.07},
        {a.reduction_ratio, 10.0, 400.0},
        {a.cam_sensor_gain_v_per_rad * a.theta2_max_rad, 3.0, 4.2},
        {c.kp_v_per_rad / (a.back_emf_v_s_per_rad * a.reduction_ratio), 25.0, 45.0},
        {c.ki_v_per_rad_s / c.kp_v_per_rad, 4.0, 9.0},
        {c.kd_v_s_per_rad / c.kp_v_per_rad, 0.008, 0.020},
        {s.tooth_pitch_error_sd, 0.0005, 0.003},
        {s.edge_jitter_sd_s, 0.5e-6, 3.0e-6},
        {s.abs_filter_tau_s, 0.0, 0.015},
        {s.accel_bias_mps2, 0.01, 0.08},
        {s.accel_tau_s, 0.005, 0.025},
        {s.engine_torque_shift_error, 0.10, 0.60},
        {s.cam_noise_sd_v, 0.001, 0.005},
    };
    for (std::size_t k = 0; k < std::size(rows); ++k) {
      INFO("table row " << k << ": " << rows[k][0] << " in [" << rows[k][1] << ", " << rows[k][2]
                        << "]");
      CHECK(rows[k][0] >= rows[k][1] - 1e-12);
      CHECK(rows[k][0] <= rows[k][2] + 1e-12);
    }
    // Consistency: the cam rises over its whole range, the touchpoint lies inside it with the
    // standby angle below and the largest request above, and the end stop loads the pack.
    for (int k = 1; k <= 50; ++k) {
      const double t0 = a.theta2_max_rad * (k - 1) / 50.0, t1 = a.theta2_max_rad * k / 50.0;
      CHECK(ball_at(a, t1) > ball_at(a, t0));
    }
    CHECK(ball_at(a, c.standby_theta2_rad) < a.touchpoint_initial_m - 0.3e-3);
    CHECK(c.standby_theta2_rad > a.theta2_min_rad);
    CHECK(ball_at(a, c.max_theta2_rad) > a.touchpoint_initial_m + 1.0e-3);
    CHECK(c.max_theta2_rad < a.theta2_max_rad);
    // The cam sensor's span stays inside 0-5 V.
    CHECK(a.cam_sensor_offset_v > 0.2);
    CHECK(a.cam_sensor_offset_v + a.cam_sensor_gain_v_per_rad * a.theta2_max_rad < 4.95);
    // The engine can move the mass: first gear at the converter's stall gives 0.3 g or more.
    const double peak = *std::max_element(pt.full_load_nm.begin(), pt.full_load_nm.end());
    const double f_first = peak * pt.gear_ratios[1] * pt.tc_ratio[0] * p.driveline.rear_diff_ratio /
                           t.unloaded_radius_m[0];
    CHECK(f_first > 0.3 * t.mass_kg * kGravity);
    // The motor's stall torque exceeds the load of the lock request by the controller's model.
    const double xb_lock =
        std::min(c.nominal_ball_offset_m + c.nominal_ball_gain_m_per_rad * c.max_theta2_rad,
                 a.touchpoint_initial_m +
                     c.lock_request_nm / (c.nominal_surfaces * c.nominal_mu * c.nominal_radius_m *
                                          c.nominal_stiffness_n_per_m));
    CHECK(xb_lock > a.touchpoint_initial_m);
    masses.insert(t.mass_kg);
    teeth.insert(s.tone_wheel_teeth);
    counting += s.abs_method == AbsSpeedMethod::kCountingWindow;
    filtered += s.abs_filter_tau_s > 0.0;
    expo += t.law == TireLaw::kExponential;
    ramp += c.profile == ReferenceProfile::kRateLimited;
    spring += c.release == ReleaseStrategy::kSpringReturn;
    six += pt.gear_count == 6;
    above2 += a.theta2_max_rad > 2.0;
    // The bus: ids unique and clear of the outputs, scales covering the signals.
    const BusLayout bus = draw_bus(n, p);
    std::set<std::pair<std::uint32_t, bool>> ids;
    for (const BusMessage& m : bus.messages) {
      CHECK(ids.insert({m.id, m.extended}).second);
      if (m.extended) {
        CHECK(m.id <= 0x1FFFFFFFu);
        ++extended;
      } else {
        CHECK(m.id <= 0x7FFu);
        CHECK((m.id < 0x6A0u || m.id > 0x6A6u));
      }
      motorola += m.motorola;
      std::uint64_t used = 0;
      for (const BusSignal& sg : m.signals) {
        // Bits inside the 8-byte frame and not shared with another signal.
        const int nbytes = (sg.bits + 7) / 8;
        const int first =
            m.motorola ? (sg.start_bit - (sg.bits - 1 - 8 * (nbytes - 1))) / 8 : sg.start_bit / 8;
        CHECK(first + nbytes <= 8);
        for (int b = first; b < first + nbytes; ++b) {
          CHECK((used & (1ull << b)) == 0);
          used |= 1ull << b;
        }
        double need_lo = 0.0, need_hi = 0.0;
        const double r_min =
            *std::min_element(t.unloaded_radius_m.begin(), t.unloaded_radius_m.end());
        const double si_per_unit = sg.unit == "rpm" ? 2.0 * std::numbers::pi / 60.0
                                   : sg.unit == "deg/s" || sg.unit == "deg"
                                       ? std::numbers::pi / 180.0
                                   : sg.unit == "g"   ? kGravity
                                   : sg.unit == "mV"  ? 1e-3
                                   : sg.unit == "bar" ? 100.0
                                   : sg.unit == "psi" ? 6.894757293168
                                                      : 1.0;  // kPa stays kPa here
        if (sg.role.rfind("wheel_speed", 0) == 0) need_hi = 70.0 / r_min;
        if (sg.role == "engine_torque") {
          need_lo = -pt.friction_nm - 20.0;
          need_hi = 1.2 * peak + 10.0;
        }
        if (sg.role == "torque_ratio") need_hi = pt.gear_ratios[1] * pt.tc_ratio[0];
        if (sg.role == "cam_position")
          need_hi = a.cam_sensor_offset_v + a.cam_sensor_gain_v_per_rad * a.theta2_max_rad;
        if (sg.role == "motor_voltage") need_lo = -a.supply_voltage_v, need_hi = a.supply_voltage_v;
        if (sg.role == "accel_x") need_lo = -15.0, need_hi = 15.0;
        if (sg.role.rfind("tire_pressure", 0) == 0) need_hi = 400.0;
        if (sg.role == "gear") need_hi = pt.gear_count;
        if (sg.role == "engine_speed" || sg.role == "turbine_speed")
          need_hi = pt.rev_limit_rpm * 2.0 * std::numbers::pi / 60.0;
        if (sg.role == "converter_locked") need_hi = 1.0;
        if (sg.role == "ref:speed") need_hi = 70.0;
        if (sg.role == "ref:torque") {
          need_hi = 0.6 * peak * pt.gear_ratios[1] * pt.tc_ratio[0];
          need_lo = -need_hi;
        }
        INFO(m.name << "." << sg.name << " [" << sg.minimum() << ", " << sg.maximum() << "] "
                    << sg.unit);
        CHECK(sg.minimum() * si_per_unit <= need_lo);
        CHECK(sg.maximum() * si_per_unit >= need_hi);
      }
    }
  }
  CHECK(masses.size() == 200);
  CHECK(teeth.size() >= 6);
  // Each structural variant occurs, and not always.
  for (int k : {counting, filtered, expo, ramp, spring, six}) {
    CHECK(k > 20);
    CHECK(k < 180);
  }
  CHECK(above2 > 50);
  CHECK(extended > 100);
  CHECK(motorola > 300);
}

TEST_CASE(
    "the maker data loads strictly, lies within its drawing tolerances and is not the plant") {
  std::ifstream in(TCESTD_SOURCE_DIR "/config/examples/example_4wd.yaml");
  std::stringstream example;
  example << in.rdbuf();
  char dir_template[] = "/tmp/tcsim-family-XXXXXX";
  REQUIRE(mkdtemp(dir_template) != nullptr);
  const std::filesystem::path dir(dir_template);
  for (std::uint64_t n : {1, 2, 3, 4, 5}) {
    INFO("vehicle " << n);
    const PlantParams p = draw_vehicle(n);
    const BusLayout bus = draw_bus(n, p);
    const std::string stem = "vehicle-" + std::to_string(n);
    std::ofstream(dir / (stem + ".dbc")) << write_dbc(n, bus);
    std::ofstream(dir / (stem + ".yaml"))
        << write_design_yaml(n, p, bus, example.str(), stem + ".dbc");
    tcestd::config::LoadOptions strict;
    strict.strict_dbc = true;
    const auto lr = tcestd::config::load_config((dir / (stem + ".yaml")).string(), strict);
    for (const auto& e : lr.errors) INFO(e.to_string());
    REQUIRE(lr.ok());
    CHECK(lr.warnings.empty());
    const auto& c = lr.config;
    const auto within = [](double design, double truth, double rel) {
      return design != truth && std::fabs(design / truth - 1.0) <= rel + 1e-6;
    };
    CHECK(within(c.pipeline.vehicle.mass_kg, p.tire.mass_kg, 0.03));
    CHECK(within(c.actuator.clutch_stiffness_n_per_m, p.actuator.clutch_stiffness_n_per_m, 0.10));
    CHECK(within(c.actuator.torque_constant_nm_per_a, p.actuator.torque_constant_nm_per_a, 0.05));
    CHECK(within(c.actuator.motor_resistance_ohm, p.actuator.motor_resistance_ohm, 0.07));
    CHECK(c.actuator.nominal_touchpoint_m <= p.actuator.touchpoint_initial_m);
    CHECK(c.actuator.nominal_touchpoint_m >= p.actuator.touchpoint_initial_m - 0.1e-3);
    // The converter's drawing: the plant's speed ratios, TR - 1 within 5 % of the plant's.
    const auto& cv = c.pipeline.driveline.converter;
    REQUIRE(cv.points == p.powertrain.tc_sr.size());
    CHECK(cv.speed_ratio[1] == Approx(p.powertrain.tc_sr[1]));
    CHECK(within(cv.torque_ratio[0] - 1.0, p.powertrain.tc_ratio[0] - 1.0, 0.05 + 1e-5));
    // Every input role on the drawn bus: the message's identifier and frame format; the
    // converter's speeds (TRANS_SPEEDS) are on the bus, the file names the torque ratio.
    int roles = 0, protected_signals = 0;
    for (const BusMessage& m : bus.messages)
      for (const BusSignal& sg : m.signals) {
        if (sg.role.rfind("ref:", 0) == 0) continue;
        if (sg.role.rfind("integrity:", 0) == 0) {
          // A counter or checksum the family drew: declared for its message, at its bits.
          const auto it = std::find_if(c.integrity.begin(), c.integrity.end(), [&](const auto& e) {
            return e.id == m.id && e.extended == m.extended;
          });
          REQUIRE(it != c.integrity.end());
          const bool counter = sg.role == "integrity:counter";
          CHECK((counter ? it->spec.counter.field : it->spec.checksum.field).start_bit ==
                sg.start_bit);
          if (!counter) CHECK(it->spec.checksum.algorithm != tcestd::can::ChecksumAlgorithm::kNone);
          ++protected_signals;
          continue;
        }
        bool found = false;
        for (std::size_t r = 0; r < tcestd::est::kRoleCount; ++r)
          if (tcestd::est::kRoleNames[r] == sg.role) {
            found = true;
            const auto& src = c.inputs[r].source;
            if (m.name == "TRANS_SPEEDS") {
              CHECK_FALSE(c.inputs[r].configured);
              continue;
            }
            CHECK(c.inputs[r].configured);
            CHECK(src.id == m.id);
            CHECK(src.extended == m.extended);
            CHECK(src.period_ns == m.period_ms * 1'000'000ll);
          }
        CHECK(found);
        ++roles;
      }
    CHECK(roles == 19);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE(
    "family vehicles drive: they move, engage and open the clutch, read their wheels, close the "
    "energy ledger") {
  // Vehicles 1-5 and the first of 6-200 with each structural variant not yet among them.
  std::vector<std::uint64_t> ns = {1, 2, 3, 4, 5};
  const auto variant = [](const PlantParams& p) {
    return std::array<int, 5>{static_cast<int>(p.sensors.abs_method),
                              p.sensors.abs_filter_tau_s > 0.0, static_cast<int>(p.tire.law),
                              static_cast<int>(p.controller.profile),
                              static_cast<int>(p.controller.release)};
  };
  std::set<std::pair<int, int>> seen;
  for (std::uint64_t n : ns)
    for (int k = 0; k < 5; ++k) seen.insert({k, variant(draw_vehicle(n))[k]});
  for (std::uint64_t n = 6; n <= 200 && seen.size() < 10; ++n) {
    const auto v = variant(draw_vehicle(n));
    bool fresh = false;
    for (int k = 0; k < 5; ++k) fresh |= seen.insert({k, v[k]}).second;
    if (fresh) ns.push_back(n);
  }
  REQUIRE(seen.size() == 10);
  const auto& cfg = config();
  const auto& ws = cfg.role(Role::kWheelSpeedFl).source;
  for (std::uint64_t n : ns) {
    INFO("vehicle " << n);
    const PlantParams p = draw_vehicle(n);
    Collect sink;
    Simulator sim(p, inline_scenario(kOneEngagement), 1, cfg);
    const double ke0 = sim.vehicle().kinetic_energy();
    sim.run(sink);
    const Vehicle& v = sim.vehicle();
    const EnergyLedger& e = v.energy();
    const double out = (v.kinetic_energy() - ke0) + e.potential + e.converter + e.clutches +
                       e.brakes + e.tires + e.rolling + e.drag + e.gearbox + e.constraint;
    INFO("engine " << e.engine << " J, accounted " << out << " J");
    REQUIRE(e.engine > 1e4);
    CHECK(std::fabs(e.engine - out) < 1e-3 * e.engine);  // the vehicle test's 0.1 %
    double v_max = 0.0, f_max = 0.0;
    for (const TruthRow& r : sink.rows) {
      v_max = std::max(v_max, r.v_mps);
      f_max = std::max(f_max, r.f_n_n);
    }
    CHECK(v_max > 3.0);
    CHECK(sim.actuator().engagements() == 1);
    CHECK(f_max > 2000.0);
    CHECK(sink.rows.back().f_n_n <= 0.0);  // opened again
    // The ABS speed of the front left wheel against the true one above 3 m/s.
    std::vector<double> err;
    std::size_t row = 0;
    for (const auto& [t, f] : sink.frames) {
      if (f.id != ws.id) continue;
      while (row + 1 < sink.rows.size() && sink.rows[row + 1].time_ns <= t) ++row;
      const TruthRow& r = sink.rows[row];
      if (r.v_mps < 3.0) continue;
      const double meas =
          *tcestd::can::decode(ws.layout, f.data.data(), f.len) * ws.si_scale + ws.si_offset;
      err.push_back(std::fabs(meas / r.wheel_radps[0] - 1.0));
    }
    REQUIRE(err.size() > 100);
    std::sort(err.begin(), err.end());
    INFO("ABS error median " << err[err.size() / 2] << ", 95th percentile "
                             << err[err.size() * 95 / 100]);
    CHECK(err[err.size() / 2] < 0.01);
    CHECK(err[err.size() * 95 / 100] < 0.05);
  }
}
