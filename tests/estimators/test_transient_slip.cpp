// The transient slip (R.1)-(R.2) of docs/equations.md and its use in the torque equation of
// CTM-1/2/3: each step against a hand computation and against a fine integration of (R.1).
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "tcestd/estimators/torque/ctm.hpp"
#include "tcestd/estimators/torque/transient_slip.hpp"
#include "tcestd/estimators/torque/vehicle_speed.hpp"

using namespace tcestd::est;

namespace {
constexpr std::int64_t kTickNs = 10'000'000;  // 10 ms
}

TEST_CASE("transient slip with sigma 0 is the steady slip (4.3)", "[torque][transient]") {
  TransientSlip s(TransientSlipParams{0.0});
  REQUIRE(s.step(0, 0.02, 10.0) == 0.02);
  REQUIRE(s.step(kTickNs, -0.01, 10.0) == -0.01);
  REQUIRE(s.step(2 * kTickNs, 0.3, 0.0) == 0.3);
}

TEST_CASE("transient slip (R.2) against a hand computation", "[torque][transient]") {
  TransientSlip s(TransientSlipParams{0.4});
  // The first step starts relaxed.
  REQUIRE(s.step(0, 0.0, 8.0) == 0.0);
  // A slip step to 0.05 at 8 m/s: tau = 0.4 / 8 = 50 ms, one 10 ms step gives
  // 0.05 (1 - exp(-0.2)) = 0.0090635.
  REQUIRE(s.step(kTickNs, 0.05, 8.0) == Approx(0.05 * (1.0 - std::exp(-0.2))));
  // The next 10 ms: 0.05 - (0.05 - k) exp(-0.2) = 0.05 (1 - exp(-0.4)).
  REQUIRE(s.step(2 * kTickNs, 0.05, 8.0) == Approx(0.05 * (1.0 - std::exp(-0.4))));
  // At 4 m/s the lag doubles: tau = 100 ms.
  const double k2 = 0.05 * (1.0 - std::exp(-0.4));
  REQUIRE(s.step(3 * kTickNs, 0.0, 4.0) == Approx(k2 * std::exp(-0.1)));
  REQUIRE(s.value() == Approx(k2 * std::exp(-0.1)));
}

TEST_CASE("transient slip follows a fine integration of (R.1)", "[torque][transient]") {
  // sigma dk/dt + |V| k = |V| k_ss with V and k_ss changing per 10 ms tick, integrated with
  // 10000 Euler sub-steps per tick, against the exact-hold step (R.2).
  const double sigma = 0.35;
  TransientSlip s(TransientSlipParams{sigma});
  double k_fine = 0.0;
  s.step(0, 0.0, 2.0);
  double worst = 0.0;
  for (int i = 1; i <= 200; ++i) {
    const double v = 1.0 + 0.05 * i;                       // accelerating from 1 to 11 m/s
    const double k_ss = 0.04 * std::sin(0.07 * i) + 0.01;  // a slip that moves
    const double got = s.step(i * kTickNs, k_ss, v);
    const int n = 10'000;
    const double h = 0.01 / n;
    for (int j = 0; j < n; ++j) k_fine += h * v * (k_ss - k_fine) / sigma;
    worst = std::max(worst, std::fabs(got - k_fine));
  }
  REQUIRE(worst < 1e-6);
}

TEST_CASE("transient slip: slow speeds are held at the floor, gaps restart",
          "[torque][transient]") {
  TransientSlipParams p{0.3};
  p.min_speed_mps = 0.5;
  TransientSlip s(p);
  s.step(0, 0.0, 0.0);
  // At standstill the time constant is sigma / 0.5 = 0.6 s.
  REQUIRE(s.step(kTickNs, 0.1, 0.0) == Approx(0.1 * (1.0 - std::exp(-0.01 * 0.5 / 0.3))));
  // A gap longer than max_dt_s (0.1 s) restarts at the steady slip.
  REQUIRE(s.step(kTickNs + 200'000'000, 0.07, 5.0) == 0.07);
  // So does time going backwards.
  REQUIRE(s.step(kTickNs, 0.02, 5.0) == 0.02);
  // And a reset.
  s.reset();
  REQUIRE(s.step(2 * kTickNs, -0.03, 5.0) == -0.03);
}

