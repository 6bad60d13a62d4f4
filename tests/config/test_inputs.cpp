// Input roles: DBC signals and hand layouts, their frames, units and identifiers.
#include "config_test_support.hpp"

TEST_CASE("overlapping signals in one frame are rejected", "[config]") {
  // brake_switch by hand at bit 48 of 0x0C0; move it onto STEER_ANGLE's bits 32..47.
  const std::string t = mutate("    start_bit: 48", "    start_bit: 40");
  const auto e =
      one_error(t, "input 'brake_switch' overlaps input 'steering_angle' in frame 0xC0 at bit 40");
  REQUIRE(e.line == line_of(t, "  brake_switch:"));
}

TEST_CASE("bits outside the frame are rejected", "[config]") {
  const std::string t = mutate("    length: 1\n", "    length: 17\n");
  one_error(t, "signal bits outside the frame (8 bytes)");
  one_error(mutate("    length: 1\n", "    length: 65\n"), "expected an integer 0..64");
  one_error(mutate("    start_bit: 48", "    start_bit: 48\n    dlc: 6"),
            "outside the frame (6 bytes)");
}

TEST_CASE("a DBC signal or message that does not exist is named with what exists", "[config]") {
  std::string t = mutate("signal: WHL_SPD_RR}", "signal: WHL_SPD_RX}");
  auto e =
      one_error(t, "signal 'WHL_SPD_RX' not found in message 'WHEEL_SPEEDS' (it has: WHL_SPD_FL");
  REQUIRE(e.line == line_of(t, "WHL_SPD_RX"));
  one_error(mutate("{message: ENGINE, signal: GEAR}", "{message: ENGINES, signal: GEAR}"),
            "message 'ENGINES' not found in example_4wd.dbc");
}

TEST_CASE("units are checked against the role's dimension", "[config]") {
  one_error(mutate("    unit: \"1\"", "    unit: furlong"),
            "unknown unit 'furlong' for input 'brake_switch'");
  one_error(mutate("signal: LONG_ACCEL, timeout_ms: 50}",
                   "signal: LONG_ACCEL, timeout_ms: 50, unit: rpm}"),
            "unit 'rpm' of input 'accel_x' is not acceleration");
}

TEST_CASE("hand layouts need an identifier in range", "[config]") {
  one_error(mutate("    id: 0x0C0", "    id: 0x8C0"),
            "identifier above 0x7FF needs 'extended: true'");
  one_error(mutate("    id: 0x0C0", "    id: 0xZZ"), "expected an integer");
  one_error(mutate("    byte_order: intel", "    byte_order: middle"),
            "expected 'intel' or 'motorola'");
  one_error(mutate("    id: 0x0C0\n", ""), "missing required key 'inputs.brake_switch.id'");
}

TEST_CASE("DBC keys and hand layout keys do not mix", "[config]") {
  one_error(
      mutate("{message: ENGINE, signal: GEAR}", "{message: ENGINE, signal: GEAR, start_bit: 3}"),
      "'start_bit' cannot be combined with message/signal");
}

TEST_CASE("an input or trigger naming a DBC message above 0x7FF without the flag is refused",
          "[config]") {
  // The DBC reader keeps such ids as written (real files have them); no frame carries one.
  const TempDir tmp;
  std::ifstream f(kExampleDbc, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  std::string dbc = replace_in(s.str(), "BO_ 176 WHEEL_SPEEDS", "BO_ 1073741999 WHEEL_SPEEDS");
  dbc = replace_in(dbc, "BO_ 176 10;", "BO_ 1073741999 10;");
  const std::string path = tmp.write("gateway.dbc", dbc);
  std::string t = mutate("dbc: example_4wd.dbc", "dbc: " + path);
  t = replace_in(t, "  # trigger: {message: WHEEL_SPEEDS}", "  trigger: {message: WHEEL_SPEEDS}");
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 5);  // the trigger and the four wheel speeds
  CHECK(res.errors[0].line == line_of(t, "  trigger: {message: WHEEL_SPEEDS}"));
  CHECK(res.errors[1].line == line_of(t, "  wheel_speed_fl:"));
  for (const auto& e : res.errors)
    CHECK(e.message ==
          "message 'WHEEL_SPEEDS' (DBC line 13) has id 1073741999 (0x400000AF) "
          "without the extended flag (bit 31): expected at most 0x7FF for a "
          "standard frame");
}

TEST_CASE("per-wheel TPMS roles load as pressures in kPa") {
  const std::string roles =
      "  tire_pressure_fl: {id: 0x3E1, start_bit: 0, length: 16, byte_order: intel, signed: false,"
      " factor: 0.1, offset: 0, unit: kPa, period_ms: 1000}\n"
      "  tire_pressure_rr: {id: 0x3E1, start_bit: 16, length: 16, byte_order: intel, signed: false,"
      " factor: 0.1, offset: 0, unit: kPa, period_ms: 1000}\n";
  const auto res =
      load_config_text(mutate("  brake_switch:\n", roles + "  brake_switch:\n"), kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& fl = res.config.role(Role::kTirePressureFl);
  REQUIRE(fl.configured);
  CHECK(fl.source.si_scale == Approx(1000.0));
  CHECK(res.config.role(Role::kTirePressureRr).configured);
  CHECK_FALSE(res.config.role(Role::kTirePressureFr).configured);
  // A pressure role with a speed unit is refused, as for the axle roles.
  std::string bad = roles;
  bad.replace(bad.find("unit: kPa"), 9, "unit: m/s");
  CHECK(!load_config_text(mutate("  brake_switch:\n", bad + "  brake_switch:\n"), kExample).ok());
}
