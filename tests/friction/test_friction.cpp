// Chapter 6: direct mu (6.1)-(6.3) and the RLS adaptive table (6.4)-(6.12): the Thomas-solved
// information form against the dense-covariance RLS (6.11), convergence on a synthetic mu
// curve, clamping, regularization of unexcited nodes over a long run, the SD, no allocation.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "../support/counting_new.hpp"
#include "tcestd/estimators/friction/adaptive_table.hpp"
#include "tcestd/estimators/friction/mu_direct.hpp"
#include "tcestd/estimators/friction/torque_fusion.hpp"
#include "tcestd/estimators/pipeline.hpp"

using namespace tcestd::est;

namespace {

// tcsim's true mu at 60 degC (docs/tcsim.md): 0.095, 0.107, 0.115, 0.118 at 0/5/10/15 rpm.
double true_mu(double s) {
  return 0.095 + (0.122 - 0.095) * (1.0 - std::exp(-s / 6.0)) + 1e-4 * s;
}

// The dense-covariance RLS of (6.11) with phi of (6.7), the reference.
struct DenseRls {
  Eigen::MatrixXd P;
  Eigen::VectorXd theta;
  double beta;
  DenseRls(std::size_t n, double theta0, double r0, double b)
      : P(Eigen::MatrixXd::Identity(long(n), long(n)) / r0),
        theta(Eigen::VectorXd::Constant(long(n), theta0)),
        beta(b) {}
  void update(const Eigen::VectorXd& phi, double y) {
    const Eigen::VectorXd pphi = P * phi;
    const Eigen::VectorXd L = pphi / (beta + phi.dot(pphi));  // eq. (6.11)
    theta += L * (y - phi.dot(theta));
    P = (P - L * pphi.transpose()) / beta;
    P = 0.5 * (P + P.transpose());
  }
};

Eigen::VectorXd phi_of(const AdaptiveTable& t, double x) {
  std::size_t i = 0;
  double r = 0.0;
  std::uint8_t f = 0;
  t.locate(x, i, r, f);
  Eigen::VectorXd phi = Eigen::VectorXd::Zero(long(t.params().node_count));
  phi[long(i)] = 1.0 - r;
  phi[long(i) + 1] = r;
  return phi;
}

}  // namespace

TEST_CASE("Thomas-solved table agrees with the dense-covariance RLS (6.11) to 1e-9",
          "[friction][table]") {
  for (double beta : {1.0, 0.999, 0.98}) {
    for (std::size_t n : {std::size_t{4}, std::size_t{9}, std::size_t{64}}) {
      if (beta < 0.99 && n > 4) continue;  // 64 nodes in a 50-sample window: P is ill-posed
      AdaptiveTableParams p;
      p.node_count = n;
      for (std::size_t k = 0; k < n; ++k) p.nodes_rpm[k] = 15.0 * double(k) / double(n - 1);
      p.forgetting = beta;
      p.floor_information = 0.0;  // the text's (6.10) exactly
      p.initial_information = 1.0;
      AdaptiveTable table(p);
      DenseRls ref(n, p.initial_value, p.initial_information, beta);
      std::mt19937 rng(42);
      std::uniform_real_distribution<double> xs(-1.0, 17.0);
      std::normal_distribution<double> noise(0.0, 0.003);
      for (int k = 0; k < 3000; ++k) {
        const double x = xs(rng);
        const double y = true_mu(std::fabs(x)) + noise(rng);
        ref.update(phi_of(table, std::fabs(x)), y);
        table.step(AdaptiveTableInput{x, y, true});
      }
      double worst = 0.0;
      for (std::size_t k = 0; k < n; ++k)
        worst = std::max(worst, std::fabs(table.state().theta[k] - ref.theta[long(k)]));
      INFO("beta " << beta << ", n " << n);
      CHECK(worst < 1e-9);
      // The information matrix is the inverse of the reference covariance.
      Eigen::MatrixXd R = Eigen::MatrixXd::Zero(long(n), long(n));
      for (std::size_t k = 0; k < n; ++k) {
        R(long(k), long(k)) = table.state().r_diag[k];
        if (k + 1 < n) R(long(k), long(k) + 1) = R(long(k) + 1, long(k)) = table.state().r_off[k];
      }
      const double scale = R.norm();
      CHECK((R * ref.P - Eigen::MatrixXd::Identity(long(n), long(n))).norm() < 1e-6 * scale);
    }
  }
}

