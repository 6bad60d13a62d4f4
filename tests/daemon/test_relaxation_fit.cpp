// The relaxation length's profile least squares of `tcestd calibrate` (relaxation_fit.cpp):
// the lagged regressors against the estimators' own transient slip (R.2), and the choice of
// sigma on residual profiles with a known minimum, at zero and beyond the grid.
#include <catch2/catch.hpp>

#include <cmath>

#include "../../daemon/src/calibration/fits.hpp"
#include "../../daemon/src/calibration/relaxation_fit.hpp"
#include "tcestd/estimators/torque/transient_slip.hpp"

using namespace tcestd::daemon::calibration;

namespace {
std::vector<Row> launch_rows(std::size_t n, std::size_t log = 0, double t0 = 0.0) {
  std::vector<Row> rows(n);
  for (std::size_t k = 0; k < n; ++k) {
    Row& r = rows[k];
    r.log = log;
    r.t_s = t0 + 0.01 * double(k);
    r.v_est = 1.0 + 0.03 * double(k);
    r.a = 3.0 * std::exp(-0.01 * double(k));
    // A front slip that rises and falls: w = v / (r (1 - lambda)).
    const double lambda = 0.03 * std::sin(0.05 * double(k)) + 0.01;
    r.w_f = r.v_est / (0.4 * (1.0 - lambda));
    r.inputs_ok = r.v_est_ok = true;
  }
  return rows;
}
}  // namespace

TEST_CASE("lagged regressors follow the transient slip (R.2) of the estimators",
          "[calibrate][transient]") {
  const std::vector<Row> rows = launch_rows(300);
  const double sigma = 0.3, radius = 0.4;
  const std::vector<Lagged> l = lagged_regressors(rows, radius, &Row::w_f, sigma);
  tcestd::est::TransientSlip slip(tcestd::est::TransientSlipParams{sigma});
  double worst = 0.0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    const double tire = radius * r.w_f;
    const double lam = slip.step(static_cast<std::int64_t>(std::llround(r.t_s * 1e9)),
                                 (tire - r.v_est) / tire, r.v_est);
    // r - v/w = r lambda: the regressor is the radius times the transient slip.
    worst = std::max(worst, std::fabs(l[k].slip - radius * lam));
  }
  REQUIRE(worst < 1e-12);
  // sigma 0: the rows' own values.
  const std::vector<Lagged> l0 = lagged_regressors(rows, radius, &Row::w_f, 0.0);
  REQUIRE(l0[150].slip == Approx(radius - rows[150].v_est / rows[150].w_f));
  REQUIRE(l0[150].a2 == Approx(rows[150].a * rows[150].a));
  // A new log restarts the lag at the row's own value.
  std::vector<Row> two = launch_rows(100);
  const std::vector<Row> second = launch_rows(100, 1, 5.0);
  two.insert(two.end(), second.begin(), second.end());
  const std::vector<Lagged> lt = lagged_regressors(two, radius, &Row::w_f, sigma);
  REQUIRE(lt[100].slip == Approx(radius - two[100].v_est / two[100].w_f));
  REQUIRE(lt[101].slip != Approx(radius - two[101].v_est / two[101].w_f));
}

TEST_CASE("relaxation length chosen at the profile's minimum, with its standard error",
          "[calibrate][transient]") {
  // A residual profile RSS = n (s0^2 + q (sigma - 0.33)^2): the parabola's vertex is exact.
  const std::size_t n = 5000;
  auto profile = [&](double centre) {
    return [=](double sigma) -> std::optional<std::pair<double, std::size_t>> {
      return std::make_pair(std::sqrt(40.0 * 40.0 + 2.0e4 * (sigma - centre) * (sigma - centre)),
                            n);
    };
  };
  const auto c = choose_relaxation(profile(0.33), 1.0, 4);
  REQUIRE(c);
  REQUIRE(c->sigma_m == Approx(0.33).margin(1e-9));
  REQUIRE(c->rms == Approx(40.0).epsilon(1e-9));
  REQUIRE_FALSE(c->at_grid_end);
  // var = 2 s^2 / RSS'' with RSS'' = 2 n q and s^2 = RSS_min / (n - p - 1).
  const double s2 = 40.0 * 40.0 * double(n) / double(n - 5);
  REQUIRE(c->se_m == Approx(std::sqrt(2.0 * s2 / (2.0 * double(n) * 2.0e4))).epsilon(1e-6));
  // A profile that rises from zero: the quasi-static law, nothing to refine.
  const auto z = choose_relaxation(profile(-0.2), 1.0, 4);
  REQUIRE(z);
  REQUIRE(z->sigma_m == 0.0);
  REQUIRE(z->se_m < 0.0);
  // One still falling at the grid's end.
  const auto e = choose_relaxation(profile(3.0), 1.0, 4);
  REQUIRE(e);
  REQUIRE(e->at_grid_end);
  // Singular everywhere: no choice.
  const auto none = choose_relaxation(
      [](double) -> std::optional<std::pair<double, std::size_t>> { return std::nullopt; }, 1.0, 4);
  REQUIRE_FALSE(none);
}

