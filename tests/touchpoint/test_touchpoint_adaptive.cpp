// The adaptive touchpoint scheme of Ch. 2 and its ball-ramp friction on analytic cases.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "sim_actuator.hpp"
#include "tcestd/estimators/touchpoint/adaptive.hpp"
#include "tcestd/estimators/touchpoint/ball_ramp_friction.hpp"
#include "tcestd/estimators/touchpoint/clutch_spring.hpp"
#include "tcestd/estimators/touchpoint/touchpoint_stage.hpp"
#include "touchpoint_cases.hpp"

using namespace tcestd::est;
using namespace tcestd::test;

namespace {

AdaptiveParams adaptive_params(BallRampFrictionModel fm = BallRampFrictionModel::kNone) {
  AdaptiveParams p;
  p.friction.model = fm;
  p.period_s = kT;
  return p;
}

AdaptiveInput adaptive_input(int k, const ActuatorModel& m, double u, double cam_v, double vel_mps,
                             bool adapt) {
  const double th2 = m.cam_angle_rad(cam_v);
  return AdaptiveInput{tick_ns(k),
                       u,
                       m.motor_angle_rad(th2),
                       vel_mps / m.ball_per_motor_rad_m(),
                       m.ball_m(th2),
                       vel_mps,
                       adapt,
                       true};
}

}  // namespace

