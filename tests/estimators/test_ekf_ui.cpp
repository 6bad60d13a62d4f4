// The EKF with unknown input: it recovers a constant and a ramped T_f from a simulated
// linear-tire plant; its reported sigma agrees with its actual error over many seeds; its
// input estimate equals a Gillijns-De Moor filter's on the linear model; a stale wheel speed
// invalidates T_f at once; step() never allocates.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "../support/counting_new.hpp"
#include "plant.hpp"
#include "tcestd/estimators/pipeline.hpp"
#include "tcestd/estimators/torque/ekf_ui.hpp"

using namespace tcestd;
using namespace tcestd::est;
using namespace tcestd::est::ekf_ui;

namespace {

constexpr std::int64_t kTickNs = 10'000'000;

EkfUiParams tuned() {
  EkfUiParams p;
  p.process_sd_w_f_radps = 0.002;
  p.process_sd_w_r_radps = 0.01;
  p.process_sd_v_mps = 0.005;
  p.meas_sd_w_f_radps = 0.01;
  p.meas_sd_v_mps = 0.01;
  return p;
}

EkfUiInput input(std::int64_t k, double w_f, double w_r, double v, double t_to) {
  EkfUiInput in;
  in.time_ns = k * kTickNs;
  in.w_f_radps = w_f;
  in.w_r_radps = w_r;
  in.v_mps = v;
  in.known = KnownInputs{t_to, 0.0, 0.4, 0.4};
  in.measurements_valid = true;
  in.t_to_valid = true;
  in.active = true;
  return in;
}

struct RunStats {
  double mean_err = 0.0, rms_err = 0.0, mean_sd = 0.0, mean_truth = 0.0;
};

// The fine-step linear-tire plant (not the filter's discretisation) with measurement noise.
RunStats run_plant(double (*t_f_of)(double), std::uint64_t seed,
                   const EkfUiParams& params = tuned()) {
  test::LinearTirePlant pl;
  const double t_to = 900.0;
  pl.start(6.0, t_f_of(0.0), t_to);
  EkfUi f(params);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.01);
  RunStats s;
  int count = 0;
  double t_f_prev = t_f_of(0.0);
  for (int k = 0; k < 500; ++k) {
    const double t = k * 0.01;
    const auto o = f.step(input(k, pl.w_f + n(rng), pl.w_r + n(rng), pl.v + n(rng), t_to));
    // The estimate at tick k is the input over the interval that ended at k (one-step lag).
    if (k >= 50) {
      REQUIRE(o.valid);
      const double e = o.t_f_nm - t_f_prev;
      s.mean_err += e;
      s.rms_err += e * e;
      s.mean_sd += o.t_f_sd_nm;
      s.mean_truth += t_f_prev;
      ++count;
    }
    t_f_prev = t_f_of(t);
    pl.advance(0.01, t_f_prev, t_to);
  }
  s.mean_err /= count;
  s.rms_err = std::sqrt(s.rms_err / count);
  s.mean_sd /= count;
  s.mean_truth /= count;
  return s;
}

}  // namespace

TEST_CASE("EKF-UI recovers a constant T_f from a linear-tire plant", "[ekf]") {
  const RunStats s = run_plant([](double) { return 350.0; }, 11);
  WARN("mean error " << s.mean_err << " rms " << s.rms_err << " mean sd " << s.mean_sd);
  REQUIRE(std::fabs(s.mean_err) < 0.01 * 350.0);  // unbiased within 1 %
  REQUIRE(s.rms_err < 2.0 * s.mean_sd);
}

TEST_CASE("EKF-UI recovers a ramped T_f from a linear-tire plant", "[ekf]") {
  const RunStats s = run_plant([](double t) { return 100.0 + 80.0 * t; }, 12);  // 100 -> 500 N m
  WARN("mean error " << s.mean_err << " rms " << s.rms_err << " mean sd " << s.mean_sd);
  REQUIRE(std::fabs(s.mean_err) < 0.02 * s.mean_truth);  // within 2 % (it ran 1.3 % low)
  REQUIRE(s.rms_err < 2.0 * s.mean_sd);
}

EkfUiParams random_walk(double sd_t_f_nm) {
  EkfUiParams p = tuned();
  p.input_model = EkfInputModel::kRandomWalk;
  p.process_sd_t_f_nm = sd_t_f_nm;
  return p;
}

