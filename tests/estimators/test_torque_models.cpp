// The Chapter 4 model equations on hand-computed cases: radius compensation (4.18)-(4.19),
// slip compensation (4.22)-(4.23), speed (4.11)/(4.24), torque (4.2)/(4.25)-(4.26), the clutch
// state (4.20)-(4.21), the acceleration phase, and the EKF-UI model (A.1)-(A.8).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "tcestd/estimators/torque/clutch_state.hpp"
#include "tcestd/estimators/torque/compensation.hpp"
#include "tcestd/estimators/torque/ctm.hpp"
#include "tcestd/estimators/torque/ekf_ui.hpp"
#include "tcestd/estimators/torque/vehicle_speed.hpp"

using namespace tcestd::est;

TEST_CASE("radius compensation (4.18)-(4.19) only while accelerating", "[torque][ctm2]") {
  RadiusCompensationParams p;  // the text's (4.27): n_f1 = 3e-4, rear 0
  RadiusCompensation rc(p);
  auto o = rc.step(0.400, 0.401, 2.0, true);
  REQUIRE(o.valid);
  REQUIRE(o.r_efc_m == Approx(0.400 - 3e-4 * 4.0));  // 0.3988
  REQUIRE(o.r_erc_m == Approx(0.401));
  o = rc.step(0.400, 0.401, 2.0, false);  // coasting down: (4.18) second branch
  REQUIRE(o.r_efc_m == Approx(0.400));
  // Free in sign (docs/torque.md, "(4.19) coefficients"):
  // dr_f = 3e-4*4 - 2e-4*2 + 1e-4 = 9e-4; rear (4.31) with -2e-4.
  p.n_f2_s2 = -2e-4;
  p.n_f3_m = 1e-4;
  p.n_r1_s4_per_m = -2e-4;
  RadiusCompensation rc2(p);
  o = rc2.step(0.400, 0.401, 2.0, true);
  REQUIRE(o.r_efc_m == Approx(0.3991));
  REQUIRE(o.r_erc_m == Approx(0.401 + 8e-4));
}

TEST_CASE("slip compensation (4.22) divides the shaft slip by i_fd and ramps", "[torque][ctm3]") {
  SlipCompensationParams p;
  p.blend_time_s = 0.0;  // a plain switch, as the text
  SlipCompensation sc(p);
  const double slip = 10.0 * 2.0 * std::numbers::pi / 60.0;  // 10 rpm in rad/s
  auto o = sc.step({0, slip, 0.4, ClutchState::kSlip});
  // 0.5 * 0.4 m * 1.0472 rad/s / 3.09 = 0.067780 m/s
  REQUIRE(o.delta_v_f_mps == Approx(0.5 * 0.4 * slip / 3.09));
  REQUIRE(o.delta_v_f_mps == Approx(0.06778).epsilon(1e-4));
  o = sc.step({10'000'000, slip, 0.4, ClutchState::kOvertaken});
  REQUIRE(o.delta_v_f_mps == 0.0);

  p.blend_time_s = 0.1;
  SlipCompensation ramp(p);
  ramp.step({0, slip, 0.4, ClutchState::kOvertaken});
  o = ramp.step({10'000'000, slip, 0.4, ClutchState::kSlip});
  REQUIRE(o.weight == Approx(0.1));
  for (int k = 2; k <= 10; ++k) o = ramp.step({k * 10'000'000LL, slip, 0.4, ClutchState::kSlip});
  REQUIRE(o.weight == Approx(1.0));
  REQUIRE(o.delta_v_f_mps == Approx(0.5 * 0.4 * slip / 3.09));
}

