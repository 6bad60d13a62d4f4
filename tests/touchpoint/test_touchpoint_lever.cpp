// The lever that follows the cam (actuator.lever_follows_cam, docs/touchpoint.md "The lever
// follows the cam"): on a plant whose load reaches the motor by virtual work through the cubic
// cam (3.3), both schemes told the lever end at the touchpoint; with the constant c_f of (2.15)
// they are off by what the lever's departure from the tangent's does to the spring's force.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "sim_actuator.hpp"
#include "tcestd/estimators/touchpoint/adaptive.hpp"
#include "tcestd/estimators/touchpoint/backstepping.hpp"
#include "touchpoint_cases.hpp"

using namespace tcestd::est;
using namespace tcestd::test;

namespace {

// The tangent at 0.85 rad while the release runs at about 0.62-0.68 rad: tcsim's cam lever is
// 6-9 % longer there (g'(0.64) / g'(0.85) = 1.079).
constexpr double kOperatingRad = 0.85;
constexpr double kTouchpointM = 1.6e-3;

ActuatorParams lever_plant_params(bool told) {
  ActuatorParams a = cubic_cam(kOperatingRad);
  a.lever_follows_cam = told;
  return a;
}

}  // namespace

TEST_CASE("the lever ratio is the cam's local slope against the tangent's, 1 when not told",
          "[touchpoint][model][lever]") {
  const ActuatorModel told(lever_plant_params(true));
  const ActuatorModel plain(lever_plant_params(false));
  // g'(p) = 0.016 - 2 0.006917 p + 3 0.002315 p^2 (touchpoint_cases.hpp's cubic).
  const auto slope = [](double p) { return 0.016 - 2 * 0.006917 * p + 3 * 0.002315 * p * p; };
  CHECK(told.cam_lever_factor(0.64) == Approx(slope(0.64) / slope(kOperatingRad)).epsilon(1e-12));
  CHECK(told.cam_lever_factor(kOperatingRad) == Approx(1.0).epsilon(1e-12));
  CHECK(plain.cam_lever_factor(0.64) == 1.0);
  // A cam whose slope turns negative beyond its travel (g' = 0.016 - 0.04 p < 0 above 0.4 rad):
  // there the tangent's lever stands, never a lever of 0 or below.
  ActuatorParams turning = lever_plant_params(true);
  turning.cam_poly_m = {0.0, 0.016, -0.02, 0.0};
  turning.operating_cam_rad = 0.2;
  const ActuatorModel t(turning);
  CHECK(t.cam_lever_factor(0.3) == Approx(0.004 / 0.008).epsilon(1e-12));
  CHECK(t.cam_lever_factor(0.4) == 1.0);
  CHECK(t.cam_lever_factor(0.6) == 1.0);
}

TEST_CASE("adaptive: told the lever, a release on a virtual-work plant ends at the touchpoint",
          "[touchpoint][adaptive][lever]") {
  double worst_told = 0.0, worst_plain = 0.0, lever_end = 0.0;
  for (const bool told : {true, false}) {
    double worst = 0.0;  // the largest error over the adapting ticks
    AdaptiveParams p;
    p.friction.model = BallRampFrictionModel::kNone;
    p.period_s = kT;
    p.gamma = 0.2;
    p.actuator = lever_plant_params(told);
    // Started at the truth: what moves the estimate is the load model alone, not the start.
    p.initial_touchpoint_m = kTouchpointM;
    AdaptiveTouchpoint est(p);
    const ActuatorModel& m = est.model();
    SimActuator sim(p.actuator, kTouchpointM);
    sim.virtual_work = true;
    const double vb = -1e-3;  // a slow release through the last millimetre
    sim.th = m.motor_angle_rad(m.cam_angle_at_ball_rad(kTouchpointM + 1.0e-3));
    sim.om = vb / m.ball_per_motor_rad_at_m(sim.th / p.actuator.reduction_ratio);
    AdaptiveOutput o;
    for (int k = 0; k < 92; ++k) {
      // The voltage that holds the release quasi-statically against the plant's own load.
      const double w = vb / m.ball_per_motor_rad_at_m(sim.th / p.actuator.reduction_ratio);
      const double i = (sim.load(sim.th, w) + p.actuator.motor_damping_nms * w) /
                       p.actuator.torque_constant_nm_per_a;
      const double u = p.actuator.motor_resistance_ohm * i + p.actuator.back_emf_v_s_per_rad * w;
      if (k == 0) sim.cur = i;
      const double th2 = m.cam_angle_rad(sim.cam_volts());
      o = est.step(AdaptiveInput{tick_ns(k), u, m.motor_angle_rad(th2), sim.om, m.ball_m(th2),
                                 sim.om * m.ball_per_motor_rad_at_m(th2), k > 40, true});
      sim.advance(u, kT, 100);
      if (k > 40) worst = std::max(worst, std::fabs(o.x_ct_m - kTouchpointM));
    }
    const double th2_end = sim.th / p.actuator.reduction_ratio;
    lever_end = ActuatorModel(lever_plant_params(true)).cam_lever_factor(th2_end);
    INFO("lever told " << told << ": ball " << (sim.ball() - kTouchpointM) * 1e6
                       << " um beyond x_ct at cam " << th2_end << " rad, error "
                       << (o.x_ct_m - kTouchpointM) * 1e6 << " um, worst " << worst * 1e6);
    CHECK(sim.ball() > kTouchpointM);
    (told ? worst_told : worst_plain) = worst;
  }
  // Without the lever the plant's longer lever reads as more spring where the force is large
  // and the cam's departure from its tangent pulls the other way as the ball nears x_ct: the
  // estimate wanders by several um (+6 to -4 um here); told, it stays within a fraction of one.
  INFO("worst error told " << worst_told * 1e6 << " um, plain " << worst_plain * 1e6 << " um");
  CHECK(lever_end > 1.05);
  CHECK(worst_told < 1e-6);
  CHECK(worst_plain > 3e-6);
}

TEST_CASE("backstepping: told the lever, estimation on a virtual-work plant ends at x_ct",
          "[touchpoint][backstepping][lever]") {
  double err_told = 0.0, err_plain = 0.0;
  for (const bool told : {true, false}) {
    BacksteppingParams p;
    p.friction.model = BallRampFrictionModel::kNone;
    p.actuator = lever_plant_params(told);
    DeadbeatBackstepping bs(p);
    SimActuator sim(p.actuator, kTouchpointM);
    sim.virtual_work = true;
    BacksteppingOutput o;
    for (int k = 0; k < 1500; ++k) {
      const double u = drive_voltage(k);
      const double th2 = bs.model().cam_angle_rad(sim.cam_volts());
      o = bs.step(
          BacksteppingInput{tick_ns(k), u, bs.model().motor_angle_rad(th2), 1.0, true, true});
      sim.advance(u, kT);
    }
    INFO("lever told " << told << ": ball " << (sim.ball() - kTouchpointM) * 1e6
                       << " um beyond x_ct, error " << (o.x_ct_m - kTouchpointM) * 1e6 << " um");
    CHECK(sim.ball() > kTouchpointM);
    (told ? err_told : err_plain) = o.x_ct_m - kTouchpointM;
  }
  INFO("told " << err_told * 1e6 << " um, plain " << err_plain * 1e6 << " um");
  CHECK(std::fabs(err_told) < 2e-6);
  CHECK(std::fabs(err_told) < 0.02 * std::fabs(err_plain));
}