TEST_CASE("random-walk input model: constant and ramped T_f from a linear-tire plant",
          "[ekf][rw]") {
  const RunStats c = run_plant([](double) { return 350.0; }, 11, random_walk(5.0));
  WARN("constant: mean error " << c.mean_err << " rms " << c.rms_err << " mean sd " << c.mean_sd);
  REQUIRE(std::fabs(c.mean_err) < 0.01 * 350.0);
  REQUIRE(c.rms_err < 2.0 * c.mean_sd);
  const RunStats u = run_plant([](double) { return 350.0; }, 11);
  REQUIRE(c.rms_err < 0.5 * u.rms_err);  // the prior smooths what the inversion passes on
  const RunStats r = run_plant([](double t) { return 100.0 + 80.0 * t; }, 12, random_walk(5.0));
  WARN("ramp: mean error " << r.mean_err << " rms " << r.rms_err << " mean sd " << r.mean_sd);
  // A random walk lags a ramp by about slope x its time constant (here -8 N m, 2.5 %).
  REQUIRE(std::fabs(r.mean_err) < 0.03 * r.mean_truth);
  REQUIRE(r.rms_err < 2.0 * r.mean_sd);
}

TEST_CASE("random-walk input model becomes the unknown-input filter as q_T grows", "[ekf][rw]") {
  EkfUi ui(tuned()), rw(random_walk(1e6));
  test::LinearTirePlant pl;
  pl.start(8.0, 300.0, 900.0);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.01);
  double worst = 0.0, worst_sd = 0.0;
  for (int k = 0; k < 300; ++k) {
    const EkfUiInput in = input(k, pl.w_f + n(rng), pl.w_r, pl.v + n(rng), 900.0);
    const auto a = ui.step(in);
    const auto b = rw.step(in);
    if (k > 5) {
      REQUIRE(a.valid);
      REQUIRE(b.valid);
      worst = std::max(worst, std::fabs(a.t_f_nm - b.t_f_nm) / a.t_f_sd_nm);
      worst_sd = std::max(worst_sd, std::fabs(b.t_f_sd_nm / a.t_f_sd_nm - 1.0));
    }
    pl.advance(0.01, 300.0 + 50.0 * std::sin(0.03 * k), 900.0);
  }
  WARN("largest difference " << worst << " sigma, sigma ratio off by " << worst_sd);
  REQUIRE(worst < 0.01);
  REQUIRE(worst_sd < 0.01);
}

TEST_CASE("the relative model error widens only the published sigma", "[ekf][rw]") {
  for (const EkfInputModel im : {EkfInputModel::kUnknownInput, EkfInputModel::kRandomWalk}) {
    EkfUiParams a = random_walk(5.0), b = random_walk(5.0);
    a.input_model = b.input_model = im;
    b.sd_model_error_rel = 0.1;
    EkfUi fa(a), fb(b);
    test::LinearTirePlant pl;
    pl.start(8.0, 300.0, 900.0);
    for (int k = 0; k < 100; ++k) {
      const auto oa = fa.step(input(k, pl.w_f, pl.w_r, pl.v, 900.0));
      const auto ob = fb.step(input(k, pl.w_f, pl.w_r, pl.v, 900.0));
      if (k > 0) {
        REQUIRE(ob.t_f_nm == oa.t_f_nm);  // the estimate is untouched
        REQUIRE(ob.t_f_sd_nm * ob.t_f_sd_nm ==
                Approx(oa.t_f_sd_nm * oa.t_f_sd_nm + 0.01 * oa.t_f_nm * oa.t_f_nm).epsilon(1e-9));
      }
      pl.advance(0.01, 300.0, 900.0);
    }
  }
}

