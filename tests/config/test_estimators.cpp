// The estimators section: torque models, the fused torque, the touchpoint.
#include "config_test_support.hpp"

TEST_CASE("the torque model and its parameters load and are checked", "[config][torque]") {
  const auto res = load_config(kExample);
  REQUIRE(res.ok());
  const auto& p = res.config.pipeline;
  REQUIRE(p.torque.model == tcestd::est::TorqueModel::kEkfUi);
  REQUIRE(p.radius_comp.n_f1_s4_per_m == Approx(3.0e-4));
  REQUIRE(p.slip_comp.slip_speed_factor == Approx(0.5));
  REQUIRE(p.ekf.model.slip_speed_factor == Approx(0.5));  // shared with the EKF-UI's (5.10)
  REQUIRE(p.ekf.model.vehicle.mass_kg == 2949.0);         // shared from 'vehicle'
  REQUIRE(p.ekf.model.vehicle.rear_inertia_kgm2 == Approx(1.6));
  REQUIRE(p.ekf.sample_time_s == Approx(0.01));  // from the tick period
  for (const char* m : {"ctm1", "ctm2", "ctm3"}) {
    const auto r = load_config_text(
        mutate("    model: ekf_ui ", std::string("    model: ") + m + " "), kExample);
    REQUIRE(r.ok());
    REQUIRE(r.config.pipeline.torque.model != tcestd::est::TorqueModel::kEkfUi);
  }
  // Coefficients of (4.19) are free in sign (docs/torque.md, "(4.19) coefficients").
  const auto neg =
      load_config_text(mutate("    n_f1_s4_per_m: 3.0e-4", "    n_f1_s4_per_m: -2.0e-4"), kExample);
  REQUIRE(neg.ok());
  REQUIRE(neg.config.pipeline.radius_comp.n_f1_s4_per_m == Approx(-2.0e-4));
  // The EKF-UI's input model: the published recursion by default, the random walk on request.
  REQUIRE(p.ekf.input_model == tcestd::est::EkfInputModel::kUnknownInput);
  REQUIRE(p.ekf.sd_model_error_rel == 0.0);
  const auto rw = load_config_text(
      mutate("    input_model: unknown_input ", "    input_model: random_walk "), kExample);
  REQUIRE(rw.ok());
  REQUIRE(rw.config.pipeline.ekf.input_model == tcestd::est::EkfInputModel::kRandomWalk);
  REQUIRE(rw.config.pipeline.ekf.process_sd_t_f_nm == Approx(20.0));
  REQUIRE(rw.config.pipeline.ekf.initial_sd_t_f_nm == Approx(500.0));
  // The transient tire's slip states (R.1): their noise and prior, defaults 1e-4 and 0.01.
  REQUIRE(p.ekf.process_sd_slip == Approx(1e-4));
  REQUIRE(p.ekf.initial_sd_slip == Approx(0.01));
  const auto slip = load_config_text(
      mutate(
          "    initial_sd_t_f_nm: 500.0 ",
          "    process_sd_slip: 2.0e-4\n    initial_sd_slip: 0.02\n    initial_sd_t_f_nm: 500.0 "),
      kExample);
  REQUIRE(slip.ok());
  REQUIRE(slip.config.pipeline.ekf.process_sd_slip == Approx(2e-4));
  REQUIRE(slip.config.pipeline.ekf.initial_sd_slip == Approx(0.02));
  REQUIRE_FALSE(load_config_text(mutate("    initial_sd_t_f_nm: 500.0 ",
                                        "    initial_sd_slip: 0\n    initial_sd_t_f_nm: 500.0 "),
                                 kExample)
                    .ok());
}

