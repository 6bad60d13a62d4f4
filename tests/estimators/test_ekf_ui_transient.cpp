// The EKF-UI with the transient tire (R.1)-(R.2) of docs/equations.md: the continuous model's
// Jacobian against central differences, an inert slip state where sigma is 0, the limit
// sigma -> 0, the relaxation lengths reaching the filter through share_vehicle, and a
// simulated launch whose tire forces lag, tracked by the filter that models the lag clearly
// better than by the one that does not (both input models); a long run stays positive and
// allocates nothing.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>

#include "../support/counting_new.hpp"
#include "tcestd/estimators/pipeline.hpp"
#include "tcestd/estimators/torque/ekf_ui.hpp"

using namespace tcestd;
using namespace tcestd::est;
using namespace tcestd::est::ekf_ui;

namespace {

constexpr std::int64_t kTickNs = 10'000'000;

ModelParams lagging(double sigma_f, double sigma_r) {
  ModelParams m;
  m.vehicle.relaxation_length_front_m = sigma_f;
  m.vehicle.relaxation_length_rear_m = sigma_r;
  // Every term of the rates present: the body's resistances and the rolling moments.
  m.vehicle.front_rolling_a_n = 160.0;
  m.vehicle.rear_rolling_a_n = 180.0;
  m.vehicle.front_rolling_b_n_s2_per_m2 = 0.01;
  m.vehicle.rear_rolling_b_n_s2_per_m2 = 0.012;
  return m;
}

// Every entry of J and b against central differences of the rates.
void check_jacobian(const ModelParams& m, const Vec5& x, const KnownInputs& k) {
  const double t_f = 350.0;
  const TransientRates r = transient_rates(m, x, t_f, k, 0.5);
  const std::array<double, kNt> step{1e-4, 1e-4, 1e-5, 1e-7, 1e-7};
  for (int j = 0; j < kNt; ++j) {
    Vec5 h = Vec5::Zero();
    h[j] = step[j];
    const Vec5 col = (transient_rates(m, x + h, t_f, k, 0.5).xdot -
                      transient_rates(m, x - h, t_f, k, 0.5).xdot) /
                     (2.0 * step[j]);
    for (int i = 0; i < kNt; ++i) {
      INFO("J(" << i << "," << j << ") = " << r.j(i, j) << " vs " << col[i]);
      REQUIRE(r.j(i, j) == Approx(col[i]).margin(1e-6).epsilon(1e-5));
    }
  }
  const Vec5 b = (transient_rates(m, x, t_f + 1.0, k, 0.5).xdot -
                  transient_rates(m, x, t_f - 1.0, k, 0.5).xdot) /
                 2.0;
  for (int i = 0; i < kNt; ++i) REQUIRE(r.b[i] == Approx(b[i]).margin(1e-12));
}

}  // namespace

TEST_CASE("transient tire (R.1): the Jacobian matches central differences", "[torque][ekf]") {
  const KnownInputs k{900.0, 3.0, 0.401, 0.399};
  // Slips behind their steady values, so the derivative of |v| / sigma enters too.
  const Vec5 x(24.0, 24.6, 9.5, 0.004, 0.01);
  SECTION("both axles relax") {
    check_jacobian(lagging(0.35, 0.25), x, k);
  }
  SECTION("the front only: the rear keeps the text's law") {
    check_jacobian(lagging(0.35, 0.0), x, k);
  }
  SECTION("the rear only") {
    check_jacobian(lagging(0.0, 0.3), x, k);
  }
  SECTION("below the speed floor of the time constant") {
    check_jacobian(lagging(0.35, 0.25), Vec5(1.2, 1.25, 0.3, 0.02, 0.03), k);
  }
  SECTION("the exponential step's A tends to I + T_s J") {
    const ModelParams m = lagging(0.35, 0.25);
    const double dt = 1e-10;
    const DiscreteTransient d = discretise(m, x, 350.0, k, dt, 0.5);
    const TransientRates r = transient_rates(m, x, 350.0, k, 0.5);
    const Mat5 jac = (d.a - Mat5::Identity()) / dt;
    for (int i = 0; i < kNt; ++i) {
      REQUIRE((d.f[i] - x[i]) / dt == Approx(r.xdot[i]).margin(1e-3).epsilon(1e-3));
      REQUIRE(d.g[i] / dt == Approx(r.b[i]).margin(1e-3).epsilon(1e-3));
      for (int j = 0; j < kNt; ++j)
        REQUIRE(jac(i, j) == Approx(r.j(i, j)).margin(1e-3).epsilon(1e-3));
    }
  }
}

