// Touchpoint estimators (Ch. 2-3 and the direct baseline) on analytic cases.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <vector>

#include "sim_actuator.hpp"
#include "tcestd/estimators/median_histogram.hpp"
#include "tcestd/estimators/touchpoint/adaptive.hpp"
#include "tcestd/estimators/touchpoint/backstepping.hpp"
#include "tcestd/estimators/touchpoint/direct.hpp"
#include "tcestd/estimators/touchpoint/friction.hpp"
#include "tcestd/estimators/touchpoint/identify.hpp"
#include "tcestd/estimators/touchpoint/touchpoint_stage.hpp"
#include "tcestd/estimators/touchpoint/trigger.hpp"

using namespace tcestd::est;
using tcestd::test::SimActuator;

namespace {

constexpr double kT = 0.01;

AdaptiveParams adaptive_params(FrictionModel fm = FrictionModel::kNone) {
  AdaptiveParams p;
  p.friction.model = fm;
  p.period_s = kT;
  return p;
}

// A voltage that holds the actuator beyond the touchpoint and keeps it moving a little.
double drive_voltage(int k) {
  return 8.0 + 1.5 * std::sin(0.7 * k * kT) + 0.8 * std::sin(5.3 * k * kT);
}

AdaptiveInput adaptive_input(const ActuatorModel& m, double u, double cam_v, double vel_mps,
                             bool adapt) {
  const double th2 = m.cam_angle_rad(cam_v);
  return AdaptiveInput{u,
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
    AdaptiveInput in = adaptive_input(est.model(), u, sim.cam_volts(), 0.0, true);
    in.ball_m = 1.0;  // linear plant: always "engaged"
    o = est.step(in);
    sim.advance(u, kT);
  }
  CHECK(std::fabs(o.d_nm - d_true) / std::fabs(d_true) < 1e-6);
  CHECK(std::fabs(o.x_ct_m - x_true) / x_true < 1e-6);
  CHECK(o.converged);
  CHECK(o.valid);
}

ActuatorParams cubic_cam(double operating_rad) {
  // tcsim's cam profile (3.3) and pack coordinate; the tangent at operating_rad.
  ActuatorParams a;
  a.cam_poly_m = {0.0, 0.016, -0.006917, 0.002315};
  a.ball_ramp_offset_m = -0.40e-3;
  a.operating_cam_rad = operating_rad;
  a.load_stiffness_nm_per_rad = 0.03;
  return a;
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
      AdaptiveInput in = adaptive_input(est.model(), u, sim.cam_volts(), 0.0, true);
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

TEST_CASE("cubic cam: the bench fit is linear in x_b, K the tangent's slope",
          "[touchpoint][identify][cam]") {
  const ActuatorParams truth = cubic_cam(0.705);
  const double x_true = 1.60e-3;
  SimActuator sim(truth, x_true);
  sim.virtual_work = true;  // the load through the cam's local slope, as (2.12)-(2.15)
  ActuatorIdentifyParams ip;
  ip.actuator = truth;
  ip.actuator.load_stiffness_nm_per_rad = 0.0;
  ip.actuator.operating_cam_rad = std::numeric_limits<double>::quiet_NaN();
  ip.period_s = kT;
  ActuatorIdentifier id(ip);
  sim.th = 50.0 * 0.9;
  double u = 2.7;  // holds the cam near 0.9 rad; ramped down, the spring drives it back
  for (int k = 0; k < 5000; ++k) {
    if (k >= 300 && k < 4300) u -= 2.4 / 4000.0;
    sim.advance(u, kT);
    id.step(ActuatorIdentifyInput{u, sim.cam_volts(), false, true});
  }
  const ActuatorIdentifyResult r = id.result(100, 0.05, 0.705, true, false);
  INFO("samples " << r.samples << " cam " << r.theta2_min_rad << ".." << r.theta2_max_rad);
  REQUIRE(r.ok);
  const ActuatorModel m(truth);
  CHECK(r.load_per_ball_nm_per_m == Approx(m.d_per_touchpoint_nm_per_m()).epsilon(0.01));
  CHECK(r.k_nm_per_rad == Approx(0.03).epsilon(0.01));
  CHECK(r.touchpoint_m == Approx(x_true).margin(2e-6));
  // At another angle: K is the same spring through the cam's slope there, K = kappa
  // (dx_b/dtheta_1)^2 by virtual work; the touchpoint does not move.
  const ActuatorIdentifyResult r2 =
      id.result(100, 0.05, std::numeric_limits<double>::quiet_NaN(), true, false);
  CHECK(r2.operating_theta2_rad == Approx(r2.median_theta2_rad));
  CHECK(r2.touchpoint_m == Approx(r.touchpoint_m).margin(2e-7));
  const double ratio =
      m.ball_per_motor_rad_at_m(r2.operating_theta2_rad) / m.ball_per_motor_rad_m();
  CHECK(r2.k_nm_per_rad / r.k_nm_per_rad == Approx(ratio * ratio).epsilon(1e-3));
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
    AdaptiveInput in = adaptive_input(est.model(), u, sim.cam_volts(), 0.0, true);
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
    AdaptiveInput in = adaptive_input(est.model(), u, sim.cam_volts(), 0.0, true);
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
    AdaptiveInput in = adaptive_input(est.model(), u, sim.cam_volts(), 0.0, true);
    in.ball_m = 1.0;
    o = est.step(in);
    sim.advance(u, kT);
  }
  const double held = o.x_ct_m;
  REQUIRE(o.valid);
  sim.x_ct = 1.4e-3;  // the touchpoint moves while the trigger is off: the estimate holds
  for (int k = 300; k < 400; ++k) {
    const double u = drive_voltage(k);
    AdaptiveInput in = adaptive_input(est.model(), u, sim.cam_volts(), 0.0, false);
    in.ball_m = 1.0;
    o = est.step(in);
    CHECK_FALSE(o.adapted);
    sim.advance(u, kT);
  }
  CHECK(o.x_ct_m == held);
  CHECK(o.valid);
  AdaptiveInput bad = adaptive_input(est.model(), std::nan(""), sim.cam_volts(), 0.0, true);
  o = est.step(bad);
  CHECK(o.rejected);
  CHECK(o.x_ct_m == held);
  bad = adaptive_input(est.model(), 1.0, INFINITY, 0.0, true);
  o = est.step(bad);
  CHECK(o.rejected);
  CHECK(std::isfinite(o.x_ct_m));
}

TEST_CASE("MGKF branches, continuity at |F_e| = F_s, and the jump at v_0",
          "[touchpoint][friction]") {
  FrictionParams p;
  const Friction f(p);
  const double fn = 1.0e4;
  const double fs = p.stiction_n + p.stiction_per_load * fn;
  const double fc = p.coulomb_n + p.coulomb_per_load * fn;
  // Kinetic above v_0, with the sign of v (2.33, Stribeck decaying: seed-notes item 1).
  const FrictionResult kin = f.force(2e-3, fn, 0.0);
  CHECK(kin.branch == FrictionBranch::kKinetic);
  CHECK(kin.f_f_n == Approx(fc + (fs - fc) * std::exp(-4.0) + p.viscous_n_s_per_m * 2e-3));
  CHECK(f.force(-2e-3, fn, 0.0).f_f_n == Approx(-kin.f_f_n));
  // Far above v_s the level approaches the Coulomb level plus viscous.
  CHECK(f.kinetic(0.05, fn) == Approx(fc + p.viscous_n_s_per_m * 0.05).epsilon(1e-9));
  // Static inside the band: F_f = -F_e.
  const FrictionResult st = f.force(1e-4, fn, 0.3 * fs);
  CHECK(st.branch == FrictionBranch::kStatic);
  CHECK(st.f_f_n == Approx(-0.3 * fs));
  // At the stiction limit: -F_s sign(F_e), continuous with -F_e at |F_e| = F_s.
  const FrictionResult br = f.force(-1e-4, fn, 2.0 * fs);
  CHECK(br.branch == FrictionBranch::kBreakaway);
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
  FrictionParams q = p;
  q.static_velocity_mps = 1e-6;
  q.viscous_n_s_per_m = 0.0;
  const Friction g(q);
  CHECK(g.force(1e-6, fn, -2 * fs).f_f_n - g.force(1e-6 * (1 + 1e-9), fn, -2 * fs).f_f_n ==
        Approx(0.0).margin(1e-3 * fs));
  // GKF: static only at exactly zero; Coulomb: constant level with the sign of v.
  p.model = FrictionModel::kGkf;
  CHECK(Friction(p).force(1e-6, fn, 0.0).branch == FrictionBranch::kKinetic);
  CHECK(Friction(p).force(0.0, fn, 0.0).branch == FrictionBranch::kStatic);
  p.model = FrictionModel::kCoulomb;
  CHECK(Friction(p).force(-1e-6, fn, 0.0).f_f_n == Approx(-fc));
  CHECK(Friction(p).force(0.0, fn, 0.0).f_f_n == 0.0);
}

TEST_CASE("the friction correction recovers the touchpoint under kinetic friction",
          "[touchpoint][adaptive][friction]") {
  // The plant carries MGKF friction on a slow release; the estimator with the same model
  // (fed through G_d, the (2.28)-(2.29) correction) recovers x_ct, the one without does not.
  for (FrictionModel fm : {FrictionModel::kMgkf, FrictionModel::kNone}) {
    AdaptiveParams p = adaptive_params(fm);
    p.gamma = 0.2;
    AdaptiveTouchpoint est(p);
    const double x_true = 1.6e-3;
    const ActuatorModel& m = est.model();
    const Friction truth(FrictionParams{});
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
      AdaptiveInput in = adaptive_input(m, u, sim.cam_volts(), v_actual, k > 40);
      o = est.step(in);
      sim.advance(u, kT, 100);
    }
    INFO("friction " << fric_force << " N, error " << (o.x_ct_m - x_true) * 1e6 << " um");
    if (fm == FrictionModel::kMgkf)
      CHECK(std::fabs(o.x_ct_m - x_true) <
            0.02 * std::fabs(fric_force) / p.actuator.clutch_stiffness_n_per_m);
    else
      CHECK(std::fabs(o.x_ct_m - x_true) >
            0.5 * std::fabs(fric_force) / p.actuator.clutch_stiffness_n_per_m);
  }
}