TEST_CASE("torque configuration mistakes are errors at their position", "[config][torque]") {
  const std::string t = mutate("    model: ekf_ui ", "    model: ekf ");
  const auto e = one_error(t,
                           "unknown torque model 'ekf' for 'estimators.torque.model' "
                           "(expected ctm1 | ctm2 | ctm3 | ekf_ui)");
  REQUIRE(e.line == line_of(t, "model: ekf "));
  one_error(mutate("    off_mps2: 0.05", "    off_mps2: 0.5"), "must not exceed 'on_mps2'");
  one_error(
      mutate("    meas_sd_v_mps: 1.0e-3", "    meas_sd_v_mps: 0"),
      "expected a standard deviation of at least 1e-06 for 'estimators.ekf_ui.meas_sd_v_mps'");
  one_error(mutate("    max_consecutive_rejections: 10", "    max_consecutive_rejections: 2.5"),
            "expected a whole number");
  one_error(mutate("    input_model: unknown_input ", "    input_model: randomwalk "),
            "expected one of unknown_input | random_walk for 'estimators.ekf_ui.input_model'");
  one_error(
      mutate("    process_sd_t_f_nm: 20.0", "    process_sd_t_f_nm: 0"),
      "expected a standard deviation of at least 1e-06 for 'estimators.ekf_ui.process_sd_t_f_nm'");
  one_error(mutate("    sd_model_error_rel: 0.0", "    sd_model_error_rel: -0.1"),
            "expected a number >= 0 for 'estimators.ekf_ui.sd_model_error_rel'");
  one_error(mutate("    slip_speed_factor: 0.5", "    slip_speed_factor: -1"),
            "expected a number >= 0 for 'estimators.slip_compensation.slip_speed_factor'");
  one_error(mutate("    innovation_gate_sd: 5.0", "    innovation_gate_sds: 5.0"),
            "unknown key 'innovation_gate_sds' in 'estimators.ekf_ui'");
  one_error(mutate("  rear_inertia_kgm2: 1.6", "  rear_inertia_kgm2: 0"),
            "expected a positive number for 'vehicle.rear_inertia_kgm2'");
}

TEST_CASE("the fused torque's parameters load and are checked", "[config][friction]") {
  const auto res = load_config(kExample);
  REQUIRE(res.ok());
  const auto& f = res.config.pipeline.friction;
  CHECK(f.fuse);
  CHECK(f.fusion.min_slip_rpm == Approx(1.0));
  CHECK(f.fusion.initial_bias_sd_nm == Approx(200.0));
  CHECK(f.fusion.min_bias_sd_nm == Approx(5.0));
  CHECK(f.fusion.bias_time_constant_samples == Approx(2000.0));
  const auto m =
      load_config_text(mutate("      min_bias_sd_nm: 5 ", "      min_bias_sd_nm: 12 "), kExample);
  REQUIRE(m.ok());
  CHECK(m.config.pipeline.friction.fusion.min_bias_sd_nm == Approx(12.0));
  const std::string t = mutate("      initial_bias_sd_nm: 200 ", "      initial_bias_sd_nm: -3 ");
  const auto e = one_error(t,
                           "expected a number >= 0 for "
                           "'estimators.friction.fusion.initial_bias_sd_nm'");
  REQUIRE(e.line == line_of(t, "initial_bias_sd_nm: -3"));
  one_error(
      mutate("      bias_time_constant_samples: 2000 ", "      bias_time_constant_samples: 0.5 "),
      "'estimators.friction.fusion.bias_time_constant_samples' must be at least 1");
}

TEST_CASE("the touchpoint section loads into the pipeline parameters", "[config][touchpoint]") {
  const auto res = load_config(kExample);
  REQUIRE(res.ok());
  const auto& tp = res.config.pipeline.touchpoint;
  CHECK(tp.scheme == tcestd::est::TouchpointScheme::kAdaptive);
  CHECK(tp.friction.model == tcestd::est::BallRampFrictionModel::kMgkf);
  CHECK(tp.friction.static_velocity_mps == Approx(2e-5));
  // K identified by calibrate-actuator overrides (2.15) (docs/touchpoint.md).
  CHECK(tp.actuator.load_stiffness_nm_per_rad == Approx(0.0398));
  // The cam's profile (3.3) and the tangent's angle (docs/touchpoint.md).
  CHECK(tp.actuator.cam_poly_m[1] == Approx(0.016));
  CHECK(tp.actuator.cam_poly_m[3] == Approx(0.002315));
  CHECK(tp.actuator.operating_cam_rad == Approx(0.6795));
  // The lever of (2.15), unless the cam's is asked for (T.4).
  CHECK_FALSE(tp.actuator.lever_follows_cam);
  const auto lever =
      load_config_text(mutate("  lever_follows_cam: false", "  lever_follows_cam: true"), kExample);
  REQUIRE(lever.ok());
  CHECK(lever.config.pipeline.touchpoint.actuator.lever_follows_cam);
  CHECK(tp.trigger.slip_max_rpm == Approx(300.0));
  CHECK(tp.adaptive.gamma == Approx(0.05));
  CHECK(tp.backstepping.forgetting == Approx(0.99));
  CHECK(tp.period_s == Approx(0.01));
  // The actuator section reaches the stage.
  CHECK(tp.actuator.cam_sensor_gain_v_per_rad == Approx(3.0));
  const auto bs =
      load_config_text(mutate("    scheme: adaptive ", "    scheme: backstepping "), kExample);
  REQUIRE(bs.ok());
  CHECK(bs.config.pipeline.touchpoint.scheme == tcestd::est::TouchpointScheme::kBackstepping);
  CHECK(res.key_warnings.empty());
}