TEST_CASE("with the floor the table matches a dense information-form solve", "[friction][table]") {
  AdaptiveTableParams p;  // 0/5/10/15 rpm, beta 0.999, lambda_0 = 1
  AdaptiveTable table(p);
  const long n = 4;
  Eigen::MatrixXd R = Eigen::MatrixXd::Identity(n, n) * p.initial_information;
  Eigen::VectorXd th = Eigen::VectorXd::Constant(n, p.initial_value);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xs(0.0, 15.0);
  for (int k = 0; k < 2000; ++k) {
    const double x = xs(rng), y = true_mu(x);
    const Eigen::VectorXd phi = phi_of(table, x);
    // eq. (6.10'): R = beta R + (1 - beta) lambda_0 I + phi phi^T; Theta += R^-1 phi e.
    R = p.forgetting * R +
        (1.0 - p.forgetting) * p.floor_information * Eigen::MatrixXd::Identity(n, n) +
        phi * phi.transpose();
    th += R.ldlt().solve(phi) * (y - phi.dot(th));
    table.step(AdaptiveTableInput{x, y, true});
  }
  for (long k = 0; k < n; ++k)
    CHECK(table.state().theta[std::size_t(k)] == Approx(th[k]).margin(1e-9));
}

TEST_CASE("the table converges to a synthetic mu curve at its nodes", "[friction][table]") {
  AdaptiveTableParams p;
  p.nodes_rpm = {0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0};
  p.node_count = 8;
  AdaptiveTable table(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xs(0.0, 15.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (int k = 0; k < 20000; ++k) {
    const double x = xs(rng);
    table.step(AdaptiveTableInput{x, true_mu(x) + noise(rng), true});
  }
  // A piecewise-linear least-squares fit of a smooth curve: within the interpolation error
  // (about 1e-3 for this curvature and spacing) plus noise.
  for (std::size_t k = 0; k < p.node_count; ++k)
    CHECK(table.state().theta[k] == Approx(true_mu(p.nodes_rpm[k])).margin(2.5e-3));
  // The reported SD is consistent with the spread about the curve (within a factor 3).
  const AdaptiveTableOutput q = table.query(7.0);
  CHECK(q.valid);
  CHECK(q.sd > 0.0);
  CHECK(q.sd < 3.0 * 0.005);
  for (std::size_t k = 0; k < p.node_count; ++k) CHECK(table.state().counts[k] > 0);
}

TEST_CASE("samples outside the axis are clamped to the end segments", "[friction][table]") {
  AdaptiveTable table{AdaptiveTableParams{}};
  std::size_t i = 9;
  double r = -1.0;
  std::uint8_t f = 0;
  table.locate(40.0, i, r, f);
  CHECK(i == 2);
  CHECK(r == 1.0);
  CHECK((f & adaptive_table_health::kClampedHigh) != 0);
  f = 0;
  table.locate(-3.0, i, r, f);
  CHECK(i == 0);
  CHECK(r == 0.0);
  CHECK((f & adaptive_table_health::kClampedLow) != 0);
  table.locate(7.5, i, r, f);  // eq. (6.4) as corrected: (x - x_i)/(x_{i+1} - x_i)
  CHECK(i == 1);
  CHECK(r == Approx(0.5));
  // Learning at 40 rpm teaches only the last node; no extrapolation.
  for (int k = 0; k < 500; ++k) table.step(AdaptiveTableInput{40.0, 0.13, true});
  CHECK(table.state().theta[3] == Approx(0.13).margin(1e-4));
  CHECK(table.state().theta[0] == Approx(0.11).margin(1e-12));
  CHECK(table.state().counts[3] == 500);
  CHECK(table.state().counts[0] == 0);
  const AdaptiveTableOutput q = table.query(40.0);
  CHECK(q.value == Approx(0.13).margin(1e-4));
  // NaN is rejected at the door.
  const AdaptiveTableOutput bad = table.step(AdaptiveTableInput{std::nan(""), 0.1, true});
  CHECK((bad.health & adaptive_table_health::kRejectedInput) != 0);
  CHECK(table.state().updates == 500);
}

TEST_CASE("unexcited nodes neither wind up nor drift over a long run", "[friction][table]") {
  AdaptiveTableParams p;
  p.nodes_rpm = {0.0, 5.0, 10.0, 15.0, 30.0, 60.0};
  p.node_count = 6;
  p.forgetting = 0.99;  // strong forgetting: the text's (6.10) would lose node 5 within minutes
  AdaptiveTable table(p);
  AdaptiveTableParams q = p;
  q.floor_information = 0.0;
  AdaptiveTable bare(q);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xs(0.0, 10.0);  // only nodes 0-2 are ever excited
  std::normal_distribution<double> noise(0.0, 0.004);
  // Ten million samples: about eight years of a few slip seconds a day at 100 Hz.
  for (int k = 0; k < 2'000'000; ++k) {
    const double x = xs(rng), y = true_mu(x) + noise(rng);
    table.step(AdaptiveTableInput{x, y, true});
    bare.step(AdaptiveTableInput{x, y, true});
  }
  const AdaptiveTableState& s = table.state();
  // Floor: node 4, 5 information stays at lambda_0, their value at the prior.
  CHECK(s.r_diag[4] == Approx(p.floor_information).epsilon(1e-6));
  CHECK(s.r_diag[5] == Approx(p.floor_information).epsilon(1e-6));
  CHECK(s.theta[5] == Approx(p.initial_value).margin(1e-9));
  CHECK(std::fabs(s.theta[4] - p.initial_value) < 1e-3);
  CHECK(std::isfinite(table.query(60.0).sd));
  // Condition bound of (6.10'): R >= lambda_0 I, so every pivot is at least lambda_0 - ...
  for (std::size_t k = 0; k < 6; ++k) CHECK(s.r_diag[k] >= p.floor_information * 0.999999);
  // Without the floor the unexcited information has decayed to nothing: the wind-up.
  CHECK(bare.state().r_diag[5] < 1e-100);
  // Excited nodes are still learned.
  CHECK(s.theta[1] == Approx(true_mu(5.0)).margin(3e-3));
}

TEST_CASE("direct mu (6.3) only while slipping above the force floor, else held",
          "[friction][mu]") {
  MuDirect mu{MuDirectParams{}};
  const double arm = 12.0 * 0.062;  // n_c R_ceff, (6.2): (0.054 + 0.070)/2
  MuDirectOutput o = mu.step(MuDirectInput{0, 0.11 * arm * 4000.0, true, 4000.0, true, 8.0, true});
  CHECK(o.fresh);
  CHECK(o.mu == Approx(0.11));
  o = mu.step(MuDirectInput{1, 200.0, true, 100.0, true, 8.0, true});  // F_N below the floor
  CHECK_FALSE(o.fresh);
  CHECK((o.health & mu_direct_health::kLowForce) != 0);
  CHECK((o.health & mu_direct_health::kHeld) != 0);
  CHECK(o.mu == Approx(0.11));
  o = mu.step(MuDirectInput{2, 400.0, true, 4000.0, true, 0.0, false});  // locked
  CHECK((o.health & mu_direct_health::kNotSlipping) != 0);
  CHECK(o.valid);
  o = mu.step(MuDirectInput{3, 4000.0, true, 4000.0, true, 8.0, true});  // mu 1.3: implausible
  CHECK((o.health & mu_direct_health::kImplausible) != 0);
  CHECK(o.mu == Approx(0.11));
  mu.reset();
  o = mu.step(MuDirectInput{4, 400.0, false, 4000.0, true, 8.0, true});
  CHECK_FALSE(o.valid);
  CHECK((o.health & mu_direct_health::kNoTorque) != 0);
}

TEST_CASE("no allocation in the table step", "[friction][alloc]") {
  AdaptiveTableParams p;
  p.node_count = 64;
  for (std::size_t k = 0; k < 64; ++k) p.nodes_rpm[k] = double(k);
  AdaptiveTable table(p);
  MuDirect mu{MuDirectParams{}};
  table.step(AdaptiveTableInput{1.0, 0.1, true});
  REQUIRE(tcestd::test::allocation_counting_active());
  tcestd::test::AllocationScope allocations;
  double sum = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const MuDirectOutput m = mu.step(MuDirectInput{k, 300.0, true, 4000.0, true, 8.0, true});
    sum += table.step(AdaptiveTableInput{std::fmod(0.37 * k, 70.0), m.mu, m.fresh}).value;
  }
  TorqueFusion fusion{TorqueFusionParams{}};
  for (int k = 0; k < 5000; ++k)
    sum += fusion
               .step(TorqueFusionInput{k, 300.0 + k % 7, 40.0, true, 310.0, 5.0, true, 4000.0,
                                       double(k % 9)})
               .value_nm;
  CHECK(allocations.count() == 0);
  CHECK(std::isfinite(sum));
}

namespace {
struct FusionRun {
  double rms_f = 0, rms_t = 0, rms_fused = 0, z2 = 0, within = 0, bias_sd = 0;
  int n = 0;
};
// A random-walk torque seen by a tire side (SD sd_f, reported honestly) and a table side with
// a constant bias and white noise sd_t (reported SD sd_t: the bias is not in it).
FusionRun run_fusion(unsigned seed, double sd_f, double sd_t, double bias, int steps) {
  TorqueFusionParams p;
  p.min_bias_sd_nm = 0.0;
  p.bias_time_constant_samples = 500.0;
  TorqueFusion fu(p);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  double truth = 400.0;
  FusionRun r;
  for (int k = 0; k < steps; ++k) {
    truth += 2.0 * n01(rng);
    const double tf = truth + sd_f * n01(rng);
    const double tt = truth + bias + sd_t * n01(rng);
    const TorqueFusionOutput o =
        fu.step(TorqueFusionInput{k, tf, sd_f, true, tt, sd_t, true, 4000.0, 8.0});
    REQUIRE(o.valid);
    REQUIRE((o.health & torque_fusion_health::kFused) != 0);
    r.bias_sd = o.bias_sd_nm;
    if (k < steps / 2) continue;  // (F.2) forgets its start b_0 = 200 N m over a few tau
    const double e = o.value_nm - truth;
    r.rms_f += (tf - truth) * (tf - truth);
    r.rms_t += (tt - truth) * (tt - truth);
    r.rms_fused += e * e;
    r.z2 += e * e / (o.sd_nm * o.sd_nm);
    r.within += std::fabs(e) <= o.sd_nm;
    ++r.n;
  }
  return r;
}
}  // namespace

TEST_CASE("fusing two unbiased sources beats either, and its SD is consistent",
          "[friction][fusion]") {
  FusionRun all;
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const FusionRun r = run_fusion(seed, 60.0, 40.0, 0.0, 6000);
    all.rms_f += r.rms_f;
    all.rms_t += r.rms_t;
    all.rms_fused += r.rms_fused;
    all.z2 += r.z2;
    all.within += r.within;
    all.n += r.n;
  }
  const double rf = std::sqrt(all.rms_f / all.n), rt = std::sqrt(all.rms_t / all.n);
  const double ru = std::sqrt(all.rms_fused / all.n);
  // Inverse-variance optimum: 60*40/sqrt(60^2 + 40^2) = 33.3 N m.
  CHECK(ru < rt);
  CHECK(ru < rf);
  CHECK(ru == Approx(33.3).epsilon(0.05));
  CHECK(all.z2 / all.n == Approx(1.0).margin(0.1));
  CHECK(all.within / all.n == Approx(0.683).margin(0.04));
}