namespace {
// How a reported SD covers the actual errors over many seeds: 55-85 % within 1 SD, more than
// 90 % within 2 SD, and "converged" almost never with an error above 3x its threshold.
struct SdTally {
  int n = 0, in1 = 0, in2 = 0, conv = 0, conv_bad = 0;
  void add(double err, double sd, bool converged, double converged_sd) {
    ++n;
    in1 += err < sd;
    in2 += err < 2.0 * sd;
    if (converged) {
      ++conv;
      conv_bad += err > 3.0 * converged_sd;
    }
  }
  void check() const {
    INFO("within 1 SD: " << in1 << "/" << n << ", within 2 SD: " << in2 << "/" << n
                         << ", converged " << conv << " (bad " << conv_bad << ")");
    CHECK(in1 > 0.55 * n);
    CHECK(in1 < 0.85 * n);
    CHECK(in2 > 0.90 * n);
    CHECK(conv > 0);
    CHECK(conv_bad <= conv / 50);
  }
};
}  // namespace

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
      AdaptiveInput in = adaptive_input(m, u, sim.cam_volts() + noise_v * nd(rng), 0.0, k > 30);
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
      AdaptiveInput in = adaptive_input(m, u, sim.cam_volts() + 0.12 * c, 0.0, true);
      in.ball_m = 1.0;
      o = est.step(in);
      sim.advance(u, kT);
    }
    est_x[c] = o.x_ct_m;
  }
  CHECK(est_x[1] - est_x[0] == Approx(expected).epsilon(1e-6));
}

TEST_CASE("canonical vs deadbeat closed loops (3.31)-(3.32), Fig. 3.3 pole sets",
          "[touchpoint][backstepping]") {
  const Eigen::Vector3d b(0, 0, 1);
  const Eigen::RowVector3d c(1, 0, 0);
  // (3.32) with the text's numbers for poles at 0.6.
  const Eigen::Matrix3d m06 = canonical_closed_loop(0.6);
  CHECK(-m06(2, 0) == Approx(-0.216));
  CHECK(-m06(2, 1) == Approx(1.08));
  CHECK(-m06(2, 2) == Approx(-1.8));
  auto run = [&](const Eigen::Matrix3d& a, int steps, int& settle) {
    Eigen::Vector3d z = Eigen::Vector3d::Zero();
    double y = 0;
    settle = -1;
    for (int k = 1; k <= steps; ++k) {
      z = a * z + b * 1.0;  // r = 1, no estimation error
      y = c * z;
      if (settle < 0 && std::fabs(y - 1.0) < 1e-12) settle = k;
      if (std::fabs(y - 1.0) >= 1e-12) settle = -1;
    }
    return y;
  };
  int s_db = 0, s06 = 0, s03 = 0;
  CHECK(run(deadbeat_closed_loop(), 50, s_db) == Approx(1.0).epsilon(1e-15));
  CHECK(s_db == 3);  // deadbeat: exact within three steps
  const double y06 = run(m06, 400, s06), y03 = run(canonical_closed_loop(0.3), 400, s03);
  CHECK(s06 < 0);
  CHECK(s03 < 0);
  // The canonical loops converge to r / (1 + m_1 + m_2 + m_3) = r / (1 - p)^3, not to r.
  CHECK(y06 == Approx(1.0 / std::pow(0.4, 3)).epsilon(1e-9));
  CHECK(y03 == Approx(1.0 / std::pow(0.7, 3)).epsilon(1e-9));
  // ... and slower: distance from their final value after 3 and 10 steps.
  int dummy;
  CHECK(std::fabs(run(m06, 10, dummy) - y06) >
        std::fabs(run(canonical_closed_loop(0.3), 10, dummy) - y03));
  CHECK(std::fabs(run(canonical_closed_loop(0.3), 3, dummy) - y03) > 0.1);
  // With all poles at 0 the canonical loop is the deadbeat one.
  CHECK(canonical_closed_loop(0.0).isApprox(deadbeat_closed_loop()));
}