TEST_CASE("transient tire: an axle with sigma 0 has the text's force and an inert slip",
          "[torque][ekf]") {
  const KnownInputs k{900.0, 3.0, 0.401, 0.399};
  const Vec3 x3(24.0, 24.6, 9.5);
  const Vec5 x5(24.0, 24.6, 9.5, 0.004, 0.01);
  // Both 0: the rates of [w_f, w_r, v_c] are those of the three-state model (A.1), whatever
  // the slip states hold.
  const ModelParams m0 = lagging(0.0, 0.0);
  const double dt = 1e-8;
  const Vec3 rate3 = (discretise(m0, x3, 350.0, k, dt, 0.5).f - x3) / dt;
  const TransientRates r0 = transient_rates(m0, x5, 350.0, k, 0.5);
  for (int i = 0; i < kNx; ++i) REQUIRE(r0.xdot[i] == Approx(rate3[i]).epsilon(1e-4));
  // The front relaxes, the rear does not: the rear's slip state is inert in the step exactly
  // (A's identity row and column, its value kept), and the rear force follows C_r lambda_r.
  const ModelParams m = lagging(0.35, 0.0);
  const DiscreteTransient d = discretise(m, x5, 350.0, k, 0.01, 0.5);
  for (int i = 0; i < kNt; ++i) {
    REQUIRE(d.a(kLr, i) == (i == kLr ? 1.0 : 0.0));
    REQUIRE(d.a(i, kLr) == (i == kLr ? 1.0 : 0.0));
  }
  REQUIRE(d.f[kLr] == x5[kLr]);
  REQUIRE(d.g[kLr] == 0.0);
  const TransientRates r = transient_rates(m, x5, 350.0, k, 0.5);
  REQUIRE(r.xdot[kWr] == Approx(rate3[kWr]).epsilon(1e-4));
  // The front force is C_f lambda'_f: w_f' = (T_f eta i_fd - C_f lambda'_f r_fef - M_f) / J_f.
  const VehicleParams& p = m.vehicle;
  const double m_f = (p.front_rolling_a_n + p.front_rolling_b_n_s2_per_m2 * 9.5 * 9.5) * 0.401;
  REQUIRE(r.xdot[kWf] == Approx((350.0 * p.front_diff_efficiency * p.front_diff_ratio -
                                 p.stiffness_front_n * 0.004 * 0.401 - m_f) /
                                p.front_inertia_kgm2));
  // (R.1): lambda'_f' = (|v| / sigma) (lambda_f - lambda'_f), lambda_f of the slip variant.
  const auto lam = steady_slips(m, x3, k, 0.5);
  REQUIRE(lam[0].lam == Approx(1.0 - 9.5 / (0.401 * (24.0 + 0.5 * 3.0 / p.front_diff_ratio))));
  REQUIRE(lam[1].lam == Approx(1.0 - 9.5 / (0.399 * 24.6)));
  REQUIRE(r.xdot[kLf] == Approx(9.5 / 0.35 * (lam[0].lam - 0.004)));
}

TEST_CASE("the relaxation lengths reach the EKF-UI's model through share_vehicle", "[ekf]") {
  PipelineParams p;
  p.vehicle.relaxation_length_front_m = 0.35;
  p.vehicle.relaxation_length_rear_m = 0.3;
  share_vehicle(p);
  REQUIRE(p.ekf.model.vehicle.relaxation_length_front_m == 0.35);
  REQUIRE(p.ekf.model.vehicle.relaxation_length_rear_m == 0.3);
}

namespace {

// A launch on tires whose forces lag the slip (R.1) by sigma / |v|: two axles and the body,
// integrated with RK4 in fine steps (the wheel-tire mode rings at about 40 Hz).
struct LaggingPlant {
  ModelParams m;
  double sigma = 0.35;
  std::array<double, 5> s{};  // w_f, w_r, v, lambda'_f, lambda'_r