TEST_CASE("random-walk input model: sigma agrees with its error over many seeds",
          "[ekf][rw][statistics]") {
  // Data from the filter's own model: x from (A.3) with W, T_f a random walk with q_T.
  const EkfUiParams p = random_walk(10.0);
  const ModelParams m = p.model;
  int inside = 0, total = 0;
  double z2 = 0.0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    EkfUi f(p);
    test::LinearTirePlant pl;
    pl.start(8.0, 300.0, 900.0);
    Vec3 x(pl.w_f, pl.w_r, pl.v);
    const KnownInputs k{900.0, 0.0, 0.4, 0.4};
    double t_f = 300.0 + 100.0 * n(rng);
    for (int step = 0; step < 200; ++step) {
      EkfUiInput in = input(step, x[kWf] + p.meas_sd_w_f_radps * n(rng), x[kWr],
                            x[kVc] + p.meas_sd_v_mps * n(rng), 900.0);
      const auto o = f.step(in);
      if (step >= 100 && step % 25 == 0) {
        REQUIRE(o.valid);
        const double z = (o.t_f_nm - t_f) / o.t_f_sd_nm;
        z2 += z * z;
        inside += std::fabs(z) <= 1.0;
        ++total;
      }
      t_f += p.process_sd_t_f_nm * n(rng);
      x = discretise(m, x, t_f, k, 0.01, p.floor_wheel_radps).f;
      x[kWf] += p.process_sd_w_f_radps * n(rng);
      x[kWr] += p.process_sd_w_r_radps * n(rng);
      x[kVc] += p.process_sd_v_mps * n(rng);
    }
  }
  const double frac = static_cast<double>(inside) / total;
  WARN("within 1 sigma: " << frac << " of " << total << ", mean z^2 " << z2 / total);
  REQUIRE(frac > 0.62);
  REQUIRE(frac < 0.74);
  REQUIRE(z2 / total == Approx(1.0).margin(0.2));
}

TEST_CASE("EKF-UI sigma agrees with its error over many seeds", "[ekf][statistics]") {
  // Data from the filter's own discrete model with W and V as the filter assumes them: then
  // about 68 % of the errors must fall within one reported sigma (chrony's habit).
  const EkfUiParams p = tuned();
  const ModelParams m = p.model;
  int inside = 0, total = 0;
  double z2 = 0.0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    EkfUi f(p);
    test::LinearTirePlant pl;
    pl.start(8.0, 300.0, 900.0);
    Vec3 x(pl.w_f, pl.w_r, pl.v);
    const KnownInputs k{900.0, 0.0, 0.4, 0.4};
    double t_f_prev = 0.0;
    for (int step = 0; step < 120; ++step) {
      EkfUiInput in = input(step, x[kWf] + p.meas_sd_w_f_radps * n(rng), x[kWr],
                            x[kVc] + p.meas_sd_v_mps * n(rng), 900.0);
      const auto o = f.step(in);
      if (step >= 40 && step % 20 == 0) {
        REQUIRE(o.valid);
        const double z = (o.t_f_nm - t_f_prev) / o.t_f_sd_nm;
        z2 += z * z;
        inside += std::fabs(z) <= 1.0;
        ++total;
      }
      const double t_f = 300.0 + 20.0 * std::sin(0.05 * step);
      x = discretise(m, x, t_f, k, 0.01, p.floor_wheel_radps).f;
      x[kWf] += p.process_sd_w_f_radps * n(rng);
      x[kWr] += p.process_sd_w_r_radps * n(rng);
      x[kVc] += p.process_sd_v_mps * n(rng);
      t_f_prev = t_f;
    }
  }
  const double frac = static_cast<double>(inside) / total;
  WARN("within 1 sigma: " << frac << " of " << total << ", mean z^2 " << z2 / total);
  REQUIRE(frac > 0.62);
  REQUIRE(frac < 0.74);
  REQUIRE(z2 / total == Approx(1.0).margin(0.2));
}

namespace {

// Gillijns and De Moor (2007), Automatica 43(1), written independently from the paper's
// equations (explicit inverses and an SVD are fine in a test): x+ = A x + G d + b, y = C x + v.
struct GdmFilter {
  Eigen::Matrix3d a, q;
  Eigen::Vector3d g, b;
  Eigen::Matrix<double, 2, 3> c;
  Eigen::Matrix2d r;
  Eigen::Vector3d x;  // x_{k|k}
  Eigen::Matrix3d p;  // P_{k|k}
  double d = 0.0, pd = 0.0;