TEST_CASE("deadbeat backstepping tracks exactly within three steps of the estimate converging",
          "[touchpoint][backstepping]") {
  BacksteppingParams p;
  p.friction.model = FrictionModel::kNone;
  p.forgetting = 1.0;
  p.initial_covariance = 1e6;
  p.kappa = 1e-12;
  p.touchpoint_min_m = 0.5e-3;
  p.touchpoint_max_m = 3e-3;
  DeadbeatBackstepping bs(p);
  const ActuatorParams& a = p.actuator;
  const double x_true = 1.7e-3;
  const double d = bs.model().d_from_touchpoint(x_true);
  // The plant is the Euler model (3.6) itself, as in the text's Fig. 3.3-3.9.
  double x1 = 40.0, x2 = 0.0, x3 = 0.0;
  auto ref = [](int k) { return 40.0 + 5.0 * std::sin(0.02 * k); };
  int converged_at = -1;
  double max_err_after = 0.0;
  for (int k = 0; k < 300; ++k) {
    BacksteppingControlInput in{x1, x2, x3, ref(k + 3), true, true, true};
    const BacksteppingControlOutput o = bs.control(in);
    REQUIRE_FALSE(o.refused);
    if (converged_at < 0 && std::fabs(o.d_nm - d) < 1e-9 * std::fabs(d)) converged_at = k;
    if (converged_at >= 0 && k >= converged_at + 3)
      max_err_after = std::max(max_err_after, std::fabs(x1 - ref(k)));
    // Plant (3.6), unsaturated command.
    const double u = o.u_unsaturated_v;
    const double nx1 = x1 + kT * x2;
    const double nx2 = x2 + kT * (x3 + bs.g2(x1, x2, 0.0) + d * bs.f2());
    const double nx3 = x3 + kT * (bs.beta() * u + bs.g3(x2, x3));
    x1 = nx1, x2 = nx2, x3 = nx3;
  }
  (void)a;
  REQUIRE(converged_at >= 0);
  CHECK(converged_at < 5);
  CHECK(max_err_after < 1e-6);
  // Stale inputs: a clear refusal, no command.
  BacksteppingControlInput stale{x1, x2, x3, 40.0, true, true, false};
  const BacksteppingControlOutput r = bs.control(stale);
  CHECK(r.refused);
  CHECK(std::isnan(r.u_v));
}

namespace {
// The backstepping beside a vehicle's controller: the drive voltage into the linear simulated
// actuator (touchpoint x_true), the scheme fed that voltage and the cam angle, adapting.
BacksteppingOutput run_estimation_only(DeadbeatBackstepping& bs, double x_true, int steps) {
  SimActuator sim(bs.params().actuator, x_true);
  sim.linear = true;
  BacksteppingOutput o;
  for (int k = 0; k < steps; ++k) {
    const double u = drive_voltage(k);
    const double th2 = bs.model().cam_angle_rad(sim.cam_volts());
    o = bs.step(BacksteppingInput{u, bs.model().motor_angle_rad(th2), 1.0, true, true});
    sim.advance(u, kT);
  }
  return o;
}
}  // namespace

TEST_CASE("backstepping estimation-only recovers d from cam position and voltage",
          "[touchpoint][backstepping]") {
  BacksteppingParams p;
  p.friction.model = FrictionModel::kNone;
  DeadbeatBackstepping bs(p);
  const double x_true = 1.65e-3;
  const BacksteppingOutput o = run_estimation_only(bs, x_true, 1500);
  INFO("x_ct " << o.x_ct_m << " sd " << o.sd_m);
  // Euler (3.5) on a plant whose electrical pole is faster than T: close, not exact.
  CHECK(std::fabs(o.x_ct_m - x_true) < 0.01 * x_true);
}

TEST_CASE("backstepping: reported SD agrees with the actual error over many seeds",
          "[touchpoint][backstepping][stats]") {
  // The plant is the estimator's own discrete model: the Euler recursion (3.6) for x_1 and x_2
  // (x_2(k) = (x_1(k+1) - x_1(k))/T, so x_1(k+2) = 2 x_1(k+1) - x_1(k) + T^2 (x_3(k) + g_2 + d
  // f_2)), with x_3 = (K_t/J_m) i from the same exact current observer of (2.1) the estimator runs,
  // fed by the true voltage and the true Euler speed. Without noise the regression (3.10)-(3.12) is
  // exact on it, so the error is the noise's alone (the continuous plant adds a ~1 % bias).
  // Noise: white on the measured cam angle (through x_1) and on the measured voltage (the real
  // car's 100 Hz snapshot of a 1 kHz PID voltage), three mixes across the seeds. Here: 136/210
  // within 1 SD, 194/210 within 2 SD (seeds +1000, +2000, +3000: 150/200, 150/202, 150/200);
  // the old SD (lag-0 residual variance times P/kappa) gave 200/210 and 210/210, none converged.
  BacksteppingParams p;
  p.friction.model = FrictionModel::kNone;
  p.forgetting = 0.99;
  p.converged_sd_m = 1.5e-6;
  const ActuatorParams& a = p.actuator;
  const double pole = std::exp(-a.motor_resistance_ohm * kT / a.motor_inductance_h);
  struct Mix {
    double cam_v, volt_v;
  };
  const Mix mixes[3] = {{0.5e-3, 0.5}, {2.0e-3, 0.3}, {5.0e-3, 0.1}};
  SdTally tally;
  int mix_n[3] = {0, 0, 0}, mix_in1[3] = {0, 0, 0}, mix_in2[3] = {0, 0, 0};
  double ratio_sum[3] = {0, 0, 0};
  for (unsigned seed = 1; seed <= 210; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> nd(0.0, 1.0);
    std::uniform_real_distribution<double> ux(1.3e-3, 1.9e-3);
    const double x_true = ux(rng);
    const Mix& mix = mixes[seed % 3];
    DeadbeatBackstepping bs(p);
    const ActuatorModel& m = bs.model();
    const double d = m.d_from_touchpoint(x_true);
    // cam noise in volts -> motor angle (rad): i_r / sensor gain.
    const double sd_x1 = mix.cam_v * a.reduction_ratio / a.cam_sensor_gain_v_per_rad;
    const int steps = 300 + static_cast<int>(seed % 7) * 100;
    double x1p = m.motor_angle_rad(m.cam_angle_at_ball_rad(1.8e-3));  // x_1(k-1)
    double x1 = x1p, x1n = x1p;                                       // x_1(k), x_1(k+1)
    double cur = 0.0;
    BacksteppingOutput o;
    double x1m_prev = x1;
    for (int k = 0; k < steps; ++k) {
      // The vehicle's controller, from the measured angle: the drive voltage plus a partial
      // back-EMF compensation, without which the Euler plant's delayed electrical damping
      // (T K_t K_e/(R J_m) = 0.74 per step) oscillates and diverges.
      const double x1m = x1 + sd_x1 * nd(rng);
      const double u = drive_voltage(k) + 0.025 * (x1m - x1m_prev) / kT;
      x1m_prev = x1m;
      o = bs.step(BacksteppingInput{u + mix.volt_v * nd(rng), x1m, 1.0, k > 30, true});
      // Plant, one step: x_3(k) from i(k); x_1(k+2) by (3.6); i(k+1) by the observer.
      const double x3 = a.torque_constant_nm_per_a / a.motor_inertia_kgm2 * cur;
      const double x2 = (x1n - x1) / kT;
      const double x1nn = 2.0 * x1n - x1 + kT * kT * (x3 + bs.g2(x1, x2, 0.0) + d * bs.f2());
      cur = pole * cur +
            (1.0 - pole) * (u - a.back_emf_v_s_per_rad * (x1 - x1p) / kT) / a.motor_resistance_ohm;
      x1p = x1, x1 = x1n, x1n = x1nn;
    }
    REQUIRE(std::isfinite(o.x_ct_m));
    const double err = std::fabs(o.x_ct_m - x_true);
    tally.add(err, o.sd_m, o.converged, p.converged_sd_m);
    ++mix_n[seed % 3];
    mix_in1[seed % 3] += err < o.sd_m;
    mix_in2[seed % 3] += err < 2.0 * o.sd_m;
    ratio_sum[seed % 3] += err * err / (o.sd_m * o.sd_m);
  }
  std::ostringstream per_mix;
  for (int i = 0; i < 3; ++i)
    per_mix << "cam " << mixes[i].cam_v * 1e3 << " mV + voltage " << mixes[i].volt_v
            << " V: within 1 SD " << mix_in1[i] << "/" << mix_n[i] << ", 2 SD " << mix_in2[i]
            << ", mean (err/SD)^2 " << ratio_sum[i] / mix_n[i] << "; ";
  INFO(per_mix.str());
  tally.check();
}

