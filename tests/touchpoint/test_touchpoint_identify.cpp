// K, d and the friction levels identified from the actuator's signals (the bench fit), and
// the median the fit takes its operating angle from.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sim_actuator.hpp"
#include "tcestd/estimators/median_histogram.hpp"
#include "tcestd/estimators/touchpoint/ball_ramp_friction.hpp"
#include "tcestd/estimators/touchpoint/identify.hpp"
#include "touchpoint_cases.hpp"

using namespace tcestd::est;
using namespace tcestd::test;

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