namespace {

const std::string kControlLine = "      control: false ";
// The example with the old key `estimators.touchpoint.backstepping.cam_poly_m` set to `value`.
std::string with_backstepping_cam(const std::string& text, const std::string& value) {
  return replace_in(text, kControlLine, "      cam_poly_m: " + value + "\n" + kControlLine);
}

}  // namespace

TEST_CASE("the backstepping scheme's old cam key is the actuator's cam or refused",
          "[config][touchpoint]") {
  // The same cam as 'actuator.cam_poly_m': read, with a warning at the key.
  std::string t = with_backstepping_cam(example_text(), "[0.0, 0.016, -0.006917, 0.002315]");
  auto res = load_config_text(t, kExample);
  REQUIRE(res.ok());
  REQUIRE(res.key_warnings.size() == 1);
  CHECK(res.key_warnings[0].line == line_of(t, "      cam_poly_m: "));
  CHECK(res.key_warnings[0].column == 19);
  CHECK_THAT(res.key_warnings[0].message,
             Catch::Contains("'estimators.touchpoint.backstepping.cam_poly_m' is an old name of "
                             "the cam of 'actuator.cam_poly_m'") &&
                 Catch::Contains("remove it"));
  // Without 'actuator.cam_poly_m' the actuator's cam is the affine (2.6): the same holds.
  const std::string affine =
      replace_in(example_text(), "  cam_poly_m: [0.0, 0.016, -0.006917, 0.002315]", "");
  res = load_config_text(with_backstepping_cam(affine, "[0.0, 0.01, 0.0, 0.0]"), kExample);
  REQUIRE(res.ok());
  REQUIRE(res.key_warnings.size() == 1);
  CHECK_THAT(res.key_warnings[0].message,
             Catch::Contains("absent: the affine cam [0, 0.01, 0, 0]"));
  // Another cam: refused at the key, saying where the cam is set.
  t = with_backstepping_cam(example_text(), "[0.0, 0.01, 1.0e-4, 0.0]");
  auto e = one_error(t,
                     "'estimators.touchpoint.backstepping.cam_poly_m' [0, 0.01, 0.0001, 0] is "
                     "the cam of 'actuator.cam_poly_m' [0, 0.016, -0.006917, 0.002315], which the "
                     "backstepping scheme uses; set it there");
  CHECK(e.line == line_of(t, "      cam_poly_m: "));
  e = one_error(with_backstepping_cam(affine, "[0.0, 0.016, -0.006917, 0.002315]"),
                "is the cam of 'actuator.cam_poly_m' (absent: the affine cam [0, 0.01, 0, 0] of "
                "'actuator.cam_intercept_m' and 'cam_slope_m_per_rad'), which");
  one_error(with_backstepping_cam(example_text(), "[0.0, 0.01]"),
            "expected four finite numbers [h0 (m), h1 (m/rad), h2 (m/rad^2), h3 (m/rad^3)] for "
            "'estimators.touchpoint.backstepping.cam_poly_m'");
}