  void step(const Eigen::Vector2d& y) {
    const Eigen::Vector3d xp = a * x + b;  // time update, no input
    const Eigen::Matrix3d pp = a * p * a.transpose() + q;
    const Eigen::Matrix2d rt = c * pp * c.transpose() + r;  // R~ (12)
    const Eigen::Vector2d f = c * g;                        // F = C G
    const Eigen::Matrix2d rti = rt.inverse();
    const double ftrf = f.transpose() * rti * f;
    const Eigen::RowVector2d m = (f.transpose() * rti) / ftrf;  // M (13)
    d = m * (y - c * xp);                                       // (4)
    pd = 1.0 / ftrf;
    const Eigen::Vector3d xs = xp + g * d;  // (5)
    const Eigen::Matrix3d igmc = Eigen::Matrix3d::Identity() - g * m * c;
    const Eigen::Matrix3d ps =
        igmc * pp * igmc.transpose() + g * m * r * m.transpose() * g.transpose();
    const Eigen::Matrix<double, 3, 2> ss = -g * m * r;  // S*
    const Eigen::Matrix2d icgm = Eigen::Matrix2d::Identity() - f * m;
    const Eigen::Matrix2d rts = icgm * rt * icgm.transpose();  // R~*
    // Theorem 8: alpha from the left singular vectors of R~^-1/2 F.
    const Eigen::Matrix2d l = rt.llt().matrixL();
    const Eigen::Matrix2d l_inv = l.inverse();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(l_inv * f, Eigen::ComputeFullU);
    const Eigen::RowVector2d alpha = svd.matrixU().col(1).transpose() * l_inv;
    const Eigen::Matrix<double, 3, 2> vs = ps * c.transpose() + ss;
    const double ara = alpha * rts * alpha.transpose();
    const Eigen::Matrix<double, 3, 2> k = vs * alpha.transpose() * alpha / ara;  // (32)
    x = xs + k * (y - c * xs);                                                   // (6)
    p = ps - k * vs.transpose();
  }
};

}  // namespace

TEST_CASE("the EKF-UI correction is the Gillijns-De Moor filter on a linear model", "[ekf][gdm]") {
  // The linearisation of the propulsion model at an operating point, used as a linear plant.
  const EkfUiParams p = tuned();
  const Vec3 x0(20.3, 20.8, 8.0);
  const KnownInputs k{900.0, 0.0, 0.4, 0.4};
  const Discrete lin = discretise(p.model, x0, 0.0, k, 0.01, p.floor_wheel_radps);
  GdmFilter gdm;
  gdm.a = lin.a;
  gdm.g = lin.g;
  gdm.b = lin.f - lin.a * x0;  // affine part of the known inputs
  gdm.c << 1, 0, 0, 0, 0, 1;
  gdm.q = Vec3(0.002 * 0.002, 0.01 * 0.01, 0.005 * 0.005).asDiagonal();
  gdm.r = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  gdm.x = x0;
  gdm.p = Eigen::Matrix3d::Identity();

  // The library's correction on the same model: x_p = A x + b + G d_old (5.27).
  Vec3 x = x0;
  Mat3 pc = Mat3::Identity();
  double d_old = 0.0;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.01);
  Vec3 truth = x0;
  for (int step = 0; step < 300; ++step) {
    const double t_f = 300.0 + 50.0 * std::sin(0.03 * step);
    truth = lin.a * truth + lin.g * t_f + gdm.b;
    const Vec2 y(truth[kWf] + n(rng), truth[kVc] + n(rng));
    gdm.step(y);
    const Vec3 xp = lin.a * x + gdm.b + lin.g * d_old;
    const Mat3 pp = lin.a * pc * lin.a.transpose() + gdm.q;
    const Correction c = correct(xp, pp, lin.g, gdm.c, gdm.r, d_old, y, 1e9);
    REQUIRE(c.ok);
    REQUIRE(c.d == Approx(gdm.d).epsilon(1e-9).margin(1e-6));
    REQUIRE(c.d_var == Approx(gdm.pd).epsilon(1e-8));
    for (int i = 0; i < kNx; ++i) {
      REQUIRE(c.x[i] == Approx(gdm.x[i]).epsilon(1e-9).margin(1e-9));
      for (int j = 0; j < kNx; ++j)
        REQUIRE(c.p(i, j) == Approx(gdm.p(i, j)).epsilon(1e-6).margin(1e-12));
    }
    x = c.x;
    pc = c.p;
    d_old = c.d;
  }
}