TEST_CASE("a biased table is down-weighted by the learned bias, SD stays consistent",
          "[friction][fusion]") {
  FusionRun all;
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const FusionRun r = run_fusion(seed, 60.0, 5.0, 80.0, 6000);
    all.rms_f += r.rms_f;
    all.rms_t += r.rms_t;
    all.rms_fused += r.rms_fused;
    all.z2 += r.z2;
    all.within += r.within;
    all.bias_sd += r.bias_sd / 50.0;
    all.n += r.n;
  }
  const double rf = std::sqrt(all.rms_f / all.n), rt = std::sqrt(all.rms_t / all.n);
  const double ru = std::sqrt(all.rms_fused / all.n);
  // The table's own SD (5) would put it at weight 0.99; with b ~ 80 it is ~0.36, and the
  // fused error is below both sides'.
  CHECK(ru < rf);
  CHECK(ru < rt);
  // (F.2) finds the bias the table's own SD does not hold; the fused SD is about right.
  CHECK(all.bias_sd == Approx(80.0).epsilon(0.1));
  CHECK(all.within / all.n == Approx(0.683).margin(0.08));
}

TEST_CASE("an error both sides share (F.3): same fused value, SD widened to stay consistent",
          "[friction][fusion]") {
  // The table learned from T_f, so both carry T_f's systematic error a (one draw per drive,
  // SD rel |T|); each side adds its own white noise (T_f 60, table 40 N m, reported honestly).
  const double rel = 0.1;
  int n = 0, within_with = 0, within_without = 0;
  double max_value_diff = 0.0, sum_sq = 0.0;
  for (unsigned seed = 1; seed <= 300; ++seed) {
    TorqueFusionParams p;
    p.min_bias_sd_nm = 0.0;
    p.bias_time_constant_samples = 500.0;
    TorqueFusionParams p_shared = p;
    p_shared.shared_error_rel = rel;
    TorqueFusion fu(p), fu_shared(p_shared);
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01;
    double truth = 400.0;
    const double a_unit = n01(rng);
    for (int k = 0; k < 3000; ++k) {
      truth += 2.0 * n01(rng);
      const double a = rel * truth * a_unit;
      const double tf = truth + a + 60.0 * n01(rng);
      const double tt = truth + a + 40.0 * n01(rng);
      const TorqueFusionInput in{k, tf, 60.0, true, tt, 40.0, true, 4000.0, 8.0};
      const TorqueFusionOutput o = fu.step(in), os = fu_shared.step(in);
      REQUIRE((os.health & torque_fusion_health::kFused) != 0);
      max_value_diff = std::max(max_value_diff, std::fabs(o.value_nm - os.value_nm));
      if (k < 1500 || k % 100 != 0) continue;  // after (F.2) settled; thinned, a is per drive
      const double e = os.value_nm - truth;
      sum_sq += e * e;
      within_with += std::fabs(e) <= os.sd_nm;
      within_without += std::fabs(e) <= o.sd_nm;
      ++n;
    }
  }
  INFO("within 1 SD: with (F.3) " << within_with << ", without " << within_without << " of " << n
                                  << "; RMS error " << std::sqrt(sum_sq / n));
  CHECK(max_value_diff == 0.0);  // (F.3) changes no value
  CHECK(within_with == Approx(0.683 * n).margin(0.06 * n));
  CHECK(within_without < 0.6 * n);  // independent errors assumed: the SD is too small
}

