// The CTM-1 chain of Chapter 4, each stage on hand-computed cases.
#include <catch2/catch.hpp>

#include <cmath>

#include "tcestd/estimators/pipeline.hpp"

using namespace tcestd::est;

TEST_CASE("tire radius from pressure, eqs. (4.12)-(4.16)", "[tire_radius]") {
  TireRadius tr{TireRadiusParams{}};
  // Hand-computed with the defaults: k = (507.94 * 4.5e-4 * 240 + 3.45) kgf/mm = 571801 N/m;
  // front tire load 0.5 * 2949 * 9.80665 * 1.95 / 3.55 = 7942.8 N -> z = 13.89 mm.
  REQUIRE(tr.vertical_stiffness(240e3, 4.5e-4, 3.45) == Approx(571801.44).epsilon(1e-6));
  const auto out = tr.step(TireRadiusInput{240e3, true, 240e3, true});
  REQUIRE(out.valid);
  REQUIRE_FALSE(out.front_from_nominal);
  REQUIRE(out.deflection_front_m == Approx(7942.765 / 571801.44).epsilon(1e-6));
  REQUIRE(out.r_ef_m == Approx(0.40236974).epsilon(1e-8));
  REQUIRE(out.r_er_m == Approx(0.40320081).epsilon(1e-8));
  // Higher pressure, stiffer tire, larger effective radius.
  const auto hi = tr.step(TireRadiusInput{300e3, true, 240e3, true});
  REQUIRE(hi.r_ef_m > out.r_ef_m);
  // No valid pressure: the nominal one, flagged.
  const auto nom = tr.step(TireRadiusInput{0.0, false, 240e3, true});
  REQUIRE(nom.front_from_nominal);
  REQUIRE(nom.r_ef_m == Approx(out.r_ef_m));
  // A non-finite pressure is not used.
  const auto nan = tr.step(TireRadiusInput{std::nan(""), true, 240e3, true});
  REQUIRE(nan.front_from_nominal);
}

TEST_CASE("vehicle speed solves (4.9)-(4.11) exactly", "[vehicle_speed]") {
  VehicleSpeedParams p;
  SECTION("without drag and rolling resistance it is (4.11) itself") {
    p.vehicle.drag_product_kg_per_m = 0.0;
    p.vehicle.rolling_a = 0.0;
    p.vehicle.rolling_b_s2_per_m2 = 0.0;
    VehicleSpeed vs{p};
    const auto out = vs.step(VehicleSpeedInput{20.0, 20.1, 1.0, true});
    REQUIRE(out.valid);
    REQUIRE(out.v_mps == Approx(19.931621147).epsilon(1e-9));
  }
  SECTION("with them, the solution satisfies F = C_f l_f + C_r l_r") {
    VehicleSpeed vs{p};
    const double vf = 25.3, vr = 25.45, ax = 1.7;
    const auto out = vs.step(VehicleSpeedInput{vf, vr, ax, true});
    REQUIRE(out.valid);
    const double v = out.v_mps;
    const double m = p.vehicle.mass_kg, g = p.vehicle.gravity_mps2;
    const double force =
        m * ax + 0.5 * p.vehicle.drag_product_kg_per_m * v * v +
        (p.vehicle.rolling_a + p.vehicle.rolling_b_s2_per_m2 * v * v) * m * g;  // (4.9)
    const double tires = p.stiffness_front_n * (vf - v) / vf + p.stiffness_rear_n * (vr - v) / vr;
    REQUIRE(tires == Approx(force).epsilon(1e-10));  // (4.10)
    REQUIRE(out.total_force_n == Approx(force));
  }
  SECTION("at standstill and with invalid inputs there is no speed") {
    VehicleSpeed vs{p};
    REQUIRE_FALSE(vs.step(VehicleSpeedInput{0.1, 0.1, 0.0, true}).valid);
    REQUIRE_FALSE(vs.step(VehicleSpeedInput{20.0, 20.0, 0.0, false}).valid);
    REQUIRE_FALSE(vs.step(VehicleSpeedInput{20.0, std::nan(""), 0.0, true}).valid);
  }
}