  std::array<double, 5> rate(const std::array<double, 5>& x, double t_f, double t_to) const {
    const VehicleParams& p = m.vehicle;
    const double lf = 1.0 - x[2] / (0.4 * x[0]), lr = 1.0 - x[2] / (0.4 * x[1]);
    const double ff = p.stiffness_front_n * x[3], fr = p.stiffness_rear_n * x[4];
    const double res =
        0.5 * p.drag_product_kg_per_m * x[2] * x[2] +
        (p.rolling_a + p.rolling_b_s2_per_m2 * x[2] * x[2]) * p.mass_kg * p.gravity_mps2;
    const double a = std::max(std::fabs(x[2]), 0.5) / sigma;
    return {(t_f * p.front_diff_efficiency * p.front_diff_ratio - ff * 0.4) / p.front_inertia_kgm2,
            ((t_to - t_f) * p.rear_diff_efficiency * p.rear_diff_ratio - fr * 0.4) /
                p.rear_inertia_kgm2,
            (ff + fr - res) / p.mass_kg, a * (lf - x[3]), a * (lr - x[4])};
  }
  void start(double v0, double t_f, double t_to) {
    // Relaxed at the slips the torques demand.
    const VehicleParams& p = m.vehicle;
    const double lf =
        t_f * p.front_diff_efficiency * p.front_diff_ratio / 0.4 / p.stiffness_front_n;
    const double lr =
        (t_to - t_f) * p.rear_diff_efficiency * p.rear_diff_ratio / 0.4 / p.stiffness_rear_n;
    s = {v0 / (0.4 * (1.0 - lf)), v0 / (0.4 * (1.0 - lr)), v0, lf, lr};
  }
  void advance(double dt, double t_f, double t_to, int n = 100) {
    const double h = dt / n;
    auto add = [](const std::array<double, 5>& x, const std::array<double, 5>& d, double c) {
      std::array<double, 5> y;
      for (int i = 0; i < 5; ++i) y[i] = x[i] + c * d[i];
      return y;
    };
    for (int i = 0; i < n; ++i) {
      const auto k1 = rate(s, t_f, t_to);
      const auto k2 = rate(add(s, k1, h / 2), t_f, t_to);
      const auto k3 = rate(add(s, k2, h / 2), t_f, t_to);
      const auto k4 = rate(add(s, k3, h), t_f, t_to);
      for (int j = 0; j < 5; ++j) s[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
  }
};

// T_f ramps 50 -> 850 N m over 1 s from 1.5 m/s, then holds; the rear takes the rest of T_to.
double launch_t_f(double t) {
  return 50.0 + 800.0 * std::min(t, 1.0);
}
double launch_t_to(double t) {
  return 2.0 * launch_t_f(t) + 200.0;
}

// (rad/s, m/s) the sensors' noise, and the filter's V to match
constexpr double kNoise = 2e-3;

// RMS error of T_f over the launch (after 0.2 s) for a filter with relaxation length `sigma`.
double launch_rms(EkfInputModel model, double sigma) {
  EkfUiParams p;
  p.input_model = model;
  p.process_sd_w_f_radps = 0.002;
  p.process_sd_w_r_radps = 0.01;
  p.process_sd_v_mps = 0.005;
  p.meas_sd_w_f_radps = kNoise;
  p.meas_sd_v_mps = kNoise;
  p.model.vehicle.relaxation_length_front_m = p.model.vehicle.relaxation_length_rear_m = sigma;
  EkfUi f(p);
  LaggingPlant pl;
  pl.start(1.5, launch_t_f(0.0), launch_t_to(0.0));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, kNoise);
  double sum = 0.0, t_f_prev = launch_t_f(0.0);
  int count = 0;
  for (int k = 0; k < 250; ++k) {
    const double t = k * 0.01;
    EkfUiInput in;
    in.time_ns = k * kTickNs;
    in.w_f_radps = pl.s[0] + n(rng);
    in.w_r_radps = pl.s[1] + n(rng);
    in.v_mps = pl.s[2] + n(rng);
    in.known = KnownInputs{launch_t_to(t), 0.0, 0.4, 0.4};
    in.measurements_valid = in.t_to_valid = in.active = true;
    const EkfUiOutput o = f.step(in);
    if (k >= 20) {  // the estimate at k is the input over the interval that ended at k
      REQUIRE(o.valid);
      sum += (o.t_f_nm - t_f_prev) * (o.t_f_nm - t_f_prev);
      ++count;
    }
    t_f_prev = launch_t_f(t);
    pl.advance(0.01, t_f_prev, launch_t_to(t));
  }
  return std::sqrt(sum / count);
}

}  // namespace

TEST_CASE("transient tire: a launch on lagging tires is tracked with sigma, not without", "[ekf]") {
  for (const EkfInputModel model : {EkfInputModel::kUnknownInput, EkfInputModel::kRandomWalk}) {
    const double with = launch_rms(model, 0.35), without = launch_rms(model, 0.0);
    WARN((model == EkfInputModel::kUnknownInput ? "unknown input" : "random walk")
         << ": T_f RMS error " << with << " N m with sigma 0.35 m, " << without
         << " N m with sigma 0");
    REQUIRE(with < 0.5 * without);
  }
}

TEST_CASE("transient tire: as sigma -> 0 the filter tends to the quasi-static one", "[ekf]") {
  // A tiny relaxation length makes lambda' follow lambda within a fraction of a tick; with no
  // noise on the slips the estimates agree with sigma 0's up to the two discretisations
  // (implicit and exponential Euler).
  for (const EkfInputModel model : {EkfInputModel::kUnknownInput, EkfInputModel::kRandomWalk}) {
    EkfUiParams p0;
    p0.input_model = model;
    p0.process_sd_slip = 1e-9;
    EkfUiParams p1 = p0;
    p1.model.vehicle.relaxation_length_front_m = p1.model.vehicle.relaxation_length_rear_m = 1e-4;
    EkfUi f0(p0), f1(p1);
    LaggingPlant pl;
    pl.sigma = 1e-3;
    pl.start(5.0, 300.0, 800.0);
    double worst = 0.0;
    for (int k = 0; k < 100; ++k) {
      EkfUiInput in;
      in.time_ns = k * kTickNs;
      in.w_f_radps = pl.s[0];
      in.w_r_radps = pl.s[1];
      in.v_mps = pl.s[2];
      in.known = KnownInputs{800.0, 0.0, 0.4, 0.4};
      in.measurements_valid = in.t_to_valid = in.active = true;
      const EkfUiOutput a = f0.step(in), b = f1.step(in);
      REQUIRE(a.valid == b.valid);
      if (k >= 10) worst = std::max(worst, std::fabs(a.t_f_nm - b.t_f_nm));
      pl.advance(0.01, 300.0, 800.0, 400);
    }
    WARN("largest T_f difference " << worst << " N m");
    REQUIRE(worst < 6.0);  // 2 % of T_f
  }
}

TEST_CASE("transient tire: a long run stays positive and allocates nothing", "[ekf][alloc]") {
  for (const EkfInputModel model : {EkfInputModel::kUnknownInput, EkfInputModel::kRandomWalk}) {
    EkfUiParams p;
    p.input_model = model;
    p.meas_sd_w_f_radps = p.meas_sd_v_mps = kNoise;
    p.model.vehicle.relaxation_length_front_m = 0.35;  // the rear keeps the text's law
    EkfUi f(p);
    LaggingPlant pl;
    pl.start(3.0, 200.0, 700.0);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, kNoise);
    std::array<double, 3 * 3000> noise;
    for (double& e : noise) e = n(rng);
    bool healthy = true;
    REQUIRE(tcestd::test::allocation_counting_active());
    tcestd::test::AllocationScope allocations;
    for (int k = 0; k < 3000; ++k) {
      EkfUiInput in;
      in.time_ns = k * kTickNs;
      in.w_f_radps = pl.s[0] + noise[3 * k];
      in.w_r_radps = pl.s[1] + noise[3 * k + 1];
      in.v_mps = pl.s[2] + noise[3 * k + 2];
      in.known = KnownInputs{700.0, 0.0, 0.4, 0.4};
      in.measurements_valid = in.t_to_valid = in.active = true;
      const EkfUiOutput o = f.step(in);
      if (k > 0)
        healthy = healthy && o.valid && o.sd.allFinite() && (o.sd.array() > 0.0).all() &&
                  (k < 100 || std::fabs(o.t_f_nm - 200.0) < 20.0);  // after the prior's 1 s
      pl.advance(0.01, 200.0, 700.0, 20);
    }
    REQUIRE(allocations.count() == 0);
    REQUIRE(healthy);
  }
}
