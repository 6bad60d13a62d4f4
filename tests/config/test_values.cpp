// The example loads, and a wrong value is one error naming the file, line and column and
// what was expected: unknown keys, types, bounds, NaN.
#include "config_test_support.hpp"

TEST_CASE("the example configuration loads with its DBC", "[config]") {
  const auto res = load_config(kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& c = res.config;
  REQUIRE(c.vehicle_name == "example-4wd-pickup");
  REQUIRE(c.interfaces == std::vector<std::string>{"can0"});
  const auto& fl = c.role(Role::kWheelSpeedFl);
  REQUIRE(fl.configured);
  REQUIRE(fl.source.id == 0x0B0);
  REQUIRE(fl.source.layout.length == 16);
  REQUIRE(fl.source.period_ns == 10'000'000);    // GenMsgCycleTime
  REQUIRE(fl.source.timeout_ns == 100'000'000);  // ten periods by default
  REQUIRE(c.role(Role::kAccelX).source.timeout_ns == 50'000'000);
  const auto& cam = c.role(Role::kCamPosition);
  REQUIRE(cam.source.layout.order == tcestd::can::ByteOrder::kMotorola);
  const auto& tp = c.role(Role::kTirePressureFront);
  REQUIRE(tp.source.si_scale == Approx(1000.0));  // kPa -> Pa
  REQUIRE(c.role(Role::kBrakeSwitch).source.layout.start_bit == 48);
  REQUIRE(c.pipeline.speed.vehicle.mass_kg == 2949.0);
  REQUIRE(c.pipeline.tire.vehicle.mass_kg == 2949.0);
  REQUIRE(c.pipeline.driveline.gear_count == 8);
  REQUIRE(c.actuator.ramp_angle_rad == Approx(5.0 * 3.14159265358979 / 180.0));
  REQUIRE(c.tick.period_ns == 10'000'000);
  REQUIRE_FALSE(c.tick.triggered);
}

TEST_CASE("unknown keys are errors at their position", "[config]") {
  const std::string t = mutate("  mass_kg: 2949", "  mass_kgs: 2949");
  const auto e = one_error(t, "unknown key 'mass_kgs' in 'vehicle'");
  REQUIRE(e.line == line_of(t, "mass_kgs"));
  REQUIRE(e.column == 3);
}

TEST_CASE("wrong types say what was expected", "[config]") {
  const std::string t = mutate("  mass_kg: 2949", "  mass_kg: heavy");
  const auto e = one_error(t, "expected a number for 'vehicle.mass_kg'");
  REQUIRE(e.line == line_of(t, "heavy"));
  REQUIRE(e.column == 12);
  one_error(mutate("    signed: false", "    signed: maybe"), "expected true or false");
  one_error(mutate("  interfaces: [can0]", "  interfaces: can0"), "non-empty list");
}

TEST_CASE("missing required roles are named", "[config]") {
  const std::string t =
      mutate("  wheel_speed_rl: {message: WHEEL_SPEEDS, signal: WHL_SPD_RL}\n", "");
  one_error(t, "missing required input 'wheel_speed_rl'");
  one_error(mutate("  accel_x: {message: VEH_DYNAMICS, signal: LONG_ACCEL, timeout_ms: 50}",
                   "  accel_x: absent"),
            "'accel_x' is required and cannot be absent");
}

TEST_CASE("optional roles may be declared absent", "[config]") {
  const auto res =
      load_config_text(mutate("  cam_position: {message: TC_ACTUATOR, signal: CAM_POSITION}",
                              "  cam_position: absent"),
                       kExample);
  REQUIRE(res.ok());
  REQUIRE_FALSE(res.config.role(Role::kCamPosition).configured);
}

TEST_CASE("nonsensical parameters are refused", "[config]") {
  one_error(mutate("  mass_kg: 2949", "  mass_kg: -2949"),
            "expected a positive number for 'vehicle.mass_kg'");
  one_error(mutate("  period_ms: 10                 #", "  period_ms: 0                 #"),
            "expected a number in [0.5, 1000] for 'tick.period_ms', got 0");
  one_error(mutate("    period_ms: 10\n", "    period_ms: 0\n"),
            "expected a positive number for 'inputs.brake_switch.period_ms'");
  one_error(mutate("  reduction_efficiency: 0.9", "  reduction_efficiency: 1.5"),
            "expected a number in (0, 1]");
  one_error(mutate("    timeout_ms: 100\n", "    timeout_ms: 5\n"),
            "must not be shorter than its period");
  one_error(mutate("    hysteresis_rpm: 1.0", "    hysteresis_rpm: 6.0"), "must be below");
  one_error(mutate("  mass_kg: 2949", "  mass_kg: .nan"), "expected a finite number");
}

TEST_CASE("numbers have upper bounds as well as lower ones", "[config]") {
  const std::string tick = "  period_ms: 10                 #";
  // 1e12 ms would give no tick at all over a log; 0.4 ms is faster than the loop can run.
  auto t = mutate(tick, "  period_ms: 1e12                 #");
  auto e = one_error(t, "expected a number in [0.5, 1000] for 'tick.period_ms', got 1e12");
  CHECK(e.line == line_of(t, "  period_ms: 1e12"));
  CHECK(e.column == 14);
  one_error(mutate(tick, "  period_ms: 0.4                 #"),
            "expected a number in [0.5, 1000] for 'tick.period_ms', got 0.4");
  for (const char* edge : {"0.5", "1000"}) {
    const auto res =
        load_config_text(mutate(tick, std::string("  period_ms: ") + edge + " #"), kExample);
    for (const auto& err : res.errors) UNSCOPED_INFO(err.to_string());
    CHECK(res.ok());
  }
  one_error(
      mutate("    process_sd_v_mps: 3.1623", "    process_sd_v_mps: 1e308"),
      "expected a number in [1e-06, 100] for 'estimators.ekf_ui.process_sd_v_mps', got 1e308");
  // Below the lower end the words say what the number is; a denormal SD is refused too.
  one_error(mutate("    process_sd_v_mps: 3.1623", "    process_sd_v_mps: -1"),
            "expected a standard deviation of at least 1e-06 for "
            "'estimators.ekf_ui.process_sd_v_mps', got -1");
  one_error(mutate("    process_sd_v_mps: 3.1623", "    process_sd_v_mps: 1e-320"),
            "expected a standard deviation of at least 1e-06 for "
            "'estimators.ekf_ui.process_sd_v_mps', got 1e-320");
  one_error(mutate("  mass_kg: 2949", "  mass_kg: 2949e3"),
            "expected a number in (0, 100000] for 'vehicle.mass_kg', got 2949e3");
  one_error(mutate("  front_inertia_kgm2: 1.6", "  front_inertia_kgm2: 1.6e4"),
            "expected a number in (0, 1000] for 'vehicle.front_inertia_kgm2'");
  one_error(mutate("  undeformed_radius_front_m: 0.407", "  undeformed_radius_front_m: 407"),
            "expected a number in (0, 5] for 'tires.undeformed_radius_front_m', got 407");
  one_error(mutate("    timeout_ms: 100\n", "    timeout_ms: 1e9\n"),
            "expected a number in (0, 600000] for 'inputs.brake_switch.timeout_ms'");
  one_error(mutate("    initial_torque_nm: 0.0", "    initial_torque_nm: -1e6"),
            "expected a number in [-100000, 100000] for 'estimators.ekf_ui.initial_torque_nm'");
  one_error(mutate("      slip_min_rpm: -5 ", "      slip_min_rpm: -5e5 "),
            "expected a number in [-100000, 100000] for "
            "'estimators.touchpoint.trigger.slip_min_rpm'");
  one_error(mutate("  gear_ratios: [4.70,", "  gear_ratios: [470,"),
            "expected a gear ratio in (0, 100]");
  one_error(mutate("      nodes_rpm: [0, 5, 10, 15]", "      nodes_rpm: [0, 5, 10, 1e6]"),
            "strictly increasing numbers in [0, 100000]");
  one_error(example_text() + "\nlive:\n  state_save_period_s: 1e7\n",
            "expected a number in (0, 86400] for 'live.state_save_period_s'");
}

TEST_CASE("NaN and infinities are refused by every number key", "[config]") {
  for (const char* value : {".nan", ".inf", "-.inf", ".NaN", "+.Inf"}) {
    INFO(value);
    const std::string v(value);
    one_error(mutate("  mass_kg: 2949", "  mass_kg: " + v),
              "expected a finite number for 'vehicle.mass_kg'");
    one_error(mutate("    on_mps2: 0.15", "    on_mps2: " + v),
              "expected a finite number for 'estimators.acceleration_phase.on_mps2'");
    one_error(mutate("  period_ms: 10                 #", "  period_ms: " + v + " #"),
              "expected a finite number for 'tick.period_ms'");
    one_error(mutate("    n_f1_s4_per_m: ", "    n_f1_s4_per_m: " + v + " #"),
              "expected a finite number for 'estimators.radius_compensation.n_f1_s4_per_m'");
    one_error(mutate("  gear_ratios: [4.70,", "  gear_ratios: [" + v + ","),
              "expected a gear ratio in (0, 100]");
  }
}

TEST_CASE("all errors of a file are reported in one pass", "[config]") {
  std::string t = mutate("  mass_kg: 2949", "  mass_kg: -1\n  colour: red");
  const auto res = load_config_text(t, kExample);
  REQUIRE(res.errors.size() == 2);
}

TEST_CASE("an unreadable file is an error, not an exception", "[config]") {
  const auto res = load_config("/nonexistent/vehicle.yaml");
  REQUIRE(res.errors.size() == 1);
  REQUIRE(res.errors[0].to_string().find("cannot read configuration") != std::string::npos);
}