TEST_CASE("vehicle speed (4.11) and its slip form (4.24)", "[torque]") {
  VehicleSpeedParams p;
  p.vehicle.drag_product_kg_per_m = 0.0;
  p.vehicle.rolling_a = 0.0;
  p.vehicle.rolling_b_s2_per_m2 = 0.0;
  VehicleSpeed vs(p);
  // F = 0: v = (C_f + C_r) v_f v_r / (C_f v_r + C_r v_f) = 2*10*10.2/20.2 = 10.09901 m/s.
  auto o = vs.step({10.0, 10.2, 0.0, true});
  REQUIRE(o.valid);
  REQUIRE(o.v_mps == Approx(2.0 * 10.0 * 10.2 / 20.2));
  // (4.24) is the same formula with v_fc = r_efc w_f + Delta v_f in place of r_ef w_f.
  o = vs.step({10.0 + 0.05, 10.2, 0.0, true});
  REQUIRE(o.v_mps == Approx(2.0 * 10.05 * 10.2 / 20.25));
  // With a force: F = m a = 2949 N, v = (5e5 - 2949) * 10 * 10.2 / (2.5e5 * 20.2) = 10.04045.
  o = vs.step({10.0, 10.2, 1.0, true});
  REQUIRE(o.v_mps == Approx((5e5 - 2949.0) * 102.0 / (2.5e5 * 20.2)));
}

TEST_CASE("torque (4.2), (4.25)-(4.26) on a hand-computed case", "[torque]") {
  CtmTorque t(CtmParams{});
  // w_f = 25 rad/s, r = 0.4 m, Delta v_f = 0.05: v_fc = 10.05; v = 9.95:
  // lambda = 0.1 / 10.05, F = 2.5e5 * lambda = 2487.56 N, T = F r / i_fd = 322.01 N m
  // (the first step has no derivative yet).
  const auto o = t.step({0, 25.0, 0.4, 9.95, 0.05, true, ClutchState::kSlip});
  REQUIRE(o.valid);
  REQUIRE(o.slip_ratio_front == Approx(0.1 / 10.05));
  REQUIRE(o.t_f_nm == Approx(2.5e5 * (0.1 / 10.05) * 0.4 / 3.09));
  REQUIRE(o.t_f_nm == Approx(322.01).epsilon(1e-4));
  // The open clutch transmits nothing (Fig. 4.3 step 1).
  REQUIRE(t.step({10'000'000, 25.0, 0.4, 9.95, 0.0, true, ClutchState::kOpen}).t_f_nm == 0.0);
}

TEST_CASE("CTM torque with the differential's efficiency and the rolling moment", "[torque]") {
  // A free-rolling front axle carries a braking slip force equal to its rolling resistance:
  // with (4.7) at the wheels the two cancel and T_f is 0, where the text's (4.2) reads the
  // slip force alone as a (negative) shaft torque.
  CtmParams p;
  p.vehicle.front_rolling_a_n = 150.0;
  p.vehicle.front_rolling_b_n_s2_per_m2 = 0.02;
  const double v = 10.0, f_roll = 150.0 + 0.02 * v * v;  // 152 N
  // F_f = C_f lambda = -f_roll: lambda = -f_roll / C_f, v_fc = v / (1 - lambda)
  const double lambda = -f_roll / p.vehicle.stiffness_front_n;
  const double w_f = v / (1.0 - lambda) / 0.4;
  CtmTorque rolling(p);
  REQUIRE(rolling.step({0, w_f, 0.4, v, 0.0, true, ClutchState::kOvertaken}).t_f_nm ==
          Approx(0.0).margin(1e-9));
  CtmTorque text(CtmParams{});
  REQUIRE(text.step({0, w_f, 0.4, v, 0.0, true, ClutchState::kOvertaken}).t_f_nm ==
          Approx(-f_roll * 0.4 / 3.09).epsilon(1e-6));
  // eta_fd: the shaft gives i_fd T_f, the wheels get eta_fd i_fd T_f, so the same wheel
  // torque needs 1/eta_fd more shaft torque.
  CtmParams e;
  e.vehicle.front_diff_efficiency = 0.95;
  CtmTorque lossy(e), lossless(CtmParams{});
  const auto a = lossy.step({0, 25.0, 0.4, 9.95, 0.05, true, ClutchState::kSlip});
  const auto b = lossless.step({0, 25.0, 0.4, 9.95, 0.05, true, ClutchState::kSlip});
  REQUIRE(a.t_f_nm == Approx(b.t_f_nm / 0.95));
}