TEST_CASE("the nonlinear EKF-UI agrees with Gillijns-De Moor on the linearised model",
          "[ekf][gdm]") {
  // Data from the linearised model near an equilibrium (steady 8 m/s, the tire forces
  // balancing the resistances): the EKF-UI (nonlinear model, Jacobians at its estimate) and
  // the linear GDM filter must agree to a small part of sigma.
  const EkfUiParams p = tuned();
  const ModelParams& mp = p.model;
  const double v0 = 8.0;
  const double res = 0.5 * mp.vehicle.drag_product_kg_per_m * v0 * v0 +
                     (mp.vehicle.rolling_a + mp.vehicle.rolling_b_s2_per_m2 * v0 * v0) *
                         mp.vehicle.mass_kg * mp.vehicle.gravity_mps2;
  const double t_f0 = 0.5 * res * 0.4 / mp.vehicle.front_diff_ratio;
  const double t_to = 2.0 * t_f0;
  test::LinearTirePlant pl;
  pl.start(v0, t_f0, t_to);
  const Vec3 x0(pl.w_f, pl.w_r, pl.v);
  const KnownInputs k{t_to, 0.0, 0.4, 0.4};
  const Discrete lin = discretise(p.model, x0, 0.0, k, 0.01, p.floor_wheel_radps);
  GdmFilter gdm;
  gdm.a = lin.a;
  gdm.g = lin.g;
  gdm.b = lin.f - lin.a * x0;
  gdm.c << 1, 0, 0, 0, 0, 1;
  gdm.q = Vec3(0.002 * 0.002, 0.01 * 0.01, 0.005 * 0.005).asDiagonal();
  gdm.r = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  gdm.x = x0;
  gdm.p = Eigen::Matrix3d::Identity();
  EkfUi ekf(p);
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n(0.0, 0.01);
  Vec3 truth = x0;
  double max_diff_sd = 0.0, max_dev = 0.0;
  for (int step = 0; step < 200; ++step) {
    const Vec2 y(truth[kWf] + n(rng), truth[kVc] + n(rng));
    const auto o = ekf.step(input(step, y[0], truth[kWr], y[1], t_to));
    if (step > 0) gdm.step(y);
    if (step >= 20) {
      REQUIRE(o.valid);
      max_diff_sd = std::max(max_diff_sd, std::fabs(o.t_f_nm - gdm.d) / o.t_f_sd_nm);
    }
    const double t_f = t_f0 + 5.0 * std::sin(0.05 * step);
    truth = lin.a * truth + lin.g * t_f + gdm.b;
    max_dev = std::max(max_dev, (truth - x0).cwiseAbs().maxCoeff());
  }
  WARN("largest |T_f(EKF-UI) - T_f(GDM)| / sigma = " << max_diff_sd << ", largest state excursion "
                                                     << max_dev);
  REQUIRE(max_diff_sd < 0.1);
}

namespace {

// Snapshots of an engaged, accelerating vehicle driven by the linear-tire plant.
struct PipelineRig {
  PipelineParams params;
  test::LinearTirePlant plant;
  Snapshot s;
  std::int64_t k = 0;

  PipelineRig() {
    params.radius_comp.n_f1_s4_per_m = 0.0;
    params.ekf = tuned();
    for (std::size_t r = 0; r < kRoleCount; ++r) params.configured_inputs |= 1u << r;
    plant.r_f = plant.r_r = 0.0;  // set from the pipeline's own radius below
    TireRadius tr(params.tire);
    const auto rad = tr.step({240e3, true, 240e3, true});
    plant.r_f = rad.r_ef_m;
    plant.r_r = rad.r_er_m;
    plant.start(6.0, 300.0, 900.0);
  }
  Snapshot& next() {
    ++k;
    s.time_ns = k * kTickNs;
    for (auto& in : s.in) in = Sample{0.0, true};
    s[Role::kWheelSpeedFl] = s[Role::kWheelSpeedFr] = Sample{plant.w_f, true};
    s[Role::kWheelSpeedRl] = s[Role::kWheelSpeedRr] = Sample{plant.w_r, true};
    s[Role::kAccelX] = Sample{1.0, true};
    s[Role::kCamPosition] = Sample{3.0, true};
    s[Role::kEngineTorque] = Sample{300.0, true};
    s[Role::kTorqueRatio] = Sample{3.0, true};
    s[Role::kTirePressureFront] = s[Role::kTirePressureRear] = Sample{240e3, true};
    s[Role::kBrakeSwitch] = Sample{0.0, true};
    plant.advance(0.01, 300.0, 900.0);
    return s;
  }
};

}  // namespace