TEST_CASE("touchpoint mistakes are refused at their position", "[config][touchpoint]") {
  std::string t = mutate("    scheme: adaptive ", "    scheme: adaptiv ");
  auto e = one_error(t,
                     "expected one of adaptive | backstepping | direct | off for "
                     "'estimators.touchpoint.scheme', got 'adaptiv'");
  CHECK(e.line == line_of(t, "    scheme: adaptiv "));
  one_error(
      mutate("      model: mgkf", "      model: stribeck"),
      "expected one of none | coulomb | gkf | mgkf for 'estimators.touchpoint.friction.model'");
  t = mutate("      gamma: 0.05", "      gamma: 2.0");
  e = one_error(t, "'estimators.touchpoint.adaptive.gamma' in (0, 2)");
  CHECK(e.line == line_of(t, "      gamma: 2.0"));
  one_error(mutate("      gamma: 0.05", "      gamma: 0"), "expected a positive number");
  t = mutate("      slip_max_rpm: 300", "      slip_max_rpm: -6");
  e = one_error(t, "trigger.slip_min_rpm' must be below 'slip_max_rpm'");
  CHECK(e.line == line_of(t, "      slip_max_rpm: -6"));
  one_error(mutate("  cam_poly_m: [0.0, 0.016, -0.006917, 0.002315]", "  cam_poly_m: [0.0, 0.016]"),
            "expected four finite numbers [h0 (m), h1 (m/rad) > 0");
  one_error(mutate("  cam_poly_m: [0.0, 0.016, -0.006917, 0.002315]",
                   "  cam_poly_m: [0.0, -0.016, 0, 0]"),
            "for 'actuator.cam_poly_m'");
  one_error(mutate("  operating_cam_rad: 0.6795", "  operating_cam_rad: -1"),
            "expected a positive number for 'actuator.operating_cam_rad'");
  one_error(mutate("  lever_follows_cam: false", "  lever_follows_cam: 2"),
            "expected true or false for 'actuator.lever_follows_cam'");
  one_error(mutate("  load_stiffness_nm_per_rad: 0.0398", "  load_stiffness_nm_per_rad: -0.03"),
            "expected a number >= 0 for 'actuator.load_stiffness_nm_per_rad'");
  one_error(mutate("      motor_voltage_max_v: 12.0", "      motor_voltage_max_v: -20.0"),
            "must not exceed 'motor_voltage_max_v'");
  one_error(mutate("      forgetting: 0.99 ", "      forgetting: 1.2 "), "a number in (0, 1]");
  one_error(mutate("    touchpoint_max_m: 2.5e-3", "    touchpoint_max_m: 0.9e-3"),
            "'estimators.touchpoint.touchpoint_min_m' must be below 'touchpoint_max_m'");
  one_error(mutate("    touchpoint_max_m: 2.5e-3", "    touchpoint_max_m: 1.4e-3"),
            "'actuator.nominal_touchpoint_m' lies outside");
  one_error(mutate("    # initial_touchpoint_m: 1.5e-3", "    initial_touchpoint_m: 3.0e-3"),
            "must lie within");
  one_error(mutate("      stribeck_exponent: 2", "      stribeck_exponet: 2"),
            "unknown key 'stribeck_exponet' in 'estimators.touchpoint.friction'");
  t = mutate("      mode: table ", "      mode: release ");
  e = one_error(t, "expected one of table | release_slip for 'estimators.touchpoint.trigger.mode'");
  CHECK(e.line == line_of(t, "      mode: release "));
  one_error(mutate("      min_release_speed_mps: 2.0e-5", "      min_release_speed_mps: -2.0e-5"),
            "'estimators.touchpoint.trigger.min_release_speed_mps'");
  one_error(mutate("      ball_beyond_estimate_m: 0.0", "      ball_beyond_estimate_m: 0.01"),
            "'estimators.touchpoint.trigger.ball_beyond_estimate_m'");
  one_error(mutate("      settle_tau_s: 0.0 ", "      settle_tau_s: -0.02 "),
            "'estimators.touchpoint.adaptive.settle_tau_s'");
  one_error(mutate("      efficiency_share: 0.0 ", "      efficiency_share: 1.5 "),
            "'estimators.touchpoint.friction.efficiency_share'");
}

TEST_CASE(
    "the release-slip trigger, the settling filter and the efficiency share load from their keys",
    "[config][touchpoint]") {
  const auto base = load_config(kExample);
  REQUIRE(base.ok());
  CHECK(base.config.pipeline.touchpoint.trigger.mode == tcestd::est::TriggerMode::kTable);
  CHECK(base.config.pipeline.touchpoint.adaptive.settle_tau_s == 0.0);
  const std::string t = replace_in(mutate("      mode: table ", "      mode: release_slip "),
                                   "      settle_tau_s: 0.0 ", "      settle_tau_s: 0.02 ");
  const auto res = load_config_text(t, kExample);
  REQUIRE(res.ok());
  const auto& tp = res.config.pipeline.touchpoint;
  CHECK(tp.trigger.mode == tcestd::est::TriggerMode::kReleaseSlip);
  CHECK(tp.trigger.min_release_speed_mps == Approx(2e-5));
  CHECK(tp.adaptive.settle_tau_s == Approx(0.02));
  CHECK(base.config.pipeline.touchpoint.friction.efficiency_share == 0.0);
  const auto share = load_config_text(
      mutate("      efficiency_share: 0.0 ", "      efficiency_share: 1.0 "), kExample);
  REQUIRE(share.ok());
  CHECK(share.config.pipeline.touchpoint.friction.efficiency_share == 1.0);
}