TEST_CASE("ZOH discretization by the augmented exponential matches a fine integration",
          "[touchpoint][model]") {
  const ActuatorParams ap;
  const ActuatorModel m(ap);
  const DiscreteActuator d = m.discretize(kT);
  // Column j of A_d is the state after T from e_j with no input; B_ud the state from rest
  // under u = 1; B_dd under d = 1. Integrate the continuous (2.19) by RK4, fine steps.
  auto integrate = [&](ActuatorVector x, double u, double dd) {
    const int n = 20000;
    const double h = kT / n;
    for (int k = 0; k < n; ++k) {
      auto f = [&](const ActuatorVector& s) {
        return ActuatorVector(m.a() * s + m.b_u() * u + m.b_d() * dd);
      };
      const ActuatorVector k1 = f(x), k2 = f(x + h / 2 * k1), k3 = f(x + h / 2 * k2),
                           k4 = f(x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return x;
  };
  for (int j = 0; j < 3; ++j) {
    const ActuatorVector col = integrate(ActuatorVector::Unit(j), 0.0, 0.0);
    for (int i = 0; i < 3; ++i) CHECK(d.a_d(i, j) == Approx(col(i)).margin(1e-9).epsilon(1e-9));
  }
  const ActuatorVector bu = integrate(ActuatorVector::Zero(), 1.0, 0.0);
  const ActuatorVector bd = integrate(ActuatorVector::Zero(), 0.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    CHECK(d.b_ud(i) == Approx(bu(i)).epsilon(1e-8).margin(1e-12));
    CHECK(d.b_dd(i) == Approx(bd(i)).epsilon(1e-8).margin(1e-12));
  }
  // (2.16): K and d at the nominal touchpoint balance at the nominal touchpoint's angle.
  const double th1 = m.motor_angle_rad(m.cam_angle_at_ball_rad(ap.nominal_touchpoint_m));
  CHECK(m.stiffness_nm_per_rad() * th1 + m.d_from_touchpoint(ap.nominal_touchpoint_m) ==
        Approx(0.0).margin(1e-12));
}

TEST_CASE("a constant d is recovered from a simulated linear actuator to 1e-6 relative",
          "[touchpoint][adaptive]") {
  AdaptiveParams p = adaptive_params();
  p.gamma = 1.0;
  p.tau = 1e-3;
  AdaptiveTouchpoint est(p);
  const double x_true = 1.83e-3;
  SimActuator sim(p.actuator, x_true);
  sim.linear = true;  // the plant is exactly (2.19)
  const double d_true = est.model().d_from_touchpoint(x_true);
  AdaptiveOutput o;
  for (int k = 0; k < 400; ++k) {
    const double u = drive_voltage(k);
    AdaptiveInput in = adaptive_input(k, est.model(), u, sim.cam_volts(), 0.0, true);
    in.ball_m = 1.0;  // linear plant: always "engaged"
    o = est.step(in);
    sim.advance(u, kT);
  }
  CHECK(std::fabs(o.d_nm - d_true) / std::fabs(d_true) < 1e-6);
  CHECK(std::fabs(o.x_ct_m - x_true) / x_true < 1e-6);
  CHECK(o.converged);
  CHECK(o.valid);
}

TEST_CASE("cubic cam: the tangent (2.16) plus the cam's departure through G_d recovers x_ct",
          "[touchpoint][adaptive][cam]") {
  // Ch. 3's load h(x_1) + d with the cubic (3.3); the adaptive scheme keeps the linear
  // (2.19) at the tangent and feeds the rest through G_d as a known load (held over the
  // period, so exact only while the cam angle is steady: the drive settles, then creeps).
  const double x_true = 1.70e-3;
  for (const double op : {0.62, 0.705, 0.80}) {
    AdaptiveParams p = adaptive_params();
    p.actuator = cubic_cam(op);
    p.gamma = 1.0;
    p.tau = 1e-3;
    AdaptiveTouchpoint est(p);
    CHECK(est.model().operating_cam_rad() == op);
    CHECK(est.model().ball_off_tangent_m(op) == Approx(0.0).margin(1e-15));
    SimActuator sim(p.actuator, x_true);
    sim.linear = true;
    sim.th = 50.0 * 0.70;
    AdaptiveOutput o;
    for (int k = 0; k < 1500; ++k) {
      const double u = 9.0 + 0.5 * std::sin(0.3 * k * kT);
      AdaptiveInput in = adaptive_input(k, est.model(), u, sim.cam_volts(), 0.0, true);
      in.ball_m = 1.0;
      o = est.step(in);
      sim.advance(u, kT);
    }
    INFO("operating angle " << op << " estimate " << o.x_ct_m);
    CHECK(std::fabs(o.x_ct_m - x_true) / x_true < 1e-5);
    CHECK(o.valid);
  }
  // The backstepping's h(x_1) (3.2) defaults to the actuator's cubic, and h + d is the same
  // load k_c c_f (x_b - x_ct) with the same d as the adaptive scheme's.
  {
    BacksteppingParams bp;
    bp.actuator = cubic_cam(0.705);
    const DeadbeatBackstepping bs(bp);
    const ActuatorModel& bm = bs.model();
    for (const double t2 : {0.6, 0.705, 0.9}) {
      const double x1 = bm.motor_angle_rad(t2);
      CHECK(bs.h(x1) + bm.d_from_touchpoint(x_true) ==
            Approx(bm.d_per_touchpoint_nm_per_m() * (bm.ball_m(t2) - x_true)).margin(1e-12));
    }
  }
  // The inverse of the cubic.
  const ActuatorModel m(cubic_cam(0.705));
  for (const double t : {0.3, 0.7, 1.1})
    CHECK(m.cam_angle_at_ball_rad(m.ball_m(t)) == Approx(t).epsilon(1e-12));
  // The affine cam (the default) has no departure from its tangent.
  const ActuatorModel lin{ActuatorParams{}};
  CHECK(lin.cam_is_affine());
  CHECK(lin.ball_off_tangent_m(1.1) == 0.0);
  CHECK(lin.tangent_intercept_m() == Approx(0.0).margin(1e-18));
}

TEST_CASE("the projection clips at the bounds and leaves them again", "[touchpoint][adaptive]") {
  AdaptiveParams p = adaptive_params();
  p.gamma = 0.5;
  p.touchpoint_min_m = 1.2e-3;
  p.touchpoint_max_m = 1.8e-3;
  AdaptiveTouchpoint est(p);
  SimActuator sim(p.actuator, 2.2e-3);  // beyond the upper bound
  sim.linear = true;
  AdaptiveOutput o;
  int at_bound = 0;
  for (int k = 0; k < 300; ++k) {
    const double u = drive_voltage(k);
    AdaptiveInput in = adaptive_input(k, est.model(), u, sim.cam_volts(), 0.0, true);
    in.ball_m = 1.0;
    o = est.step(in);
    at_bound += o.at_bound;
    sim.advance(u, kT);
  }
  CHECK(o.x_ct_m == Approx(1.8e-3).epsilon(1e-12));
  CHECK(o.at_bound);
  CHECK(at_bound > 100);
  // The printed (2.24) would freeze here for good; the projection follows the touchpoint back.
  sim.x_ct = 1.5e-3;
  for (int k = 300; k < 700; ++k) {
    const double u = drive_voltage(k);
    AdaptiveInput in = adaptive_input(k, est.model(), u, sim.cam_volts(), 0.0, true);
    in.ball_m = 1.0;
    o = est.step(in);
    sim.advance(u, kT);
  }
  CHECK_FALSE(o.at_bound);
  CHECK(o.x_ct_m == Approx(1.5e-3).epsilon(1e-6));
}

TEST_CASE("held outside the trigger, NaN rejected at the door", "[touchpoint][adaptive]") {
  AdaptiveParams p = adaptive_params();
  p.gamma = 0.5;
  AdaptiveTouchpoint est(p);
  SimActuator sim(p.actuator, 1.7e-3);
  sim.linear = true;
  AdaptiveOutput o;
  for (int k = 0; k < 300; ++k) {
    const double u = drive_voltage(k);
    AdaptiveInput in = adaptive_input(k, est.model(), u, sim.cam_volts(), 0.0, true);
    in.ball_m = 1.0;
    o = est.step(in);
    sim.advance(u, kT);
  }
  const double held = o.x_ct_m;
  REQUIRE(o.valid);
  sim.x_ct = 1.4e-3;  // the touchpoint moves while the trigger is off: the estimate holds
  for (int k = 300; k < 400; ++k) {
    const double u = drive_voltage(k);
    AdaptiveInput in = adaptive_input(k, est.model(), u, sim.cam_volts(), 0.0, false);
    in.ball_m = 1.0;
    o = est.step(in);
    CHECK_FALSE(o.adapted);
    sim.advance(u, kT);
  }
  CHECK(o.x_ct_m == held);
  CHECK(o.valid);
  AdaptiveInput bad = adaptive_input(400, est.model(), std::nan(""), sim.cam_volts(), 0.0, true);
  o = est.step(bad);
  CHECK((o.health & adaptive_touchpoint_health::kRejectedInput) != 0);
  CHECK(o.x_ct_m == held);
  bad = adaptive_input(401, est.model(), 1.0, INFINITY, 0.0, true);
  o = est.step(bad);
  CHECK((o.health & adaptive_touchpoint_health::kRejectedInput) != 0);
  CHECK(std::isfinite(o.x_ct_m));
}

TEST_CASE("MGKF branches, continuity at |F_e| = F_s, and the jump at v_0",
          "[touchpoint][friction]") {
  BallRampFrictionParams p;
  const BallRampFriction f(p);
  const double fn = 1.0e4;
  const double fs = p.stiction_n + p.stiction_per_load * fn;
  const double fc = p.coulomb_n + p.coulomb_per_load * fn;
  // Kinetic above v_0, with the sign of v; the Stribeck term of (2.33) decays
  // (docs/equations.md "Slips in the text").
  const BallRampFrictionResult kin = f.force(2e-3, fn, 0.0);
  CHECK(kin.branch == BallRampFrictionBranch::kKinetic);
  CHECK(kin.f_f_n == Approx(fc + (fs - fc) * std::exp(-4.0) + p.viscous_n_s_per_m * 2e-3));
  CHECK(f.force(-2e-3, fn, 0.0).f_f_n == Approx(-kin.f_f_n));
  // Far above v_s the level approaches the Coulomb level plus viscous.
  CHECK(f.kinetic(0.05, fn) == Approx(fc + p.viscous_n_s_per_m * 0.05).epsilon(1e-9));
  // Static inside the band: F_f = -F_e.
  const BallRampFrictionResult st = f.force(1e-4, fn, 0.3 * fs);
  CHECK(st.branch == BallRampFrictionBranch::kStatic);
  CHECK(st.f_f_n == Approx(-0.3 * fs));
  // At the stiction limit: -F_s sign(F_e), continuous with -F_e at |F_e| = F_s.
  const BallRampFrictionResult br = f.force(-1e-4, fn, 2.0 * fs);
  CHECK(br.branch == BallRampFrictionBranch::kBreakaway);
  CHECK(br.f_f_n == Approx(-fs));
  CHECK(f.force(0.0, fn, fs * (1 - 1e-12)).f_f_n ==
        Approx(f.force(0.0, fn, fs * (1 + 1e-12)).f_f_n));
  CHECK(f.force(0.0, fn, -fs * (1 - 1e-12)).f_f_n == Approx(fs));
  // At v_0: the breakaway value F_s and the kinetic F_g(v_0) differ only by what the Stribeck
  // curve and the viscous term have shed by v_0; it vanishes as v_0/v_s -> 0.
  const double v0 = p.static_velocity_mps;
  const double inside = f.force(v0, fn, -2.0 * fs).f_f_n;                // |v| <= v_0: breakaway
  const double outside = f.force(v0 * (1 + 1e-9), fn, -2.0 * fs).f_f_n;  // kinetic
  CHECK(inside == Approx(fs));
  const double jump = (fs - fc) * (1 - std::exp(-std::pow(v0 / p.stribeck_velocity_mps, 2.0))) +
                      -p.viscous_n_s_per_m * v0;
  CHECK(inside - outside == Approx(jump).epsilon(1e-6));
  BallRampFrictionParams q = p;
  q.static_velocity_mps = 1e-6;
  q.viscous_n_s_per_m = 0.0;
  const BallRampFriction g(q);
  CHECK(g.force(1e-6, fn, -2 * fs).f_f_n - g.force(1e-6 * (1 + 1e-9), fn, -2 * fs).f_f_n ==
        Approx(0.0).margin(1e-3 * fs));
  // GKF: static only at exactly zero; Coulomb: constant level with the sign of v.
  p.model = BallRampFrictionModel::kGkf;
  CHECK(BallRampFriction(p).force(1e-6, fn, 0.0).branch == BallRampFrictionBranch::kKinetic);
  CHECK(BallRampFriction(p).force(0.0, fn, 0.0).branch == BallRampFrictionBranch::kStatic);
  p.model = BallRampFrictionModel::kCoulomb;
  CHECK(BallRampFriction(p).force(-1e-6, fn, 0.0).f_f_n == Approx(-fc));
  CHECK(BallRampFriction(p).force(0.0, fn, 0.0).f_f_n == 0.0);
}

TEST_CASE("the friction correction recovers the touchpoint under kinetic friction",
          "[touchpoint][adaptive][friction]") {
  // The plant carries MGKF friction on a slow release; the estimator with the same model
  // (fed through G_d, the (2.28)-(2.29) correction) recovers x_ct, the one without does not.
  for (BallRampFrictionModel fm : {BallRampFrictionModel::kMgkf, BallRampFrictionModel::kNone}) {
    AdaptiveParams p = adaptive_params(fm);
    p.gamma = 0.2;
    AdaptiveTouchpoint est(p);
    const double x_true = 1.6e-3;
    const ActuatorModel& m = est.model();
    const BallRampFriction truth(BallRampFrictionParams{});
    // Quasi-static release at -2 mm/s from 0.6 mm beyond the touchpoint: per sample, the
    // actuator state that (2.18) balances with the friction-laden load, and the ZOH voltage
    // that holds it (the simulated controller).
    const double vb = -1e-3;
    AdaptiveOutput o;
    // The integrated plant with friction, driven by the voltage that would hold a constant
    // release velocity quasi-statically (ZOH per sample).
    SimActuator sim(p.actuator, x_true);
    sim.friction = &truth;
    est.reset();
    sim.th = (x_true + 1.0e-3 - m.ball_m(0.0)) / m.ball_per_motor_rad_m();
    sim.om = vb / m.ball_per_motor_rad_m();
    double fric_force = 0.0;
    for (int k = 0; k < 95; ++k) {
      const double w = vb / m.ball_per_motor_rad_m();
      const double fn = p.actuator.clutch_stiffness_n_per_m * std::max(sim.ball() - x_true, 0.0);
      fric_force = truth.kinetic(vb, fn);
      const double tl = m.torque_per_force_m() * (fn + fric_force);
      const double i =
          (tl + p.actuator.motor_damping_nms * w) / p.actuator.torque_constant_nm_per_a;
      const double u = p.actuator.motor_resistance_ohm * i + p.actuator.back_emf_v_s_per_rad * w;
      if (k == 0) sim.cur = i;
      const double v_actual = sim.om * m.ball_per_motor_rad_m();
      AdaptiveInput in = adaptive_input(k, m, u, sim.cam_volts(), v_actual, k > 40);
      o = est.step(in);
      sim.advance(u, kT, 100);
    }
    INFO("friction " << fric_force << " N, error " << (o.x_ct_m - x_true) * 1e6 << " um");
    if (fm == BallRampFrictionModel::kMgkf)
      CHECK(std::fabs(o.x_ct_m - x_true) <
            0.02 * std::fabs(fric_force) / p.actuator.clutch_stiffness_n_per_m);
    else
      CHECK(std::fabs(o.x_ct_m - x_true) >
            0.5 * std::fabs(fric_force) / p.actuator.clutch_stiffness_n_per_m);
  }
}

TEST_CASE("the efficiency share keeps the release's load friction at speed",
          "[touchpoint][adaptive][friction]") {
  // The simulated actuator (RK4, spring 2.11) back-driven at 5 mm/s, five Stribeck velocities,
  // with a release efficiency of 0.6: a load-proportional loss without a Stribeck drop, as a
  // gear train's efficiency (docs/touchpoint.md "The friction at release speed"). The
  // estimator's MGKF has the calibration's levels: per load 0.4 static, the kinetic level tied
  // at 2/3 of it. Held at the true touchpoint, the one-sample estimate shows what the load
  // model implies (x'_ct of (2.29) less F_f/k_c, the friction fed through G_d): with the
  // efficiency share 1 the truth but for the known load's ZOH over a period of falling load
  // (about 10 um here), with 0 the dropped third of the loss in touchpoint, 0.4/3 of the
  // spring's travel.
  const double x_true = 1.6e-3, eta_b = 0.6, vb = -5e-3;
  const auto one_sample_error = [&](double share, double& travel) {
    AdaptiveParams p = adaptive_params(BallRampFrictionModel::kMgkf);
    p.friction.coulomb_n = p.friction.stiction_n = p.friction.viscous_n_s_per_m = 0.0;
    p.friction.stiction_per_load = 1.0 - eta_b;
    p.friction.coulomb_per_load = (1.0 - eta_b) * 2.0 / 3.0;
    p.friction.static_velocity_mps = 2e-5;
    p.friction.efficiency_share = share;
    p.settle_tau_s = 0.02;
    p.initial_touchpoint_m = x_true;
    AdaptiveTouchpoint est(p);
    const ActuatorModel& m = est.model();
    const ActuatorParams& a = p.actuator;
    SimActuator sim(p.actuator, x_true);
    sim.release_efficiency = eta_b;
    sim.th = m.motor_angle_rad(m.cam_angle_at_ball_rad(x_true + 1.5e-3));
    const double w = vb / m.ball_per_motor_rad_m();
    sim.om = w;
    double err = 0.0;
    for (int k = 0; k < 20; ++k) {
      // The voltage that holds the speed quasi-statically against the plant's load.
      const double tl = sim.load(sim.th, w);
      const double i = (tl + a.motor_damping_nms * w) / a.torque_constant_nm_per_a;
      if (k == 0) sim.cur = i;
      const double u = a.motor_resistance_ohm * i + a.back_emf_v_s_per_rad * w;
      const double v_actual = sim.om * m.ball_per_motor_rad_m();
      const AdaptiveOutput o = est.step(adaptive_input(k, m, u, sim.cam_volts(), v_actual, false));
      err = o.x_ct_uncorrected_m - o.f_f_n / a.clutch_stiffness_n_per_m - x_true;
      travel = sim.ball() - x_true;
      sim.advance(u, kT, 100);
    }
    return err;
  };
  double travel_kept = 0.0, travel_dropped = 0.0;
  const double kept = one_sample_error(1.0, travel_kept);
  const double dropped = one_sample_error(0.0, travel_dropped);
  INFO("one-sample error: share 1 " << kept * 1e6 << " um, share 0 " << dropped * 1e6 << " um at "
                                    << travel_dropped * 1e6 << " um of travel");
  REQUIRE(travel_dropped > 0.3e-3);
  CHECK(std::fabs(kept) < 0.025 * travel_kept);
  CHECK(dropped == Approx((1.0 - eta_b) / 3.0 * travel_dropped).epsilon(0.25));
}

TEST_CASE("reported SD agrees with the actual error over many seeds",
          "[touchpoint][adaptive][stats]") {
  AdaptiveParams p = adaptive_params();
  p.gamma = 0.05;
  const ActuatorModel m(p.actuator);
  const double noise_v = 0.005;  // cam sensor noise (V)
  SdTally tally;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> nd(0.0, 1.0);
    std::uniform_real_distribution<double> ux(1.3e-3, 1.9e-3);
    const double x_true = ux(rng);
    AdaptiveTouchpoint est(p);
    SimActuator sim(p.actuator, x_true);
    sim.linear = true;
    const int steps = 100 + static_cast<int>(seed % 7) * 40;
    AdaptiveOutput o;
    for (int k = 0; k < steps; ++k) {
      const double u = drive_voltage(k);
      AdaptiveInput in = adaptive_input(k, m, u, sim.cam_volts() + noise_v * nd(rng), 0.0, k > 30);
      in.ball_m = 1.0;
      o = est.step(in);
      sim.advance(u, kT, 40);
    }
    tally.add(std::fabs(o.x_ct_m - x_true), o.sd_m, o.converged, p.converged_sd_m);
  }
  tally.check();
}

TEST_CASE("a 0.12 V cam offset moves the estimate by the geometry's amount",
          "[touchpoint][drift]") {
  AdaptiveParams p = adaptive_params();
  p.gamma = 0.5;
  const ActuatorModel m(p.actuator);
  const double expected = m.ball_m(0.12 / p.actuator.cam_sensor_gain_v_per_rad) - m.ball_m(0.0);
  CHECK(expected == Approx(0.1e-3).epsilon(1e-9));  // the dissertation's "about 0.1 mm"
  double est_x[2];
  for (int c = 0; c < 2; ++c) {
    AdaptiveTouchpoint est(p);
    SimActuator sim(p.actuator, 1.6e-3);
    sim.linear = true;
    AdaptiveOutput o;
    for (int k = 0; k < 400; ++k) {
      const double u = drive_voltage(k);
      AdaptiveInput in = adaptive_input(k, m, u, sim.cam_volts() + 0.12 * c, 0.0, true);
      in.ball_m = 1.0;
      o = est.step(in);
      sim.advance(u, kT);
    }
    est_x[c] = o.x_ct_m;
  }
  CHECK(est_x[1] - est_x[0] == Approx(expected).epsilon(1e-6));
}

TEST_CASE("settling filter: the one-sample estimate settles within 12 ticks of engaging",
          "[touchpoint][adaptive]") {
  // A synthetic engagement on the simulated actuator (RK4, spring 2.11, no friction): the ball
  // off the clutch at rest for 1 s, a voltage step that pushes it to about 0.3 mm beyond the
  // true touchpoint (1.6 mm), then a release back towards it. The estimate is held at the
  // nominal 1.5 mm (no adaptation), so the one-sample estimate x_ct_uncorrected_m shows what
  // (2.22) gives at each tick. Off the clutch the filters carry the estimate's load, so on
  // engaging the text's y' reaches the truth with the actuator's slow mode (b_eff/K, about
  // 0.15 s); through F = D/Lambda it does within three ticks plus Lambda's settling.
  const double x_true = 1.6e-3;
  const auto ticks_to_settle = [&](double settle_tau_s, double& err_at_release_end) {
    AdaptiveParams p = adaptive_params();
    p.settle_tau_s = settle_tau_s;
    p.initial_touchpoint_m = 1.5e-3;
    AdaptiveTouchpoint est(p);
    SimActuator sim(p.actuator, x_true);
    const ActuatorModel& m = est.model();
    sim.th = m.motor_angle_rad(m.cam_angle_at_ball_rad(1.3e-3));
    const ActuatorParams& a = p.actuator;
    const double load = m.d_per_touchpoint_nm_per_m() * 0.3e-3;
    const double u_hold = a.motor_resistance_ohm / a.torque_constant_nm_per_a * load;
    int engaged_at = -1, settled_at = -1;
    for (int k = 0; k < 200; ++k) {
      // 1 s at rest, 0.3 s engaging, then the voltage falls linearly to a third over 0.7 s.
      const double u = k < 100 ? 0.0 : k < 130 ? u_hold : u_hold * (1.0 - (k - 130) / 105.0);
      const AdaptiveInput in{tick_ns(k), u, sim.th, 0.0, sim.ball(), 0.0, false, true};
      const AdaptiveOutput o = est.step(in);
      if (engaged_at < 0 && sim.ball() > x_true + 20e-6) engaged_at = k;
      const double err = std::fabs(o.x_ct_uncorrected_m - x_true);
      if (engaged_at >= 0) {
        if (err < 1e-6 && settled_at < 0) settled_at = k;
        if (err >= 1e-6) settled_at = -1;
      }
      err_at_release_end = err;
      sim.advance(u, kT);
    }
    REQUIRE(engaged_at > 100);
    INFO("engaged at tick " << engaged_at << ", settled at " << settled_at);
    return settled_at < 0 ? 1000 : settled_at - engaged_at;
  };
  double err_text = 0.0, err_settled = 0.0;
  const int text = ticks_to_settle(0.0, err_text);
  const int settled = ticks_to_settle(0.02, err_settled);
  INFO("ticks to 1 um: text " << text << ", settling filter " << settled);
  CHECK(settled <= 12);
  CHECK(text > 2 * settled);
  CHECK(err_settled < 1e-6);
}

TEST_CASE("the spring's knee: (2.11) without it, slope 0 at contact, k_c (e - e_k) beyond",
          "[touchpoint][spring]") {
  ActuatorParams a;
  a.clutch_stiffness_n_per_m = 2e7;
  for (const double e : {-1e-4, 0.0, 1e-6, 5e-5, 1e-3}) {
    CHECK(clutch_knee_departure_m(a, e) == 0.0);
    CHECK(clutch_normal_force_n(a, e) == (e > 0.0 ? 2e7 * e : 0.0));
  }
  a.clutch_spring_knee_m = 40e-6;
  CHECK(clutch_normal_force_n(a, 0.0) == 0.0);
  CHECK(clutch_normal_force_n(a, -1e-5) == 0.0);
  // Slope at contact: F(h)/h -> 0 (it is k_c h / (2 e_k) for small h).
  const double h = 1e-9;
  CHECK(clutch_normal_force_n(a, h) / h == Approx(2e7 * h / (2.0 * 40e-6)).epsilon(1e-3));
  // Far beyond the knee: a straight spring from x_ct + e_k.
  CHECK(clutch_normal_force_n(a, 1e-3) == Approx(2e7 * (1e-3 - 40e-6)).epsilon(1e-9));
  // Monotone and below (2.11) everywhere.
  double last = 0.0;
  for (int k = 1; k <= 200; ++k) {
    const double e = k * 2e-6, f = clutch_normal_force_n(a, e);
    CHECK(f > last);
    CHECK(f < 2e7 * e);
    last = f;
  }
  // The progression multiplies.
  a.clutch_spring_progression_per_m = 100.0;
  CHECK(clutch_normal_force_n(a, 1e-3) == Approx(2e7 * (1e-3 - 40e-6) * 1.1).epsilon(1e-9));
}

TEST_CASE("the knee as a known load: x_ct is where F_N starts, not where (2.11) would",
          "[touchpoint][adaptive][spring]") {
  // A slow release through the last millimetre on a plant whose pack has a 50 um knee: the
  // scheme told the knee recovers the touchpoint where F_N starts; with the straight (2.11)
  // it reports about x_ct + e_k, the start of the spring's straight part.
  const double x_true = 1.6e-3, knee = 50e-6;
  double err_with = 0.0, err_without = 0.0;
  for (const bool told : {true, false}) {
    AdaptiveParams p = adaptive_params();
    p.gamma = 0.2;
    if (told) p.actuator.clutch_spring_knee_m = knee;
    AdaptiveTouchpoint est(p);
    const ActuatorModel& m = est.model();
    SimActuator sim(p.actuator, x_true);
    sim.knee_m = knee;
    const double vb = -1e-3;
    sim.th = (x_true + 1.0e-3 - m.ball_m(0.0)) / m.ball_per_motor_rad_m();
    sim.om = vb / m.ball_per_motor_rad_m();
    AdaptiveOutput o;
    for (int k = 0; k < 92; ++k) {
      // The voltage that holds the release quasi-statically on the knee's spring.
      const double w = vb / m.ball_per_motor_rad_m();
      const double e = sim.ball() - x_true;
      const double fn =
          e > 0.0 ? p.actuator.clutch_stiffness_n_per_m * (e - knee * (1.0 - std::exp(-e / knee)))
                  : 0.0;
      const double i = (m.torque_per_force_m() * fn + p.actuator.motor_damping_nms * w) /
                       p.actuator.torque_constant_nm_per_a;
      const double u = p.actuator.motor_resistance_ohm * i + p.actuator.back_emf_v_s_per_rad * w;
      if (k == 0) sim.cur = i;
      AdaptiveInput in =
          adaptive_input(k, m, u, sim.cam_volts(), sim.om * m.ball_per_motor_rad_m(), k > 40);
      o = est.step(in);
      sim.advance(u, kT, 100);
    }
    INFO("knee told " << told << ": ball " << (sim.ball() - x_true) * 1e6
                      << " um beyond x_ct, error " << (o.x_ct_m - x_true) * 1e6 << " um");
    CHECK(sim.ball() > x_true);
    (told ? err_with : err_without) = o.x_ct_m - x_true;
  }
  CHECK(std::fabs(err_with) < 0.1 * knee);
  CHECK(err_without > 0.5 * knee);
}