TEST_CASE("a relaxation length without a curvature at its minimum is refused",
          "[calibrate][transient]") {
  // The profile's minimum at 0.35 m with its right-hand neighbour singular: no parabola, no
  // standard error, so not determined, whatever the residual says.
  const std::size_t n = 5000;
  auto holed = [&](double sigma) -> std::optional<std::pair<double, std::size_t>> {
    if (std::fabs(sigma - 0.40) < 1e-9) return std::nullopt;
    return std::make_pair(std::sqrt(40.0 * 40.0 + 2.0e4 * (sigma - 0.35) * (sigma - 0.35)), n);
  };
  const auto ch = choose_relaxation(holed, 1.0, 4);
  REQUIRE(ch);
  REQUIRE(ch->sigma_m == Approx(0.35));
  REQUIRE(ch->se_m < 0.0);
  tcestd::config::Config c;
  c.pipeline.torque.model = tcestd::est::TorqueModel::kCtm3;
  std::vector<tcestd::daemon::FitResult> fits;
  REQUIRE(accept_relaxation(c, "tires.relaxation_length_front_m", ch, 0.0, fits) == 0.0);
  REQUIRE(fits.size() == 1);
  REQUIRE_FALSE(fits[0].fitted);
  REQUIRE(fits[0].note.find("not determined") != std::string::npos);
  // A determined one is written with its standard error; the EKF-UI holds the configured one.
  fits.clear();
  const auto good = choose_relaxation(
      [&](double sigma) -> std::optional<std::pair<double, std::size_t>> {
        return std::make_pair(std::sqrt(40.0 * 40.0 + 2.0e4 * (sigma - 0.33) * (sigma - 0.33)), n);
      },
      1.0, 4);
  REQUIRE(accept_relaxation(c, "tires.relaxation_length_front_m", good, 0.0, fits) == Approx(0.33));
  REQUIRE(fits.back().fitted);
  REQUIRE(fits.back().se > 0.0);
  c.pipeline.torque.model = tcestd::est::TorqueModel::kEkfUi;
  REQUIRE(accept_relaxation(c, "tires.relaxation_length_front_m", good, 0.2, fits) == 0.2);
  REQUIRE_FALSE(fits.back().fitted);
  REQUIRE(fits.back().note.find("held at 0.2 m") != std::string::npos);
}

TEST_CASE("the relaxation profile compares mean squares and reports the minimum's ticks",
          "[calibrate][transient]") {
  // The RMS least at 0.33 m on fewer ticks the longer sigma: a sum of squares would fall with
  // the ticks and put the minimum further out; the mean square keeps it at 0.33 m.
  auto ticks = [](double sigma) { return std::size_t(5000 - std::lround(3000.0 * sigma)); };
  auto profile = [&](double sigma) -> std::optional<std::pair<double, std::size_t>> {
    return std::make_pair(std::sqrt(40.0 * 40.0 + 2.0e4 * (sigma - 0.33) * (sigma - 0.33)),
                          ticks(sigma));
  };
  const auto c = choose_relaxation(profile, 1.0, 4);
  REQUIRE(c);
  REQUIRE(c->sigma_m == Approx(0.33).margin(1e-9));
  REQUIRE(c->rms == Approx(40.0).epsilon(1e-9));
  REQUIRE(c->n == ticks(0.35));
  REQUIRE(c->rms_at_zero == Approx(std::sqrt(40.0 * 40.0 + 2.0e4 * 0.33 * 0.33)));
}

TEST_CASE("the four-wheel fit runs on a given tick set whatever the replay's speed",
          "[calibrate][transient]") {
  // Two replays whose speeds differ by 0.3 m/s across the fit's 3 m/s selection: on its own
  // selection the faster one has more ticks; on the first one's ticks both have the same.
  auto replay = [](double dv) {
    std::vector<Row> rows(2000);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      Row& r = rows[k];
      const double t = 0.01 * double(k);
      r.t_s = t;
      r.v_est = r.v_ref = 2.0 + 0.005 * double(k) + dv;
      r.a = 0.6 + 0.4 * std::sin(0.7 * t);
      r.w_f = r.v_est / (0.4 * (1.0 - 0.02 - 0.01 * std::sin(1.3 * t)));
      r.w_r = r.v_est / (0.4 * (1.0 - 0.02 - 0.01 * std::cos(0.9 * t)));
      r.t_ref = 200.0 + 100.0 * std::sin(1.3 * t);
      r.t_to = 450.0 + 50.0 * std::cos(0.9 * t);
      r.inputs_ok = r.v_ok = r.t_ok = r.t_to_ok = r.v_est_ok = true;
    }
    return rows;
  };
  tcestd::config::Config c;
  tcestd::daemon::CalibrateOptions opt;
  tcestd::daemon::CalibrateReport out;
  out.rolling_radius_front_m = out.rolling_radius_rear_m = 0.4;
  double a_ref = 0.0;
  FrontResidual zero, own, given;
  fit_four_wheel(c, opt, replay(0.0), out, a_ref, &zero);
  REQUIRE(zero.n > opt.min_ticks);
  REQUIRE(zero.ms_full >= 0.0);
  fit_four_wheel(c, opt, replay(0.3), out, a_ref, &own);
  REQUIRE(own.n > zero.n);
  fit_four_wheel(c, opt, replay(0.3), out, a_ref, &given, &zero.ticks);
  REQUIRE(given.n == zero.n);
  REQUIRE(given.ticks == zero.ticks);
  REQUIRE(given.ms_full >= 0.0);
}