TEST_CASE("clutch state from slip speed with hysteresis, (4.20)-(4.21)", "[clutch_state]") {
  ClutchStateDetector cs{ClutchStateParams{}};  // Delta_0 = 5 rpm, hysteresis 1 rpm
  // (4.20): (10 * 3.09 - 9.99 * 3.09) rad/s = 0.0309 rad/s = 0.29507 rpm.
  auto out = cs.step(ClutchStateInput{9.99, 10.0, 3.0, true});
  REQUIRE(out.slip_rpm == Approx(0.295073).epsilon(1e-5));
  REQUIRE(out.state == ClutchState::kOvertaken);
  const double rpm = 2.0 * 3.14159265358979 / 60.0 / 3.09;  // rad/s at the wheel per shaft rpm
  auto at = [&](double slip) {
    return cs.step(ClutchStateInput{10.0, 10.0 + slip * rpm, 3.0, true}).state;
  };
  REQUIRE(at(5.5) == ClutchState::kOvertaken);  // inside the band: no change
  REQUIRE(at(6.5) == ClutchState::kSlip);
  REQUIRE(at(4.5) == ClutchState::kSlip);   // inside the band: stays slipping
  REQUIRE(at(-4.5) == ClutchState::kSlip);  // the magnitude counts
  REQUIRE(at(3.9) == ClutchState::kOvertaken);
  REQUIRE(at(-6.5) == ClutchState::kSlip);
  // Cam below the touchpoint voltage: open, whatever the wheels do.
  out = cs.step(ClutchStateInput{10.0, 12.0, 1.0, true});
  REQUIRE(out.state == ClutchState::kOpen);
  // Without a cam signal the state comes from slip alone.
  out = cs.step(ClutchStateInput{10.0, 10.0, 1.0, false});
  REQUIRE(out.state == ClutchState::kOvertaken);
}