TEST_CASE("a stale wheel speed invalidates T_f within one tick", "[ekf][pipeline]") {
  PipelineRig rig;
  Pipeline pipe(rig.params);
  Outputs o;
  for (int i = 0; i < 30; ++i) o = pipe.step(rig.next());
  REQUIRE((o.valid_bits & output_valid::kFrontTorque));
  REQUIRE(std::isfinite(o.t_f_nm));
  REQUIRE(o.t_f_sd_nm > 0.0);
  Snapshot& s = rig.next();
  s[Role::kWheelSpeedFl].valid = false;  // the input table marks it stale
  o = pipe.step(s);
  REQUIRE_FALSE((o.valid_bits & output_valid::kFrontTorque));
  REQUIRE_FALSE((o.valid_bits & output_valid::kRearTorque));
  REQUIRE((o.health & output_health::kWheelSpeedMissing));
  REQUIRE(std::isnan(o.t_f_nm));
  // It comes back (re-initialised, then estimating) once the signal does.
  o = pipe.step(rig.next());
  REQUIRE((o.health & output_health::kTorqueReinitialized));
  o = pipe.step(rig.next());
  REQUIRE((o.valid_bits & output_valid::kFrontTorque));
}

TEST_CASE("non-finite inputs are rejected at the door", "[ekf]") {
  EkfUi f(tuned());
  f.step(input(0, 20.0, 20.5, 8.0, 900.0));
  f.step(input(1, 20.01, 20.5, 8.01, 900.0));
  auto in = input(2, std::nan(""), 20.5, 8.02, 900.0);
  auto o = f.step(in);
  REQUIRE_FALSE(o.valid);
  REQUIRE((o.health & ekf_ui_health::kRejectedInput));
  in = input(3, 20.02, 20.5, 8.03, 900.0);
  in.known.t_to_nm = INFINITY;
  REQUIRE_FALSE(f.step(in).valid);
  REQUIRE(f.step(input(4, 20.03, 20.5, 8.04, 900.0)).health & ekf_ui_health::kInitialized);
}

TEST_CASE("an outlying speed fails the gate and T_f still comes from w_f", "[ekf]") {
  EkfUi f(tuned());
  test::LinearTirePlant pl;
  pl.start(8.0, 300.0, 900.0);
  for (int k = 0; k < 20; ++k) {
    f.step(input(k, pl.w_f, pl.w_r, pl.v, 900.0));
    pl.advance(0.01, 300.0, 900.0);
  }
  const auto o = f.step(input(20, pl.w_f, pl.w_r, pl.v + 2.0, 900.0));
  REQUIRE(o.valid);
  REQUIRE(o.meas[kYVc].rejected);
  REQUIRE(o.meas[kYVc].test_ratio > 1.0);
  REQUIRE((o.health & ekf_ui_health::kSpeedRejected));
  REQUIRE(o.t_f_nm == Approx(300.0).margin(30.0));
}

TEST_CASE("the covariance stays symmetric and positive over a long run", "[ekf]") {
  EkfUi f(tuned());
  test::LinearTirePlant pl;
  pl.start(3.0, 200.0, 700.0);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  for (int k = 0; k < 3000; ++k) {
    const auto o = f.step(input(k, pl.w_f + n(rng), pl.w_r + n(rng), pl.v + n(rng), 700.0));
    if (k > 0) {
      REQUIRE(o.valid);
      REQUIRE(o.sd.allFinite());
      REQUIRE((o.sd.array() > 0.0).all());
    }
    pl.advance(0.01, 200.0, 700.0);
  }
}

TEST_CASE("step() allocates nothing", "[ekf][alloc]") {
  PipelineRig rig;
  Pipeline pipe(rig.params);
  EkfUi f(tuned());
  EkfUi rw(random_walk(10.0));
  for (int i = 0; i < 50; ++i) pipe.step(rig.next());  // warm-up
  REQUIRE(tcestd::test::allocation_counting_active());
  tcestd::test::AllocationScope allocations;
  for (int i = 0; i < 2000; ++i) {
    pipe.step(rig.next());
    f.step(input(i, 20.0 + 1e-3 * i, 20.5 + 1e-3 * i, 8.0 + 4e-4 * i, 900.0));
    rw.step(input(i, 20.0 + 1e-3 * i, 20.5 + 1e-3 * i, 8.0 + 4e-4 * i, 900.0));
  }
  REQUIRE(allocations.count() == 0);
}