TEST_CASE("EKF-UI model with the differentials' efficiencies and the rolling moments",
          "[torque][ekf]") {
  using namespace ekf_ui;
  ModelParams m;
  m.vehicle.drag_product_kg_per_m = 0.0;
  m.vehicle.rolling_a = m.vehicle.rolling_b_s2_per_m2 =
      0.0;  // (4.7) at the wheels: none on the body
  m.vehicle.front_diff_efficiency = 0.96;
  m.vehicle.rear_diff_efficiency = 0.94;
  m.vehicle.front_rolling_a_n = 160.0;
  m.vehicle.rear_rolling_a_n = 180.0;
  m.vehicle.front_rolling_b_n_s2_per_m2 = 0.01;
  m.vehicle.rear_rolling_b_n_s2_per_m2 = 0.012;
  const Vec3 x(25.0, 25.5, 9.9);
  const KnownInputs k{700.0, 0.0, 0.4, 0.4};
  const double v2 = 9.9 * 9.9;
  const double ff = 2.5e5 * (1.0 - 9.9 / 10.0), fr = 2.5e5 * (1.0 - 9.9 / 10.2);
  const double wf_dot = (300.0 * 3.09 * 0.96 - ff * 0.4 - (160.0 + 0.01 * v2) * 0.4) / 1.6;
  const double wr_dot = (400.0 * 3.09 * 0.94 - fr * 0.4 - (180.0 + 0.012 * v2) * 0.4) / 1.6;
  const double v_dot = (ff + fr) / 2949.0;
  const double dt = 1e-7;
  const Discrete d = discretise(m, x, 300.0, k, dt, 0.5);
  REQUIRE((d.f[kWf] - x[kWf]) / dt == Approx(wf_dot).epsilon(1e-3));
  REQUIRE((d.f[kWr] - x[kWr]) / dt == Approx(wr_dot).epsilon(1e-3));
  REQUIRE((d.f[kVc] - x[kVc]) / dt == Approx(v_dot).epsilon(1e-3));
  REQUIRE(d.g[kWf] / dt == Approx(0.96 * 3.09 / 1.6).epsilon(1e-3));
  REQUIRE(d.g[kWr] / dt == Approx(-0.94 * 3.09 / 1.6).epsilon(1e-3));
  // The Jacobian still matches finite differences (the moments depend on v).
  auto rate = [&](const Vec3& xx) {
    return ((discretise(m, xx, 300.0, k, dt, 0.5).f - xx) / dt).eval();
  };
  const Mat3 jac = (d.a - Mat3::Identity()) / dt;
  Vec3 h = Vec3::Zero();
  h[kVc] = 1e-4;
  const Vec3 col = (rate(x + h) - rate(x - h)) / 2e-4;
  for (int i = 0; i < kNx; ++i) REQUIRE(jac(i, kVc) == Approx(col[i]).margin(1e-3).epsilon(1e-3));
}

TEST_CASE("the derivative of w_f enters through J_f", "[torque]") {
  CtmParams p;
  p.accel_filter_tau_s = 0.0;  // raw difference
  CtmTorque t(p);
  t.step({0, 25.0, 0.4, 9.9, 0.0, true, ClutchState::kOvertaken});
  const auto o = t.step({10'000'000, 25.1, 0.4, 9.9, 0.0, true, ClutchState::kOvertaken});
  // w_f-dot = 0.1 / 0.01 = 10 rad/s^2; T = (1.6*10 + 2.5e5*(1 - 9.9/10.04)*0.4) / 3.09
  REQUIRE(o.w_f_dot_radps2 == Approx(10.0));
  REQUIRE(o.t_f_nm == Approx((16.0 + 2.5e5 * (1.0 - 9.9 / 10.04) * 0.4) / 3.09));
}