TEST_CASE("CTM torque with a relaxation length lags a slip step by sigma / v",
          "[torque][transient]") {
  CtmParams p;
  p.vehicle.relaxation_length_front_m = 0.5;
  p.accel_filter_tau_s = 0.04;
  CtmTorque t(p);
  // w_f = 25 rad/s, r = 0.4 m: v_fc = 10; v = 10 (no slip) first, then v = 9.9 (lambda 0.01).
  auto o = t.step({0, 25.0, 0.4, 10.0, 0.0, true, ClutchState::kOvertaken});
  REQUIRE(o.valid);
  REQUIRE(o.slip_ratio_front == Approx(0.0).margin(1e-15));
  o = t.step({kTickNs, 25.0, 0.4, 9.9, 0.0, true, ClutchState::kOvertaken});
  // tau = 0.5 / 9.9 s: lambda = 0.01 (1 - exp(-0.01 * 9.9 / 0.5)); w_f constant: no J_f term.
  const double lambda = 0.01 * (1.0 - std::exp(-0.01 * 9.9 / 0.5));
  REQUIRE(o.slip_ratio_front == Approx(lambda));
  REQUIRE(o.t_f_nm == Approx(2.5e5 * lambda * 0.4 / 3.09));
  // Held, it converges to the quasi-static torque of (4.2).
  for (int i = 2; i < 100; ++i)
    o = t.step({i * kTickNs, 25.0, 0.4, 9.9, 0.0, true, ClutchState::kOvertaken});
  REQUIRE(o.t_f_nm == Approx(2.5e5 * 0.01 * 0.4 / 3.09).epsilon(1e-6));
  // The lag runs with the clutch open too: a slip step at the last open tick is half-way
  // through its lag when the clutch engages one tick later (a lag restarted at the engagement
  // would give the settled torque at once).
  CtmTorque u(p);
  for (int i = 0; i < 100; ++i)
    u.step({i * kTickNs, 25.0, 0.4, 10.0, 0.0, true, ClutchState::kOpen});
  u.step({100 * kTickNs, 25.0, 0.4, 9.9, 0.0, true, ClutchState::kOpen});
  o = u.step({101 * kTickNs, 25.0, 0.4, 9.9, 0.0, true, ClutchState::kOvertaken});
  const double two_ticks = 0.01 * (1.0 - std::exp(-2.0 * 0.01 * 9.9 / 0.5));
  REQUIRE(o.slip_ratio_front == Approx(two_ticks));
  REQUIRE(o.t_f_nm == Approx(2.5e5 * two_ticks * 0.4 / 3.09));
}

namespace {
// A launch whose tire forces lag their slips by (R.1), integrated finely: the true speed,
// the tire speeds r w = v / (1 - lambda) the ABS would give and the acceleration the body's
// force balance gives (no drag, no rolling resistance).
struct LaunchTick {
  double v, v_f, v_r, a;
};
std::vector<LaunchTick> transient_launch(double sigma, double cf, double cr, double mass) {
  std::vector<LaunchTick> out;
  double v = 1.0, kf = 0.0, kr = 0.0;
  for (int i = 0; i < 300; ++i) {
    const double t = 0.01 * i;
    // Slips that rise with the torque of a launch and fall back.
    const double lf = 0.03 * (1.0 - std::exp(-t / 0.3)) * std::exp(-t / 2.0);
    const double lr = 0.04 * (1.0 - std::exp(-t / 0.2)) * std::exp(-t / 2.0);
    const int n = 1000;
    const double h = 0.01 / n;
    double a = 0.0;
    for (int j = 0; j < n; ++j) {
      kf += h * std::max(v, 0.5) * (lf - kf) / sigma;
      kr += h * std::max(v, 0.5) * (lr - kr) / sigma;
      a = (cf * kf + cr * kr) / mass;
      v += h * a;
    }
    out.push_back({v, v / (1.0 - lf), v / (1.0 - lr), a});
  }
  return out;
}
}  // namespace