TEST_CASE("direct detection takes the ball position at the slip drop", "[touchpoint][direct]") {
  DirectParams p;
  p.detection_lag_s = 0.0;
  p.average_gain = 1.0;
  p.slip_drop_rpm = 8.0;
  p.window_m = 0.6e-3;  // the slow slip drop is found 0.4 mm past the touchpoint
  DirectDetection dd(p);
  const double x_true = 1.55e-3;
  DirectOutput o;
  for (int e = 0; e < 3; ++e) {
    double xb = 0.5e-3;
    for (int k = 0; k < 400; ++k) {
      const double vb = k < 100 ? 0.0 : 2e-3;
      xb += vb * 0.01;
      const double slip = 20.0 - (xb > x_true ? 2e4 * (xb - x_true) * 1e3 / 1e3 : 0.0);
      o = dd.step(DirectInput{xb, vb, true, slip, true, 10.0, true});
      if (xb > 2.5e-3) break;
    }
  }
  CHECK(o.valid);
  CHECK(o.detections == 3);
  // Detected at the first sample with slip drop > 8 rpm: 0.4 um past the touchpoint per rpm.
  CHECK(o.x_ct_m == Approx(x_true + 8.0 / 2e4).margin(2.1e-5));
}

TEST_CASE("direct detection on release, and nothing from a standstill launch",
          "[touchpoint][direct]") {
  DirectParams p;  // the defaults: window 0.3 mm, |slip - baseline| > 1 rpm
  p.average_gain = 1.0;
  const double x_true = 1.56e-3;
  // A standstill launch: the wheels do not turn before the clutch catches (the ABS reads 0),
  // and the vehicle speed is below the gate: no detection, no false one.
  {
    DirectDetection dd(p);
    DirectOutput o;
    double xb = 1.1e-3;
    for (int k = 0; k < 300; ++k) {
      const double vb = k < 100 ? 0.0 : 4e-3;
      xb = std::min(xb + vb * 0.01, 1.8e-3);
      o = dd.step(DirectInput{xb, vb, true, 0.0, true, k * 0.005, true});
    }
    CHECK_FALSE(o.valid);
    CHECK(o.detections == 0);
  }
  // A release at speed: locked (slip 0) while the ball is beyond the window, the open-clutch
  // slip (2.5 rpm) as soon as the ball is below the touchpoint: detected at the first sample
  // past it, which the fast release (4 mm/s, 40 um per tick) puts within one tick's travel.
  DirectDetection dd(p);
  DirectOutput o;
  for (int e = 0; e < 3; ++e) {
    double xb = 1.85e-3;
    for (int k = 0; k < 200; ++k) {
      const double vb = k < 100 ? 0.0 : -4e-3;
      xb = std::max(xb + vb * 0.01, 1.1e-3);
      const double slip = xb < x_true ? 2.5 : 0.0;
      o = dd.step(DirectInput{xb, vb, true, slip, true, 12.0, true});
    }
    for (int k = 0; k < 50; ++k) o = dd.step(DirectInput{1.1e-3, 0.0, true, 2.5, true, 12.0, true});
  }
  CHECK(o.valid);
  CHECK(o.detections == 3);
  CHECK(o.x_ct_m <= x_true);
  CHECK(o.x_ct_m > x_true - 4e-3 * 0.01 - 1e-9);
}

