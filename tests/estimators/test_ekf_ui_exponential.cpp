// The matrix exponential of the EKF-UI's five-state step (exponential_blocks): against Eigen's
// Pade exponential of the 7x7 augmented matrix on the transient model's J, an inert state kept
// exactly, a non-finite input, and the slip's lag alone equal to the (R.2) gain
// relaxation_gain of docs/equations.md.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "tcestd/estimators/torque/ekf_ui.hpp"
#include "tcestd/estimators/torque/ekf_ui_exponential.hpp"
#include "tcestd/estimators/torque/transient_slip.hpp"

using namespace tcestd::est;
using namespace tcestd::est::ekf_ui;

namespace {

using Mat7 = Eigen::Matrix<double, kNt + 2, kNt + 2>;

// Every entry of e^M and phi1(M) C against the blocks of `ref`, relative to the entry and to
// the largest of its row and column (the balancing scales rows against columns).
void check_blocks(const Mat5& m, const Mat52& c, const Mat7& ref, double tol) {
  const ExponentialBlocks b = exponential_blocks(m, c);
  for (int i = 0; i < kNt; ++i)
    for (int j = 0; j < kNt + 2; ++j) {
      const double got = j < kNt ? b.e(i, j) : b.phi_c(i, j - kNt);
      const double scale = std::sqrt(ref.row(i).cwiseAbs().maxCoeff() *
                                     ref.col(j).head<kNt>().cwiseAbs().maxCoeff());
      INFO("(" << i << "," << j << "): " << got << " vs " << ref(i, j));
      REQUIRE(std::fabs(got - ref(i, j)) <= tol * (std::fabs(ref(i, j)) + scale));
    }
}

// Eigen's exponential of [[M, C], [0, 0]].
Mat7 augmented_exp(const Mat5& m, const Mat52& c) {
  Mat7 z = Mat7::Zero();
  z.topLeftCorner<kNt, kNt>() = m;
  z.topRightCorner<kNt, 2>() = c;
  return z.exp();
}

void check_against_eigen(const Mat5& m, const Mat52& c) {
  check_blocks(m, c, augmented_exp(m, c), 1e-11);
}

ModelParams lagging(double sigma_f, double sigma_r) {
  ModelParams m;
  m.vehicle.relaxation_length_front_m = sigma_f;
  m.vehicle.relaxation_length_rear_m = sigma_r;
  return m;
}

// The transient model's T_s J, T_s f_c and T_s b_c at speed `v` with slips of a few percent.
std::pair<Mat5, Mat52> step_matrices(const ModelParams& m, double v, double dt) {
  Vec5 x;
  x << v / 0.4 * 1.03, v / 0.4 * 1.02, v, 0.02, 0.015;
  const TransientRates r = transient_rates(m, x, 400.0, KnownInputs{900.0, 0.0, 0.4, 0.4}, 0.5);
  Mat52 c;
  c.col(0) = dt * r.xdot;
  c.col(1) = dt * r.b;
  return {dt * r.j, c};
}

}  // namespace

TEST_CASE("EKF-UI exponential: the transient model's blocks match Eigen's exponential",
          "[torque][ekf]") {
  for (const double v : {0.3, 1.5, 10.0, 40.0})
    for (const auto& [sf, sr] : {std::pair{0.35, 0.35}, {0.2, 0.5}, {0.35, 0.0}, {1e-4, 1e-4}})
      for (const double dt : {0.01, 0.02, 1e-4}) {
        INFO("v " << v << " sigma " << sf << ", " << sr << " dt " << dt);
        const auto [m, c] = step_matrices(lagging(sf, sr), v, dt);
        check_against_eigen(m, c);
      }
}

TEST_CASE("EKF-UI exponential: unbalanced and random matrices match Eigen's exponential",
          "[torque][ekf]") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Mat5 m;
    Mat52 c;
    for (double& e : m.reshaped()) e = n(rng);
    for (double& e : c.reshaped()) e = n(rng);
    m *= 0.25 * (1 + trial % 4);
    Mat7 ref = augmented_exp(m, c);
    // State 3 scaled apart by up to 1e4 each way, as a wheel and its slip are: the similarity
    // S^-1 M S with S = diag(1, 1, 1, 1 / s, 1) and C's row times s, whose exponential is Eigen's
    // of the unscaled matrix under the same similarity.
    const double s = std::pow(10.0, 2.0 * (trial % 3));
    m.row(3) *= s;
    m.col(3) /= s;
    c.row(3) *= s;
    ref.row(3) *= s;
    ref.col(3) /= s;
    check_blocks(m, c, ref, 1e-11);
  }
}

TEST_CASE("EKF-UI exponential: a state with a zero row and column stays the identity's",
          "[torque][ekf]") {
  const auto [m0, c0] = step_matrices(lagging(0.35, 0.0), 8.0, 0.01);
  Mat5 m = m0;
  Mat52 c = c0;
  m.row(kLr).setZero();
  m.col(kLr).setZero();
  c.row(kLr).setZero();
  const ExponentialBlocks b = exponential_blocks(m, c);
  for (int i = 0; i < kNt; ++i) {
    REQUIRE(b.e(kLr, i) == (i == kLr ? 1.0 : 0.0));
    REQUIRE(b.e(i, kLr) == (i == kLr ? 1.0 : 0.0));
  }
  REQUIRE(b.phi_c(kLr, 0) == 0.0);
  REQUIRE(b.phi_c(kLr, 1) == 0.0);
  m(0, 1) = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_FALSE(exponential_blocks(m, c).e.allFinite());
  m(0, 1) = std::numeric_limits<double>::infinity();
  REQUIRE_FALSE(exponential_blocks(m, c).e.allFinite());
}

TEST_CASE("EKF-UI step: the slip's lag alone takes the (R.2) gain relaxation_gain",
          "[torque][ekf]") {
  // Wheels and body too heavy to move in a tick: lambda'_i relaxes towards the text's slip
  // of the held speeds, exactly the lag (R.2) of TransientSlip and the speed (R.3).
  for (const double v : {0.2, 3.0, 25.0}) {
    ModelParams m = lagging(0.35, 0.25);
    m.vehicle.front_inertia_kgm2 = m.vehicle.rear_inertia_kgm2 = 1e12;
    m.vehicle.mass_kg = 1e12;
    // (the rolling resistance (5.6) decelerates the body whatever its mass)
    m.vehicle.rolling_a = m.vehicle.rolling_b_s2_per_m2 = 0.0;
    Vec5 x;
    x << v / 0.4 * 1.05, v / 0.4 * 1.02, v, 0.01, 0.03;
    const KnownInputs k{900.0, 0.0, 0.4, 0.4};
    const double dt = 0.01;
    const DiscreteTransient d = discretise(m, x, 400.0, k, dt, 0.5);
    const auto lam = steady_slips(m, x.head<kNx>(), k, 0.5);
    const double gf = relaxation_gain(dt, v, 0.35), gr = relaxation_gain(dt, v, 0.25);
    INFO("v " << v);
    REQUIRE(d.a(kLf, kLf) == Approx(1.0 - gf).epsilon(1e-9));
    REQUIRE(d.a(kLr, kLr) == Approx(1.0 - gr).epsilon(1e-9));
    REQUIRE(d.f[kLf] == Approx(x[kLf] + gf * (lam[0].lam - x[kLf])).epsilon(1e-9));
    REQUIRE(d.f[kLr] == Approx(x[kLr] + gr * (lam[1].lam - x[kLr])).epsilon(1e-9));
  }
}