TEST_CASE("speed (R.3): sigma 0 is (4.11), a steady state is (4.11)'s", "[torque][transient]") {
  VehicleSpeedParams p;
  p.vehicle.relaxation_length_front_m = 0.0;
  VehicleSpeed quasi(p);
  p.vehicle.relaxation_length_front_m = 0.4;
  p.vehicle.relaxation_length_rear_m = 0.3;
  VehicleSpeed lagged(p);
  VehicleSpeedOutput q, l;
  // sigma 0 on moving inputs: each step is (4.11)'s closed form, the first step of a fresh
  // filter, bit for bit.
  for (int i = 0; i < 50; ++i) {
    const VehicleSpeedInput in{10.0 + 0.01 * i, 10.2 + 0.013 * i, 0.5 - 0.01 * i, true,
                               i * kTickNs};
    VehicleSpeedParams p0 = p;
    p0.vehicle.relaxation_length_front_m = p0.vehicle.relaxation_length_rear_m = 0.0;
    VehicleSpeed fresh(p0);
    REQUIRE(quasi.step(in).v_mps == fresh.step(in).v_mps);
  }
  quasi.reset();
  for (int i = 0; i < 400; ++i) {
    const VehicleSpeedInput in{10.0, 10.2, 0.5, true, i * kTickNs};
    q = quasi.step(in);
    l = lagged.step(in);
    if (i == 0) REQUIRE(l.v_mps == q.v_mps);  // the first step starts relaxed
    // The balance (R.3) holds at every step: sum C_i slip_i = F.
    REQUIRE(2.5e5 * l.slip_front + 2.5e5 * l.slip_rear == Approx(l.total_force_n).epsilon(1e-6));
  }
  // Held inputs: the transient slips settle at the quasi-static ones and so does the speed.
  REQUIRE(l.v_mps == Approx(q.v_mps).epsilon(1e-9));
  REQUIRE(l.slip_front == Approx(1.0 - q.v_mps / 10.0).epsilon(1e-9));
  REQUIRE(l.slip_rear == Approx(1.0 - q.v_mps / 10.2).epsilon(1e-9));
}

TEST_CASE("speed (R.3) follows a launch whose forces lag; (4.11) does not", "[torque][transient]") {
  const double sigma = 0.35, c = 2.5e5, mass = 2949.0;
  const std::vector<LaunchTick> launch = transient_launch(sigma, c, c, mass);
  VehicleSpeedParams p;
  p.vehicle.mass_kg = mass;
  p.vehicle.drag_product_kg_per_m = 0.0;
  p.vehicle.rolling_a = 0.0;
  p.vehicle.rolling_b_s2_per_m2 = 0.0;
  VehicleSpeed quasi(p);
  p.vehicle.relaxation_length_front_m = sigma;
  p.vehicle.relaxation_length_rear_m = sigma;
  VehicleSpeed lagged(p);
  double e_q = 0.0, e_l = 0.0;
  for (std::size_t i = 0; i < launch.size(); ++i) {
    const LaunchTick& k = launch[i];
    const VehicleSpeedInput in{k.v_f, k.v_r, k.a, true, static_cast<std::int64_t>(i) * kTickNs};
    const auto q = quasi.step(in);
    const auto l = lagged.step(in);
    REQUIRE(q.valid);
    REQUIRE(l.valid);
    e_q = std::max(e_q, std::fabs(q.v_mps - k.v));
    e_l = std::max(e_l, std::fabs(l.v_mps - k.v));
  }
  INFO("worst speed error: (4.11) " << e_q << " m/s, (R.3) " << e_l << " m/s");
  REQUIRE(e_l < 0.1 * e_q);
  REQUIRE(e_l < 0.5e-3);
}