TEST_CASE("K and d identified from a back-driven actuator whose K is not the geometry's",
          "[touchpoint][identify]") {
  // The plant's K differs from what (2.15) gives for the assumed geometry (docs/tcsim.md).
  ActuatorParams truth;
  truth.load_stiffness_nm_per_rad = 0.058;
  const double x_true = 1.60e-3;
  SimActuator sim(truth, x_true);
  ActuatorIdentifyParams ip;  // the assumed geometry: K 0.114 by (2.15)
  ip.period_s = kT;
  ActuatorIdentifier id(ip);
  REQUIRE(ActuatorModel(ip.actuator).stiffness_nm_per_rad() > 0.1);
  // Settle at 8 V, then let the spring drive the ball back by ramping the voltage down
  // (v_b about -2e-5 m/s), then a brake-on stretch that must be ignored.
  double u = 8.0;
  for (int k = 0; k < 5000; ++k) {
    if (k >= 300 && k < 3300) u -= 4.0 / 3000.0;
    const bool brake = k >= 3500;
    if (!brake) sim.advance(u, kT);
    id.step(ActuatorIdentifyInput{brake ? 0.0 : u, sim.cam_volts(), brake, true});
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ActuatorIdentifyResult r = id.result(100, 0.05, nan, true, false);
  REQUIRE(r.ok);
  CHECK(r.theta2_max_rad - r.theta2_min_rad > 0.05);
  CHECK(r.k_nm_per_rad == Approx(0.058).epsilon(0.005));
  CHECK(r.touchpoint_m == Approx(x_true).margin(2e-6));
  // On a linear plant the tangent of the quadratic fit is the same K anywhere in the range,
  // the straight line agrees, and an operating angle outside the samples is refused.
  const double mid = 0.5 * (r.theta2_min_rad + r.theta2_max_rad);
  const ActuatorIdentifyResult q = id.result(100, 0.05, mid, true, false);
  REQUIRE(q.ok);
  CHECK(q.k_nm_per_rad == Approx(0.058).epsilon(0.005));
  CHECK(q.touchpoint_m == Approx(x_true).margin(2e-6));
  const ActuatorIdentifyResult line = id.result(100, 0.05, mid, false, false);
  REQUIRE(line.ok);
  CHECK(line.k_nm_per_rad == Approx(0.058).epsilon(0.005));
  CHECK(line.touchpoint_m == Approx(x_true).margin(2e-6));
  CHECK_FALSE(id.result(100, 0.05, r.theta2_max_rad + 0.1, true, false).ok);
  // The operating angle defaults to the samples' median.
  CHECK(r.operating_theta2_rad == Approx(r.median_theta2_rad));
  CHECK(r.median_theta2_rad >= r.theta2_min_rad - 1e-3);
  CHECK(r.median_theta2_rad <= r.theta2_max_rad + 1e-3);
  // Too little spread: refused.
  ActuatorIdentifier few(ip);
  for (int k = 0; k < 50; ++k) few.step(ActuatorIdentifyInput{u, sim.cam_volts(), false, true});
  CHECK_FALSE(few.result(100, 0.05, nan, true, false).ok);
}

TEST_CASE(
    "spring and friction apart: a release efficiency below the engage efficiency and a "
    "constant motor-side friction",
    "[touchpoint][identify][friction]") {
  // The spring K_s = 0.058 N m/rad (affine cam, x_ct 1.6 mm); engaging the motor supplies the
  // spring's load / 0.70, back-driven the spring delivers 0.57 of it, and a constant 0.03 N m
  // at the motor opposes the motion. In the model (2.28) the spring is the mean of the two
  // directions, K_s (1/0.70 + 0.57)/2 = 0.9993 K_s, the per-load friction half their
  // difference relative to it, and the constant c_f F_0 = 0.03 N m.
  ActuatorParams truth;
  truth.load_stiffness_nm_per_rad = 0.058;
  const double x_true = 1.60e-3;
  SimActuator sim(truth, x_true);
  sim.engage_efficiency = 0.70;
  sim.release_efficiency = 0.57;
  sim.motor_friction_nm = 0.03;
  const double up = 1.0 / sim.engage_efficiency, down = sim.release_efficiency;
  const double k_spring = truth.load_stiffness_nm_per_rad * 0.5 * (up + down);
  const double mu_true = (up - down) / (up + down);
  const ActuatorModel tm(truth);
  const double c_f_true = k_spring / tm.ball_per_motor_rad_m() / truth.clutch_stiffness_n_per_m;
  const double f0_true = sim.motor_friction_nm / c_f_true;
  ActuatorIdentifyParams ip;  // the configured geometry; K identified
  ip.actuator = truth;
  ip.actuator.load_stiffness_nm_per_rad = 0.0;
  ip.period_s = kT;
  ip.friction.viscous_n_s_per_m = 0.0;
  ActuatorIdentifier id(ip);
  // Twice: 8 V, ramped down to 1 V (the spring drives the ball back once the motor torque is
  // below the release's 0.57 of the load), held, ramped up to 8 V (the motor drives it in);
  // a few 1e-5 m/s either way.
  double u = 8.0;
  for (int k = 0; k < 13200; ++k) {
    const int c = k % 6600;
    if (c >= 300 && c < 3300) u -= 7.0 / 3000.0;
    if (c >= 3600 && c < 6600) u += 7.0 / 3000.0;
    sim.advance(u, kT);
    id.step(ActuatorIdentifyInput{u, sim.cam_volts(), false, true});
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ActuatorIdentifyResult one = id.result(100, 0.05, nan, true, false);
  const ActuatorIdentifyResult r = id.result();
  INFO("samples " << r.engage_samples << " engaging, " << r.back_samples << " back");
  INFO("one direction K " << one.k_nm_per_rad << " x_ct " << one.touchpoint_m << "; both K "
                          << r.k_nm_per_rad << " x_ct " << r.touchpoint_m << " mu "
                          << r.stiction_per_load.value << " F0 " << r.stiction_n.value << " (true "
                          << k_spring << ", " << mu_true << ", " << f0_true << ")");
  REQUIRE(one.ok);
  REQUIRE(r.ok);
  CHECK(r.engage_samples > 1000);
  CHECK(r.back_samples > 1000);
  // Back-driven samples alone fold the release loss into K (0.57 K_s) and the constant
  // friction into the touchpoint (0.03 N m / (0.57 k_c c_f) = 45 um high).
  CHECK(one.k_nm_per_rad < 0.7 * k_spring);
  CHECK(one.touchpoint_m > x_true + 30e-6);
  // Both directions: the spring within 2 %, x_ct within 2 um, the levels within 5 %.
  CHECK(r.k_nm_per_rad == Approx(k_spring).epsilon(0.02));
  CHECK(r.k_nm_per_rad == Approx(truth.load_stiffness_nm_per_rad).epsilon(0.02));
  CHECK(r.touchpoint_m == Approx(x_true).margin(2e-6));
  CHECK(r.stiction_per_load.fitted);
  CHECK(r.stiction_per_load.value == Approx(mu_true).epsilon(0.05));
  CHECK(r.stiction_n.value == Approx(f0_true).epsilon(0.05));
  // The plant's friction does not drop with speed, and the samples are slow: no Coulomb level
  // apart from the stiction level, F_c is tied to F_s by the configured ratio.
  CHECK_FALSE(r.friction_split);
  CHECK_FALSE(r.coulomb_per_load.fitted);
  CHECK(r.coulomb_per_load.value ==
        Approx(r.stiction_per_load.value * ip.friction.coulomb_per_load /
               ip.friction.stiction_per_load));
  // The standard errors are small against these differences.
  CHECK(r.k_se < 0.01 * r.k_nm_per_rad);
  CHECK(r.stiction_per_load.se < 0.01);
}

TEST_CASE("spring and friction apart: voltage steps on a plant without friction read no friction",
          "[touchpoint][identify][friction]") {
  // Step responses decelerate into each new level: a back-EMF from a lagging speed would read
  // as a friction of the step's direction. The plant has none (efficiency 1 both ways).
  ActuatorParams truth;
  truth.load_stiffness_nm_per_rad = 0.058;
  const double x_true = 1.60e-3;
  SimActuator sim(truth, x_true);
  ActuatorIdentifyParams ip;
  ip.actuator = truth;
  ip.actuator.load_stiffness_nm_per_rad = 0.0;
  ip.period_s = kT;
  ip.friction.viscous_n_s_per_m = 0.0;
  ip.ball_velocity_min_mps = -1e-2;  // the whole step, where the speed changes fastest
  ip.engage_velocity_max_mps = 1e-2;
  ActuatorIdentifier id(ip);
  const double levels[] = {3.0, 5.0, 7.0, 9.0, 6.0, 4.0};
  for (int k = 0; k < 6 * 150 * 4; ++k) {
    const double u = levels[(k / 150) % 6];
    sim.advance(u, kT);
    id.step(ActuatorIdentifyInput{u, sim.cam_volts(), false, true});
  }
  const ActuatorIdentifyResult r = id.result();
  INFO("samples " << r.engage_samples << " engaging, " << r.back_samples << " back; K "
                  << r.k_nm_per_rad << " x_ct " << r.touchpoint_m << " mu "
                  << r.stiction_per_load.value << " F0 " << r.stiction_n.value);
  REQUIRE(r.ok);
  // The steps' inertia and current transients leave about 1 % in K and a few um in x_ct.
  CHECK(r.k_nm_per_rad == Approx(0.058).epsilon(0.02));
  CHECK(r.touchpoint_m == Approx(x_true).margin(10e-6));
  // No friction: both levels within a small band of zero (1 % of the load per newton; the
  // loads are 7000-23000 N, so 50 N is under 1 % of the smallest). The filtered speed's back-EMF
  // gave 0.011 and -352 N here.
  CHECK(std::fabs(r.stiction_per_load.value) < 0.01);
  CHECK(std::fabs(r.stiction_n.value) < 50.0);
}

TEST_CASE("the bench fit's median cam angle holds for a cam working above 2 rad",
          "[touchpoint][identify][cam]") {
  // The affine cam of the back-driven test shifted by 2.5 rad (b_cam = -k_cam 2.5): the same
  // mechanics, every sample above 2 rad. K, d, the touchpoint and the median must be those
  // of the unshifted cam, with the median 2.5 rad higher.
  auto bench = [](double shift_rad, ActuatorIdentifyResult& out) {
    ActuatorParams truth;
    truth.load_stiffness_nm_per_rad = 0.058;
    truth.cam_intercept_m = -truth.cam_slope_m_per_rad * shift_rad;
    SimActuator sim(truth, 1.60e-3);
    sim.th = truth.reduction_ratio * shift_rad;
    ActuatorIdentifyParams ip;
    ip.actuator = truth;
    ip.actuator.load_stiffness_nm_per_rad = 0.0;
    ip.period_s = kT;
    ActuatorIdentifier id(ip);
    double u = 8.0;
    for (int k = 0; k < 5000; ++k) {
      if (k >= 300 && k < 3300) u -= 4.0 / 3000.0;
      sim.advance(u, kT);
      id.step(ActuatorIdentifyInput{u, sim.cam_volts(), false, true});
    }
    out = id.result(100, 0.05, std::numeric_limits<double>::quiet_NaN(), true, false);
  };
  ActuatorIdentifyResult base, high;
  bench(0.0, base);
  bench(2.5, high);
  INFO("base cam " << base.theta2_min_rad << ".." << base.theta2_max_rad << ", high cam "
                   << high.theta2_min_rad << ".." << high.theta2_max_rad);
  REQUIRE(base.ok);
  REQUIRE(high.ok);
  CHECK(high.theta2_min_rad > 2.0);
  CHECK(high.median_theta2_rad == Approx(base.median_theta2_rad + 2.5).margin(2e-3));
  CHECK(high.median_theta2_rad >= high.theta2_min_rad - 1e-3);
  CHECK(high.median_theta2_rad <= high.theta2_max_rad + 1e-3);
  CHECK(high.k_nm_per_rad == Approx(base.k_nm_per_rad).epsilon(1e-3));
  CHECK(high.touchpoint_m == Approx(base.touchpoint_m).margin(1e-7));
}

TEST_CASE("MedianHistogram: the median of any range, to one bin, in fixed memory",
          "[touchpoint][identify]") {
  MedianHistogram<64> h(1e-3);
  CHECK(std::isnan(h.median()));
  // Within the first span: exact to the initial bin.
  for (int k = 0; k < 21; ++k) h.add(2.0 + 0.001 * k);
  CHECK(h.median() == Approx(2.010).margin(1e-3));
  CHECK(h.bin_width() == 1e-3);
  // Far above and far below: the bins widen, the median stays within one bin of the truth.
  MedianHistogram<64> w(1e-3);
  std::vector<double> xs;
  for (int k = 0; k < 1001; ++k) xs.push_back(-40.0 + 0.09 * ((k * 37) % 1001));
  for (double x : xs) w.add(x);
  std::sort(xs.begin(), xs.end());
  const double truth = xs[500];
  CHECK(w.count() == 1001);
  CHECK(std::abs(w.median() - truth) <= w.bin_width());
  CHECK(w.bin_width() <= 2.0 * (xs.back() - xs.front()) / 32.0);
  // Non-finite samples are ignored; reset empties it.
  w.add(std::nan(""));
  CHECK(w.count() == 1001);
  w.reset();
  CHECK(w.count() == 0);
  w.add(1e6);
  CHECK(w.median() == Approx(1e6).margin(1e-3));
}

TEST_CASE("trigger: every Table 2.1 condition gates estimation", "[touchpoint][trigger]") {
  TriggerParams p;
  p.min_dwell_s = 0.0;
  TouchpointTrigger t(p);
  TriggerInput in;
  in.vehicle_speed_mps = 10;
  in.vehicle_speed_valid = true;
  in.motor_voltage_v = -1.0;
  in.ball_velocity_mps = -1e-3;
  in.ball_m = 2e-3;
  in.actuator_valid = true;
  in.nominal_touchpoint_m = 1.5e-3;
  in.slip_rpm = 50;
  in.slip_valid = true;
  CHECK(t.step(in).active);
  auto fails = [&](auto mutate) {
    TriggerInput j = in;
    mutate(j);
    t.reset();
    return !t.step(j).active;
  };
  CHECK(fails([](TriggerInput& j) { j.vehicle_speed_mps = 1.0; }));
  CHECK(fails([](TriggerInput& j) { j.motor_voltage_v = 0.5; }));
  CHECK(fails([](TriggerInput& j) { j.ball_velocity_mps = 1e-4; }));
  CHECK(fails([](TriggerInput& j) { j.ball_velocity_mps = -1e-2; }));
  CHECK(fails([](TriggerInput& j) { j.ball_m = 1.4e-3; }));
  CHECK(fails([](TriggerInput& j) { j.motor_brake = true; }));
  CHECK(fails([](TriggerInput& j) { j.steering_angle_rad = 0.3; }));
  CHECK(fails([](TriggerInput& j) { j.vehicle_brake = true; }));
  CHECK(fails([](TriggerInput& j) { j.slip_rpm = 2.0; }));
  CHECK(fails([](TriggerInput& j) { j.slip_rpm = 400.0; }));
  CHECK(fails([](TriggerInput& j) { j.motor_voltage_v = std::nan(""); }));
  CHECK(fails([](TriggerInput& j) { j.vehicle_brake_known = false; }));
  // The dwell: conditions must hold min_dwell_s first.
  p.min_dwell_s = 0.05;
  TouchpointTrigger d(p);
  int first = -1;
  for (int k = 0; k < 10; ++k)
    if (d.step(in).active && first < 0) first = k;
  CHECK(first == 4);  // five samples held: 0.05 s
}

TEST_CASE("trigger: the release slip takes the release, not the hold or the open clutch",
          "[touchpoint][trigger]") {
  // A hand-made end of an engagement as the stage sees it (x_c0 1.5 mm, the scheme's estimate
  // 1.6 mm), every other row true: a hold with the cam still and +4 V against the spring; the
  // release, the ball moving back at 0.1 mm/s with 0.5 V; the ball between x_c0 and the
  // estimate (open by the estimate), still moving back; the ball short of x_c0.
  struct Tick {
    int phase;  // 0 hold, 1 release, 2 between x_c0 and the estimate, 3 short of x_c0
    double ball_m, vel_mps, u_v;
  };
  std::vector<Tick> ticks;
  for (int k = 0; k < 10; ++k) ticks.push_back({0, 2.0e-3, 0.0, 4.0});
  for (int k = 0; k < 10; ++k) ticks.push_back({1, 1.90e-3 - 2.0e-5 * k, -1.0e-4, 0.5});
  for (int k = 0; k < 10; ++k) ticks.push_back({2, 1.59e-3 - 1.0e-6 * k, -1.0e-4, 0.5});
  for (int k = 0; k < 5; ++k) ticks.push_back({3, 1.40e-3, -1.0e-4, 0.5});
  const auto active_per_phase = [&](TriggerMode mode, double estimate_m) {
    TriggerParams p;  // the example vehicle's band and signs (docs/touchpoint.md)
    p.mode = mode;
    p.motor_voltage_min_v = -12.0;
    p.motor_voltage_max_v = 12.0;
    p.ball_velocity_min_mps = -1.0e-3;
    p.ball_velocity_max_mps = 0.0;
    p.slip_min_rpm = -5.0;
    p.min_dwell_s = 0.0;
    TouchpointTrigger t(p);
    std::array<int, 4> n{};
    for (const Tick& k : ticks) {
      TriggerInput in;
      in.vehicle_speed_mps = 5.0;
      in.vehicle_speed_valid = true;
      in.motor_voltage_v = k.u_v;
      in.ball_velocity_mps = k.vel_mps;
      in.ball_m = k.ball_m;
      in.actuator_valid = true;
      in.nominal_touchpoint_m = 1.5e-3;
      in.touchpoint_estimate_m = estimate_m;
      in.slip_rpm = 0.0;
      in.slip_valid = true;
      if (t.step(in).active) ++n[static_cast<std::size_t>(k.phase)];
    }
    return n;
  };
  // The table as written admits the still cam and the ball short of the real touchpoint.
  CHECK(active_per_phase(TriggerMode::kTable, 1.6e-3) == std::array<int, 4>{10, 10, 10, 0});
  // The release slip takes the release only.
  CHECK(active_per_phase(TriggerMode::kReleaseSlip, 1.6e-3) == std::array<int, 4>{0, 10, 0, 0});
  // Without an estimate it tests against x_c0.
  CHECK(active_per_phase(TriggerMode::kReleaseSlip, std::nan("")) ==
        std::array<int, 4>{0, 10, 10, 0});
  // The speed threshold: a ball creeping back slower than it is a hold.
  TriggerParams p;
  p.mode = TriggerMode::kReleaseSlip;
  p.motor_voltage_max_v = 12.0;
  p.min_dwell_s = 0.0;
  p.slip_min_rpm = -5.0;
  TouchpointTrigger t(p);
  TriggerInput in;
  in.vehicle_speed_mps = 5.0;
  in.vehicle_speed_valid = true;
  in.ball_m = 2.0e-3;
  in.actuator_valid = true;
  in.nominal_touchpoint_m = 1.5e-3;
  in.touchpoint_estimate_m = 1.6e-3;
  in.slip_valid = true;
  in.ball_velocity_mps = -0.5 * p.min_release_speed_mps;
  CHECK_FALSE(t.step(in).active);
  in.ball_velocity_mps = -2.0 * p.min_release_speed_mps;
  CHECK(t.step(in).active);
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
      const AdaptiveInput in{u, sim.th, 0.0, sim.ball(), 0.0, false, true};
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

namespace {
// Control mode through the touchpoint stage (the daemon's path): the backstepping law closes
// the loop on the continuous simulated actuator (RK4, the spring carries no load below the
// touchpoint), with Table 2.1's other conditions held true.
struct ControlLoop {
  TouchpointParams p;
  std::unique_ptr<TouchpointStage> st;
  std::unique_ptr<SimActuator> sim;
  double u = 0.0;
  std::int64_t k = 0;
  explicit ControlLoop(double x_true) {
    p.scheme = TouchpointScheme::kBackstepping;
    p.control = true;
    p.friction.model = FrictionModel::kNone;
    p.trigger.min_vehicle_speed_mps = 0.0;
    p.trigger.motor_voltage_min_v = -100.0;
    p.trigger.motor_voltage_max_v = 100.0;
    p.trigger.ball_velocity_min_mps = -1.0;
    p.trigger.ball_velocity_max_mps = 1.0;
    p.trigger.slip_min_rpm = -10.0;
    p.trigger.slip_max_rpm = 10.0;
    st = std::make_unique<TouchpointStage>(p);
    sim = std::make_unique<SimActuator>(p.actuator, x_true);
    const ActuatorModel m(p.actuator);
    sim->th = m.motor_angle_rad(m.cam_angle_at_ball_rad(1.3e-3));
  }
  TouchpointStageOutput step(double request_m, bool request_valid = true, bool cam_valid = true) {
    TouchpointStageInput in;
    in.time_ns = ++k * 10'000'000;
    in.motor_voltage = Sample{u, true};
    in.cam_position = Sample{sim->cam_volts(), cam_valid};
    in.vehicle_speed_mps = 5.0;
    in.vehicle_speed_valid = true;
    in.slip_rpm = 0.0;
    in.slip_valid = true;
    in.position_request = Sample{request_m, request_valid};
    const TouchpointStageOutput o = st->step(in);
    // What the actuator's driver does with a refused command is its own business (its
    // watchdog); here it holds 0 V.
    u = std::isfinite(o.command_v) ? o.command_v : 0.0;
    sim->advance(u, kT);
    return o;
  }
};
}  // namespace

TEST_CASE("control mode: the stage's command tracks the position request and estimates x_ct",
          "[touchpoint][backstepping][control]") {
  const double x_true = 1.6e-3;
  ControlLoop loop(x_true);
  const double requests[] = {1.3e-3, 1.9e-3, 2.1e-3, 1.8e-3, 2.0e-3};
  double worst = 0.0;
  // The first tick has no previous one to difference: refused (actuator inputs not yet
  // contiguous), as after any gap.
  TouchpointStageOutput o = loop.step(requests[0]);
  CHECK((o.command_flags & command_flag::kActuatorStale) != 0);
  for (double r : requests) {
    for (int k = 0; k < 300; ++k) {
      o = loop.step(r);
      REQUIRE((o.command_flags & command_flag::kIssued) != 0);
      REQUIRE(std::fabs(o.command_v) <= loop.p.actuator.supply_voltage_v);
      if (k >= 150) worst = std::max(worst, std::fabs(loop.sim->ball() - r));
    }
    UNSCOPED_INFO("request " << r * 1e3 << " mm: ball " << loop.sim->ball() * 1e3);
  }
  INFO("worst tracking error after 1.5 s: " << worst * 1e6 << " um; x_ct " << o.x_ct_m * 1e3
                                            << " mm (true " << x_true * 1e3 << ")");
  CHECK(worst < 10e-6);
  REQUIRE(o.valid);
  CHECK(o.x_ct_m == Approx(x_true).epsilon(0.01));
}

TEST_CASE("control mode: saturation, and a clear refusal on stale inputs",
          "[touchpoint][backstepping][control]") {
  ControlLoop loop(1.6e-3);
  for (int k = 0; k < 100; ++k) loop.step(1.3e-3);
  // A large step saturates at the supply voltage and says so.
  bool saturated = false;
  for (int k = 0; k < 20; ++k) {
    const TouchpointStageOutput o = loop.step(2.4e-3);
    if (o.command_flags & command_flag::kSaturated) {
      saturated = true;
      CHECK(std::fabs(o.command_v) == Approx(loop.p.actuator.supply_voltage_v));
    }
  }
  CHECK(saturated);
  // A configured command limit below the supply: the same step saturates there.
  {
    ControlLoop limited(1.6e-3);
    limited.p.backstepping.command_limit_v = 6.0;
    limited.st = std::make_unique<TouchpointStage>(limited.p);
    for (int k = 0; k < 100; ++k) limited.step(1.3e-3);
    double peak = 0.0;
    for (int k = 0; k < 20; ++k) peak = std::max(peak, std::fabs(limited.step(2.4e-3).command_v));
    CHECK(peak == Approx(6.0));
  }
  // No fresh request: no command.
  TouchpointStageOutput o = loop.step(2.0e-3, false);
  CHECK(std::isnan(o.command_v));
  CHECK((o.command_flags & command_flag::kIssued) == 0);
  CHECK((o.command_flags & command_flag::kRequestStale) != 0);
  // Stale cam position: no command either.
  o = loop.step(2.0e-3, true, false);
  CHECK(std::isnan(o.command_v));
  CHECK((o.command_flags & command_flag::kActuatorStale) != 0);
  // The first tick back has no motor-angle difference yet (the gap restarts it): refused too;
  // then commands resume.
  for (int k = 0; k < 3; ++k) o = loop.step(2.0e-3);
  CHECK((o.command_flags & command_flag::kIssued) != 0);
  CHECK(std::isfinite(o.command_v));
  // Control mode leaves the estimation alone: two stages fed the same signals, one computing
  // commands (with refusals in between), report the same x_ct and SD on every tick.
  {
    TouchpointParams on_p = loop.p, off_p = loop.p;
    off_p.control = false;
    TouchpointStage on(on_p), est_only(off_p);
    SimActuator plant(loop.p.actuator, 1.6e-3);
    const ActuatorModel m(loop.p.actuator);
    plant.th = m.motor_angle_rad(m.cam_angle_at_ball_rad(1.9e-3));
    int differ = 0, valid = 0;
    for (int k = 0; k < 1500; ++k) {
      const double u = 4.0 + drive_voltage(k);
      TouchpointStageInput in;
      in.time_ns = (k + 1) * 10'000'000LL;
      in.motor_voltage = Sample{u, true};
      in.cam_position = Sample{plant.cam_volts(), true};
      in.vehicle_speed_mps = 5.0;
      in.vehicle_speed_valid = true;
      in.slip_rpm = 0.0;
      in.slip_valid = true;
      in.position_request = Sample{1.9e-3, k % 50 != 0};  // a refusal now and then
      const TouchpointStageOutput a = on.step(in), b = est_only.step(in);
      differ += !(a.x_ct_m == b.x_ct_m || (std::isnan(a.x_ct_m) && std::isnan(b.x_ct_m))) ||
                !(a.sd_m == b.sd_m || (std::isnan(a.sd_m) && std::isnan(b.sd_m)));
      valid += a.valid;
      plant.advance(u, kT);
    }
    CHECK(valid > 100);
    CHECK(differ == 0);
  }
  // Estimation-only: no command at all.
  TouchpointParams off = loop.p;
  off.control = false;
  TouchpointStage st(off);
  TouchpointStageInput in;
  in.time_ns = 10'000'000;
  in.motor_voltage = Sample{1.0, true};
  in.cam_position = Sample{loop.sim->cam_volts(), true};
  in.position_request = Sample{2.0e-3, true};
  const TouchpointStageOutput e = st.step(in);
  CHECK(std::isnan(e.command_v));
  CHECK(e.command_flags == 0);
}

TEST_CASE("backstepping learned state: restored exactly, bad states refused",
          "[touchpoint][backstepping][state]") {
  BacksteppingParams p;
  p.friction.model = FrictionModel::kNone;
  DeadbeatBackstepping bs(p);
  const BacksteppingOutput o = run_estimation_only(bs, 1.65e-3, 800);
  REQUIRE(o.samples > 100);
  const DeadbeatBackstepping::LearnedState s = bs.learned_state();
  DeadbeatBackstepping restored(p);
  REQUIRE(restored.set_learned_state(s));
  const DeadbeatBackstepping::LearnedState r = restored.learned_state();
  CHECK(r.theta_nm == s.theta_nm);
  CHECK(r.p_cov == s.p_cov);
  CHECK(r.coef_sum == s.coef_sum);
  CHECK(r.resid_cov == s.resid_cov);
  CHECK(r.samples == s.samples);
  CHECK(r.valid == s.valid);
  // Both report the same estimate and SD at the next (non-adapting) step.
  const BacksteppingInput idle{0.0, 0.0, 1.0, false, false};
  const BacksteppingOutput a = bs.step(idle), b = restored.step(idle);
  CHECK(a.x_ct_m == b.x_ct_m);
  CHECK(a.sd_m == b.sd_m);
  CHECK(a.valid == b.valid);
  // Refused, nothing changed.
  for (int bad = 0; bad < 4; ++bad) {
    DeadbeatBackstepping::LearnedState x = s;
    if (bad == 0) x.theta_nm = std::numeric_limits<double>::quiet_NaN();
    if (bad == 1) x.p_cov = -1.0;
    if (bad == 2) x.prior_gain = 2.0;
    if (bad == 3) x.resid_cov[0] = -1e-9;
    DeadbeatBackstepping fresh(p);
    const DeadbeatBackstepping::LearnedState before = fresh.learned_state();
    CHECK_FALSE(fresh.set_learned_state(x));
    CHECK(fresh.learned_state().theta_nm == before.theta_nm);
    CHECK(fresh.learned_state().samples == before.samples);
  }
}