TEST_CASE("clutch state (4.20)-(4.21) with hysteresis and the touchpoint", "[torque]") {
  ClutchStateDetector d(ClutchStateParams{});
  const double w = 30.0;
  const double per_rpm = 2.0 * std::numbers::pi / 60.0 / 3.09;  // w_r change for 1 shaft rpm
  REQUIRE(d.step({w, w + 5.5 * per_rpm, 3.0, true}).state == ClutchState::kOvertaken);  // < 6
  auto o = d.step({w, w + 6.5 * per_rpm, 3.0, true});
  REQUIRE(o.slip_rpm == Approx(6.5));
  REQUIRE(o.state == ClutchState::kSlip);
  REQUIRE(d.step({w, w + 4.5 * per_rpm, 3.0, true}).state == ClutchState::kSlip);  // > 4: holds
  REQUIRE(d.step({w, w + 3.5 * per_rpm, 3.0, true}).state == ClutchState::kOvertaken);
  REQUIRE(d.step({w, w + 20 * per_rpm, 2.0, true}).state == ClutchState::kOpen);  // below 2.30 V
}

TEST_CASE("clutch state: the open threshold follows the estimated touchpoint less the margin",
          "[torque]") {
  const double w = 30.0;
  const double per_rpm = 2.0 * std::numbers::pi / 60.0 / 3.09;
  ClutchStateParams p;  // open_below_cam_v 2.30 V, margin 0.02 V
  ClutchStateDetector d(p);
  // A worn clutch: the estimated touchpoint reads 2.45 V. At 2.40 V the ball is short of it
  // by more than the margin: open, where the fixed 2.30 V says engaged.
  ClutchStateOutput o = d.step({w, w + 20 * per_rpm, 2.40, true, 2.45});
  CHECK(o.state == ClutchState::kOpen);
  CHECK(o.follows_touchpoint);
  CHECK(o.open_below_cam_v == Approx(2.45 - p.open_margin_v));
  // Within the margin below the touchpoint: not open.
  CHECK(d.step({w, w + 20 * per_rpm, 2.44, true, 2.45}).state == ClutchState::kSlip);
  // A touchpoint that moved down (a warm pack): 2.25 V is engaged beyond it, where the fixed
  // threshold says open.
  CHECK(d.step({w, w + 20 * per_rpm, 2.25, true, 2.20}).state == ClutchState::kSlip);
  // No estimate (NaN): the fixed threshold.
  o = d.step({w, w + 20 * per_rpm, 2.25, true});
  CHECK(o.state == ClutchState::kOpen);
  CHECK_FALSE(o.follows_touchpoint);
  CHECK(o.open_below_cam_v == p.open_below_cam_v);
  // Following off: the fixed threshold whatever the estimate says.
  p.open_follows_touchpoint = false;
  ClutchStateDetector fixed(p);
  CHECK(fixed.step({w, w + 20 * per_rpm, 2.40, true, 2.45}).state == ClutchState::kSlip);
  CHECK(fixed.step({w, w + 20 * per_rpm, 2.25, true, 2.20}).state == ClutchState::kOpen);
}

TEST_CASE("acceleration phase: hysteresis on the filtered a_x, brake ends it", "[torque]") {
  AccelPhaseParams p;
  p.filter_tau_s = 0.0;
  AccelerationPhase a(p);
  std::int64_t t = 0;
  auto step = [&](double ax, bool brake = false) {
    t += 10'000'000;
    return a.step({t, ax, true, brake}).accelerating;
  };
  REQUIRE_FALSE(step(0.1));
  REQUIRE(step(0.3));
  REQUIRE(step(0.1));  // between off and on: holds
  REQUIRE_FALSE(step(0.3, true));
  REQUIRE(step(0.3));
  REQUIRE_FALSE(step(0.0));
}