TEST_CASE("CTM-1 torque from the tire dynamics (4.2)", "[ctm1]") {
  CtmParams p;
  CtmTorque t{p};
  const double r = 0.40, v = 20.0;
  SECTION("steady wheel speed: T_f = C_f lambda_f r_ef / i_fd") {
    const double w = v / (r * (1.0 - 0.004));  // slip ratio 0.4 %
    CtmOutput out;
    for (int k = 0; k < 100; ++k)
      out = t.step(CtmInput{k * 10'000'000LL, w, r, v, 0.0, true, ClutchState::kOvertaken});
    REQUIRE(out.valid);
    REQUIRE(out.slip_ratio_front == Approx(0.004).epsilon(1e-9));
    REQUIRE(out.w_f_dot_radps2 == Approx(0.0).margin(1e-9));
    REQUIRE(out.t_f_nm == Approx(2.5e5 * 0.004 * 0.40 / 3.09).epsilon(1e-9));
  }
  SECTION("a ramp in wheel speed adds J_f w_f-dot / i_fd once the filter settles") {
    const double slope = 5.0;  // rad/s^2
    CtmOutput out;
    double w = 0.0;
    for (int k = 0; k < 200; ++k) {
      w = 50.0 + slope * k * 0.01;
      out = t.step(CtmInput{k * 10'000'000LL, w, r, r * w * (1.0 - 0.004), 0.0, true,
                            ClutchState::kOvertaken});
    }
    REQUIRE(out.w_f_dot_radps2 == Approx(slope).epsilon(1e-6));
    REQUIRE(out.t_f_nm == Approx((1.6 * slope + 2.5e5 * 0.004 * r) / 3.09).epsilon(1e-6));
  }
  SECTION("open clutch: zero torque, valid (Fig. 4.3 step 1)") {
    const auto out = t.step(CtmInput{0, 50.0, r, v, 0.0, true, ClutchState::kOpen});
    REQUIRE(out.valid);
    REQUIRE(out.t_f_nm == 0.0);
  }
  SECTION("below the minimum speed and with invalid inputs: no torque") {
    REQUIRE_FALSE(t.step(CtmInput{0, 1.0, r, 0.4, 0.0, true, ClutchState::kOvertaken}).valid);
    REQUIRE_FALSE(t.step(CtmInput{0, 50.0, r, v, 0.0, false, ClutchState::kOvertaken}).valid);
  }
  SECTION("a gap in time restarts the derivative instead of differentiating across it") {
    t.step(CtmInput{0, 50.0, r, v, 0.0, true, ClutchState::kOvertaken});
    const auto out =
        t.step(CtmInput{1'000'000'000, 80.0, r, v, 0.0, true, ClutchState::kOvertaken});
    REQUIRE(out.w_f_dot_radps2 == 0.0);
  }
}

namespace {

Snapshot driving_snapshot(std::int64_t t_ns) {
  Snapshot s;
  s.time_ns = t_ns;
  const double w = 20.0 / 0.4024;
  for (Role r : {Role::kWheelSpeedFl, Role::kWheelSpeedFr}) s[r] = Sample{w * 1.003, true};
  for (Role r : {Role::kWheelSpeedRl, Role::kWheelSpeedRr}) s[r] = Sample{w * 1.004, true};
  s[Role::kAccelX] = Sample{1.0, true};
  s[Role::kCamPosition] = Sample{3.0, true};
  s[Role::kEngineTorque] = Sample{300.0, true};
  s[Role::kTorqueRatio] = Sample{2.0, true};
  s[Role::kTirePressureFront] = Sample{240e3, true};
  s[Role::kTirePressureRear] = Sample{240e3, true};
  return s;
}

}  // namespace

TEST_CASE("the pipeline joins the stages and reports validity", "[pipeline]") {
  PipelineParams p;
  for (Role r : {Role::kWheelSpeedFl, Role::kWheelSpeedFr, Role::kWheelSpeedRl, Role::kWheelSpeedRr,
                 Role::kAccelX, Role::kCamPosition, Role::kEngineTorque, Role::kTorqueRatio,
                 Role::kTirePressureFront, Role::kTirePressureRear})
    p.configured_inputs |= 1u << static_cast<unsigned>(r);
  Pipeline pipe{p};
  Outputs out;
  for (int k = 0; k < 10; ++k) out = pipe.step(driving_snapshot(k * 10'000'000LL));
  REQUIRE((out.valid_bits & output_valid::kVehicleSpeed));
  REQUIRE((out.valid_bits & output_valid::kFrontTorque));
  REQUIRE((out.valid_bits & output_valid::kRearTorque));
  REQUIRE(out.t_to_nm == Approx(600.0));
  REQUIRE(out.t_r_nm == Approx(600.0 - out.t_f_nm));
  REQUIRE(out.stale_inputs == 0);
  // Not converged: the touchpoint is the prior, published and flagged (docs/touchpoint.md).
  REQUIRE((out.health & output_health::kTouchpointNotEstimated));
  REQUIRE((out.valid_bits & output_valid::kTouchpoint));
  REQUIRE((out.touchpoint_health & touchpoint_health::kPrior));
  REQUIRE(out.x_ct_m == Approx(p.touchpoint.actuator.nominal_touchpoint_m));

  SECTION("a stale wheel speed invalidates speed and torque at once") {
    Snapshot s = driving_snapshot(10 * 10'000'000LL);
    s[Role::kWheelSpeedRl].valid = false;
    out = pipe.step(s);
    REQUIRE_FALSE((out.valid_bits & output_valid::kVehicleSpeed));
    REQUIRE_FALSE((out.valid_bits & output_valid::kFrontTorque));
    REQUIRE_FALSE((out.valid_bits & output_valid::kRearTorque));
    REQUIRE((out.health & output_health::kWheelSpeedMissing));
    REQUIRE(out.stale_inputs == 1u << static_cast<unsigned>(Role::kWheelSpeedRl));
  }
  SECTION("without a tire pressure the nominal one is used and flagged") {
    Snapshot s = driving_snapshot(10 * 10'000'000LL);
    s[Role::kTirePressureFront].valid = false;
    out = pipe.step(s);
    REQUIRE((out.health & output_health::kRadiusFromNominalPressure));
    REQUIRE((out.valid_bits & output_valid::kTireRadius));
  }
  SECTION("the gear table gives T_to when no ratio is reported") {
    PipelineParams q = p;
    q.driveline.gear_ratios[3] = 1.5;
    q.driveline.gear_count = 3;
    Pipeline pg{q};
    Snapshot s = driving_snapshot(0);
    s[Role::kTorqueRatio].valid = false;
    s[Role::kGear] = Sample{3.0, true};
    REQUIRE(pg.step(s).t_to_nm == Approx(450.0));
    s[Role::kGear] = Sample{7.0, true};  // not in the table
    REQUIRE(std::isnan(pg.step(s).t_to_nm));
  }
}

TEST_CASE("an axle's pressure from its wheels' TPMS sensors, a missing wheel tolerated",
          "[tire_radius][pipeline]") {
  const PipelineParams p;
  const TireRadius tr{p.tire};
  // The radii (4.12)-(4.16) give for these axle pressures, the reference of every case.
  const auto radii = [&](double front_pa, bool front_ok, double rear_pa, bool rear_ok) {
    return tr.step(TireRadiusInput{front_pa, front_ok, rear_pa, rear_ok});
  };
  const auto run = [&](auto set) {
    Pipeline pl{p};
    Snapshot s;
    for (Role r :
         {Role::kWheelSpeedFl, Role::kWheelSpeedFr, Role::kWheelSpeedRl, Role::kWheelSpeedRr})
      s[r] = {20.0, true};
    s[Role::kAccelX] = {0.0, true};
    set(s);
    return pl.step(s);
  };
  SECTION("both wheels of an axle: their mean, whatever the axle role says") {
    const auto o = run([](Snapshot& s) {
      s[Role::kTirePressureFl] = {230e3, true};
      s[Role::kTirePressureFr] = {250e3, true};
      s[Role::kTirePressureFront] = {300e3, true};
      s[Role::kTirePressureRl] = {260e3, true};
      s[Role::kTirePressureRr] = {270e3, true};
    });
    const auto want = radii(240e3, true, 265e3, true);
    CHECK(o.r_ef_m == Approx(want.r_ef_m).epsilon(1e-12));
    CHECK(o.r_er_m == Approx(want.r_er_m).epsilon(1e-12));
    CHECK((o.health & output_health::kRadiusFromNominalPressure) == 0);
  }
  SECTION("one wheel missing: the other stands for its axle") {
    const auto o = run([](Snapshot& s) {
      s[Role::kTirePressureFl] = {0.0, false};
      s[Role::kTirePressureFr] = {280e3, true};
      s[Role::kTirePressureRl] = {250e3, true};
      s[Role::kTirePressureRr] = {0.0, false};
    });
    const auto want = radii(280e3, true, 250e3, true);
    CHECK(o.r_ef_m == Approx(want.r_ef_m).epsilon(1e-12));
    CHECK(o.r_er_m == Approx(want.r_er_m).epsilon(1e-12));
    CHECK((o.health & output_health::kRadiusFromNominalPressure) == 0);
  }
  SECTION("no wheel sensor: the axle role, then the nominal pressure, flagged") {
    const auto o = run([](Snapshot& s) { s[Role::kTirePressureFront] = {220e3, true}; });
    const auto want = radii(220e3, true, 0.0, false);
    CHECK(o.r_ef_m == Approx(want.r_ef_m).epsilon(1e-12));
    CHECK(o.r_er_m == Approx(want.r_er_m).epsilon(1e-12));
    CHECK((o.health & output_health::kRadiusFromNominalPressure) != 0);
    // Different pressures give different radii: the cases above could tell them apart.
    CHECK(radii(280e3, true, 0, false).r_ef_m != Approx(radii(240e3, true, 0, false).r_ef_m));
  }
}
