// The vehicle and tires: rolling resistance, the differentials, the speed's stiffness pair,
// the converter characteristic.
#include "config_test_support.hpp"

TEST_CASE("rolling resistance at the wheels and the differentials' efficiencies") {
  const auto body = load_config(kExample);
  REQUIRE(body.ok());
  const auto& pb = body.config.pipeline;
  CHECK(!pb.vehicle.rolling_at_wheels);
  CHECK(pb.speed.vehicle.rolling_a == 0.0136);
  CHECK(pb.ekf.model.vehicle.front_rolling_a_n == 0.0);
  std::string text =
      replace_in(example_text(), "rolling_resistance: body", "rolling_resistance: wheels");
  text = replace_in(text, "front_diff_efficiency: 1.0", "front_diff_efficiency: 0.97");
  const auto res = load_config_text(text, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& p = res.config.pipeline;
  // (4.7) per axle at the static loads (L_f 1.60, L_r 1.95 m), none on the body.
  const double fz_f = 2949.0 * 9.80665 * 1.95 / 3.55, fz_r = 2949.0 * 9.80665 - fz_f;
  CHECK(p.speed.vehicle.rolling_a == 0.0);
  CHECK(p.ekf.model.vehicle.rolling_a == 0.0);
  CHECK(p.ekf.model.vehicle.front_rolling_a_n == Approx(0.0136 * fz_f));
  CHECK(p.ctm.vehicle.front_rolling_a_n == Approx(0.0136 * fz_f));
  CHECK(p.ekf.model.vehicle.rear_rolling_a_n == Approx(0.0136 * fz_r));
  CHECK(p.ekf.model.vehicle.rear_rolling_b_n_s2_per_m2 == Approx(5.18e-7 * fz_r));
  CHECK(p.ctm.vehicle.front_diff_efficiency == 0.97);
  CHECK(p.ekf.model.vehicle.front_diff_efficiency == 0.97);
  CHECK(p.ekf.model.vehicle.rear_diff_efficiency == 1.0);
  one_error(replace_in(example_text(), "rolling_resistance: body", "rolling_resistance: axle"),
            "expected one of body | wheels for 'vehicle.rolling_resistance', got 'axle'");
  one_error(replace_in(example_text(), "rear_diff_efficiency: 1.0", "rear_diff_efficiency: 1.2"),
            "rear_diff_efficiency");
}

TEST_CASE("the speed (4.11) takes the torque pair unless it has a pair of its own") {
  auto load_text = [](const std::string& text) {
    const auto res = load_config_text(text, kExample);
    for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
    REQUIRE(res.ok());
    return res.config.pipeline;
  };
  std::string text = replace_in(example_text(), "longitudinal_stiffness_front_n: 2.5e5",
                                "longitudinal_stiffness_front_n: 1.1e5");
  text = replace_in(text, "longitudinal_stiffness_rear_n: 2.5e5",
                    "longitudinal_stiffness_rear_n: 1.2e5");
  text = replace_in(text, "wheel_speed_lag_s: 0.0", "wheel_speed_lag_s: 0.02");
  const auto own = load_text(replace_in(text, "longitudinal_stiffness_rear_n: 1.2e5",
                                        "longitudinal_stiffness_rear_n: 1.2e5\n"
                                        "  speed_stiffness_front_n: 2.1e5\n"
                                        "  speed_stiffness_rear_n: 2.2e5\n"));
  CHECK(own.speed.stiffness_front_n == 2.1e5);
  CHECK(own.speed.stiffness_rear_n == 2.2e5);
  CHECK(own.ctm.vehicle.stiffness_front_n == 1.1e5);
  CHECK(own.ekf.model.vehicle.stiffness_front_n == 1.1e5);
  CHECK(own.ekf.model.vehicle.stiffness_rear_n == 1.2e5);
  CHECK(own.speed.wheel_speed_lag_s == 0.02);
  const auto shared = load_text(text);
  CHECK(shared.speed.stiffness_front_n == 1.1e5);
  CHECK(shared.speed.stiffness_rear_n == 1.2e5);
  CHECK(shared.ekf.model.vehicle.stiffness_rear_n == 1.2e5);
}

namespace {
// The example with a vehicle.converter block after its gear ratios.
std::string with_converter(const std::string& block) {
  const std::string gears = "  gear_ratios: [4.70, 2.99, 2.15, 1.77, 1.52, 1.28, 1.00, 0.85]";
  return mutate(gears, gears + "\n  converter:\n" + block);
}
}  // namespace

TEST_CASE("the converter characteristic and its input roles load", "[config]") {
  const std::string t = replace_in(
      with_converter("    speed_ratio: [0, 0.5, 0.85, 1]\n    torque_ratio: [2.1, 1.5, 1, 1]\n"),
      "  brake_switch:\n",
      "  engine_speed: {message: TRANS_SPEEDS, signal: ENG_SPEED}\n"
      "  turbine_speed: {message: TRANS_SPEEDS, signal: TURBINE_SPEED}\n"
      "  converter_locked: {message: TRANS_SPEEDS, signal: TCC_LOCKED}\n"
      "  brake_switch:\n");
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& cv = res.config.pipeline.driveline.converter;
  REQUIRE(cv.points == 4);
  REQUIRE(cv.speed_ratio[2] == 0.85);
  REQUIRE(cv.torque_ratio[0] == 2.1);
  const auto& es = res.config.role(Role::kEngineSpeed);
  REQUIRE(es.configured);
  REQUIRE(es.source.id == 0x1A4);
  REQUIRE(es.source.si_scale == Approx(2.0 * 3.14159265358979 / 60.0));  // rpm -> rad/s
  REQUIRE(res.config.role(Role::kTurbineSpeed).source.layout.start_bit == 16);
  REQUIRE(res.config.role(Role::kConverterLocked).source.layout.length == 1);
  // An engine speed in volts is not an angular velocity.
  one_error(
      replace_in(example_text(), "  brake_switch:\n",
                 "  engine_speed: {id: 0x1A8, start_bit: 0, length: 16, byte_order: intel, "
                 "signed: false, factor: 1, offset: 0, unit: V, period_ms: 20}\n  brake_switch:\n"),
      "unit 'V' of input 'engine_speed' is not angular velocity");
}

TEST_CASE("a bad converter characteristic is refused where it is", "[config]") {
  const auto refused = [](const std::string& sr, const std::string& tr, const std::string& what,
                          const std::string& at) {
    const std::string t =
        with_converter("    speed_ratio: " + sr + "\n    torque_ratio: " + tr + "\n");
    const auto e = one_error(t, what);
    REQUIRE(e.line == line_of(t, at));
    return e;
  };
  // Not increasing: at the point that breaks the order.
  auto e = refused("[0, 0.5, 0.4, 1]", "[2, 1.5, 1.2, 1]",
                   "'vehicle.converter.speed_ratio' strictly increasing: 0.4 follows 0.5",
                   "speed_ratio: [");
  REQUIRE(e.column == 27);
  refused("[0, 0.5, 0.5, 1]", "[2, 1.5, 1.2, 1]", "strictly increasing", "speed_ratio: [");
  // Out of range: SR outside [0, 1], TR below 1 or above 10.
  e = refused("[0, 0.5, 1.2]", "[2, 1.5, 1]",
              "expected a speed ratio (turbine / engine speed) in [0, 1]", "speed_ratio: [");
  REQUIRE(e.column == 27);
  refused("[-0.1, 0.5, 1]", "[2, 1.5, 1]", "speed ratio (turbine / engine speed) in [0, 1]",
          "speed_ratio: [");
  e = refused("[0, 0.5, 1]", "[2, 0.9, 1]",
              "expected a torque ratio (turbine / pump torque) in [1, 10]", "torque_ratio: [");
  REQUIRE(e.column == 23);
  refused("[0, 0.5, 1]", "[20, 1.5, 1]", "torque ratio (turbine / pump torque) in [1, 10]",
          "torque_ratio: [");
  refused("[0, 0.5, 1]", "[2, .nan, 1]", "torque ratio (turbine / pump torque) in [1, 10]",
          "torque_ratio: [");
  refused("[0, 0.5, 1]", "[2, fast, 1]", "torque ratio (turbine / pump torque) in [1, 10]",
          "torque_ratio: [");
  // Lengths differ; fewer than 2 points; more than 16.
  refused("[0, 0.5, 1]", "[2, 1]",
          "expected as many torque ratios as speed ratios (3) in 'vehicle.converter', got 2",
          "torque_ratio: [");
  refused("[0]", "[2, 1]", "expected a list of 2 to 16 numbers for 'vehicle.converter.speed_ratio'",
          "speed_ratio: [");
  std::string many = "[0";
  for (int k = 1; k <= 16; ++k) many += ", " + std::to_string(k / 16.0);
  refused(many + "]", "[2, 1]", "expected a list of 2 to 16 numbers", "speed_ratio: [");
  // Both keys are required, no other is known.
  refused("[0, 1]\n    torque_ratios: [2, 1]", "[2, 1]",
          "unknown key 'torque_ratios' in 'vehicle.converter'", "torque_ratios");
  const std::string t = with_converter("    speed_ratio: [0, 1]\n");
  one_error(t, "missing required key 'vehicle.converter.torque_ratio'");
}