TEST_CASE("the fusion runs only in kinetic slip above the force floor, rejects non-finite",
          "[friction][fusion]") {
  TorqueFusion fu{TorqueFusionParams{}};
  // Locked (|slip| below min_slip_rpm): the fused value is T_f with its SD.
  TorqueFusionOutput o =
      fu.step(TorqueFusionInput{0, 300.0, 30.0, true, 500.0, 5.0, true, 4000.0, 0.5});
  CHECK(o.value_nm == 300.0);
  CHECK(o.sd_nm == 30.0);
  CHECK((o.health & torque_fusion_health::kNotSlipping) != 0);
  // F_N below the (6.3) floor.
  o = fu.step(TorqueFusionInput{1, 300.0, 30.0, true, 500.0, 5.0, true, 100.0, 8.0});
  CHECK(o.value_nm == 300.0);
  // Slipping: between the two, nearer T_f while b is the initial 200 N m.
  o = fu.step(TorqueFusionInput{2, 300.0, 30.0, true, 500.0, 5.0, true, 4000.0, -8.0});
  CHECK((o.health & torque_fusion_health::kFused) != 0);
  CHECK(o.value_nm > 300.0);
  CHECK(o.value_nm < 400.0);
  CHECK(o.sd_nm < 30.0);
  // A T_f without SD (a CTM) is passed through.
  o = fu.step(TorqueFusionInput{3, 300.0, std::nan(""), true, 500.0, 5.0, true, 4000.0, 8.0});
  CHECK(o.value_nm == 300.0);
  CHECK(std::isnan(o.sd_nm));
  // Non-finite torque refused, table alone used while slipping.
  o = fu.step(TorqueFusionInput{4, INFINITY, 30.0, true, 500.0, 5.0, true, 4000.0, 8.0});
  CHECK((o.health & torque_fusion_health::kRejectedInput) != 0);
  CHECK(o.value_nm == 500.0);
  const double m = fu.mean_square_disagreement();
  o = fu.step(TorqueFusionInput{5, 300.0, 30.0, true, NAN, 5.0, true, 4000.0, 8.0});
  CHECK(o.value_nm == 300.0);
  CHECK(fu.mean_square_disagreement() == m);  // nothing learned from a refused input
}