TEST_CASE("EKF-UI model: (A.1) corrected and the slip variant on a hand case", "[torque][ekf]") {
  using namespace ekf_ui;
  ModelParams m;
  m.vehicle.drag_product_kg_per_m = 0.0;
  m.vehicle.rolling_a = 0.0;
  m.vehicle.rolling_b_s2_per_m2 = 0.0;
  const Vec3 x(25.0, 25.5, 9.9);
  KnownInputs k{700.0, 0.0, 0.4, 0.4};
  // Continuous rates, by hand: F_fc = 2.5e5 (1 - 9.9/10) = 2500 N, F_r = 2.5e5 (1 - 9.9/10.2)
  // = 7352.94 N; w_f' = (300*3.09 - 2500*0.4)/1.6 = -45.625; w_r' = (400*3.09 - 7352.94*0.4)/1.6
  // = -1065.74; v' = (2500 + 7352.94)/2949 = 3.34111.
  const double wf_dot = (300.0 * 3.09 - 2500.0 * 0.4) / 1.6;
  const double fr = 2.5e5 * (1.0 - 9.9 / 10.2);
  const double wr_dot = (400.0 * 3.09 - fr * 0.4) / 1.6;
  const double v_dot = (2500.0 + fr) / 2949.0;
  // As dt -> 0 the step is forward Euler (A.3): (f - x) / dt -> the rates.
  const double dt = 1e-7;
  Discrete d = discretise(m, x, 300.0, k, dt, 0.5);
  REQUIRE((d.f[kWf] - x[kWf]) / dt == Approx(wf_dot).epsilon(1e-3));
  REQUIRE((d.f[kWr] - x[kWr]) / dt == Approx(wr_dot).epsilon(1e-3));
  REQUIRE((d.f[kVc] - x[kVc]) / dt == Approx(v_dot).epsilon(1e-3));
  // and B -> T_s [i_fd/J_f, -i_rd/J_r, 0] (A.8).
  REQUIRE(d.g[kWf] / dt == Approx(3.09 / 1.6).epsilon(1e-3));
  REQUIRE(d.g[kWr] / dt == Approx(-3.09 / 1.6).epsilon(1e-3));
  // Slip variant: u_3 = 10 rad/s of shaft slip, k = 1/2: v_fc = 0.4 (25 + 0.5*10/3.09).
  k.slip_radps = 10.0;
  d = discretise(m, x, 300.0, k, dt, 0.5);
  const double vfc = 0.4 * (25.0 + 0.5 * 10.0 / 3.09);
  const double ffc = 2.5e5 * (1.0 - 9.9 / vfc);
  REQUIRE((d.f[kWf] - x[kWf]) / dt == Approx((300.0 * 3.09 - ffc * 0.4) / 1.6).epsilon(1e-3));
  REQUIRE((d.f[kVc] - x[kVc]) / dt == Approx((ffc + fr) / 2949.0).epsilon(1e-3));
}

TEST_CASE("EKF-UI Jacobian (A.4)-(A.7) matches finite differences", "[torque][ekf]") {
  using namespace ekf_ui;
  ModelParams m;
  const KnownInputs k{900.0, 3.0, 0.401, 0.399};
  const Vec3 x(24.0, 24.6, 9.5);
  // The continuous Jacobian: (A - I) / dt as dt -> 0, against central differences of the rates.
  const double dt = 1e-8;
  auto rate = [&](const Vec3& xx) {
    return ((discretise(m, xx, 350.0, k, dt, 0.5).f - xx) / dt).eval();
  };
  const Discrete d = discretise(m, x, 350.0, k, dt, 0.5);
  const Mat3 jac = (d.a - Mat3::Identity()) / dt;
  for (int j = 0; j < kNx; ++j) {
    Vec3 h = Vec3::Zero();
    h[j] = 1e-4;
    const Vec3 col = (rate(x + h) - rate(x - h)) / (2.0 * h[j]);
    for (int i = 0; i < kNx; ++i) {
      INFO("J(" << i << "," << j << ") = " << jac(i, j) << " vs " << col[i]);
      REQUIRE(jac(i, j) == Approx(col[i]).margin(1e-3).epsilon(1e-3));
    }
  }
  // At the filter's T_s the step is affine in u_1 with slope B exactly.
  const Discrete d1 = discretise(m, x, 350.0, k, 0.01, 0.5);
  const Vec3 f2 = discretise(m, x, 450.0, k, 0.01, 0.5).f;
  for (int i = 0; i < kNx; ++i) REQUIRE((f2[i] - d1.f[i]) / 100.0 == Approx(d1.g[i]).margin(1e-12));
  // and the implicit step stays bounded where forward Euler's factor 1 + T_s J_22 is about -20.
  REQUIRE(1.0 + 0.01 * (-2.5e5 * 9.5 / (1.6 * 24.6 * 24.6)) < -10.0);
  REQUIRE(std::fabs(d1.a(kWr, kWr)) < 1.0);
}
