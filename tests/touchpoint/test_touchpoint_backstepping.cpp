// The deadbeat backstepping scheme of Ch. 3: closed loops, estimation only, control mode
// through the touchpoint stage, its learned state.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "sim_actuator.hpp"
#include "tcestd/estimators/touchpoint/backstepping.hpp"
#include "tcestd/estimators/touchpoint/touchpoint_stage.hpp"
#include "touchpoint_cases.hpp"

using namespace tcestd::est;
using namespace tcestd::test;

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
  p.friction.model = BallRampFrictionModel::kNone;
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
    BacksteppingControlInput in{tick_ns(k), x1, x2, x3, ref(k + 3), true, true, true};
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
  BacksteppingControlInput stale{tick_ns(300), x1, x2, x3, 40.0, true, true, false};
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
    o = bs.step(BacksteppingInput{tick_ns(k), u, bs.model().motor_angle_rad(th2), 1.0, true, true});
    sim.advance(u, kT);
  }
  return o;
}
}  // namespace

TEST_CASE("backstepping estimation-only recovers d from cam position and voltage",
          "[touchpoint][backstepping]") {
  BacksteppingParams p;
  p.friction.model = BallRampFrictionModel::kNone;
  DeadbeatBackstepping bs(p);
  const double x_true = 1.65e-3;
  const BacksteppingOutput o = run_estimation_only(bs, x_true, 1500);
  INFO("x_ct " << o.x_ct_m << " sd " << o.sd_m);
  // Euler (3.5) on a plant whose electrical pole is faster than T: close, not exact.
  CHECK(std::fabs(o.x_ct_m - x_true) < 0.01 * x_true);
  // A refused input (not finite, or not valid) is the kRejectedInput bit of its health.
  CHECK((o.health & backstepping_health::kRejectedInput) == 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const BacksteppingOutput bad =
      bs.step(BacksteppingInput{tick_ns(1500), nan, 0.0, 1.0, true, true});
  CHECK((bad.health & backstepping_health::kRejectedInput) != 0);
  CHECK_FALSE(bad.adapted);
  CHECK(bad.x_ct_m == o.x_ct_m);
  const BacksteppingOutput stale =
      bs.step(BacksteppingInput{tick_ns(1501), 0.0, 0.0, 1.0, true, false});
  CHECK((stale.health & backstepping_health::kRejectedInput) != 0);
  const BacksteppingOutput idle =
      bs.step(BacksteppingInput{tick_ns(1502), 0.0, 0.0, 1.0, false, true});
  CHECK((idle.health & backstepping_health::kRejectedInput) == 0);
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
  p.friction.model = BallRampFrictionModel::kNone;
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
      o = bs.step(BacksteppingInput{tick_ns(k), u + mix.volt_v * nd(rng), x1m, 1.0, k > 30, true});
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
    p.friction.model = BallRampFrictionModel::kNone;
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
  CHECK((o.command_health & command_health::kActuatorStale) != 0);
  for (double r : requests) {
    for (int k = 0; k < 300; ++k) {
      o = loop.step(r);
      REQUIRE((o.command_health & command_health::kIssued) != 0);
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
    if (o.command_health & command_health::kSaturated) {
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
  CHECK((o.command_health & command_health::kIssued) == 0);
  CHECK((o.command_health & command_health::kRequestStale) != 0);
  // Stale cam position: no command either.
  o = loop.step(2.0e-3, true, false);
  CHECK(std::isnan(o.command_v));
  CHECK((o.command_health & command_health::kActuatorStale) != 0);
  // The first tick back has no motor-angle difference yet (the gap restarts it): refused too;
  // then commands resume.
  for (int k = 0; k < 3; ++k) o = loop.step(2.0e-3);
  CHECK((o.command_health & command_health::kIssued) != 0);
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
  CHECK(e.command_health == 0);
}

TEST_CASE("backstepping learned state: restored exactly, bad states refused",
          "[touchpoint][backstepping][state]") {
  BacksteppingParams p;
  p.friction.model = BallRampFrictionModel::kNone;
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
  const BacksteppingInput idle{0, 0.0, 0.0, 1.0, false, false};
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

TEST_CASE("the cam g of (3.3) is the actuator's: its cubic, else the affine (2.6)",
          "[touchpoint][backstepping]") {
  ActuatorParams a;
  a.cam_slope_m_per_rad = 0.012;
  a.cam_intercept_m = 1e-4;
  CHECK(cam_polynomial(a) == std::array<double, 4>{1e-4, 0.012, 0.0, 0.0});
  a.cam_poly_m = {0.0, 0.016, -0.006917, 0.002315};
  CHECK(cam_polynomial(a) == a.cam_poly_m);
  a.cam_poly_m[3] = std::numeric_limits<double>::quiet_NaN();  // not all four: the affine cam
  CHECK(cam_polynomial(a) == std::array<double, 4>{1e-4, 0.012, 0.0, 0.0});
  // The actuator model, and with it the backstepping scheme's h(x_1) (3.2), strokes along it.
  const ActuatorModel m(cubic_cam(0.7));
  CHECK(m.cam_stroke_m(0.5) == Approx(0.016 * 0.5 - 0.006917 * 0.25 + 0.002315 * 0.125));
}
