#include "tcestd/daemon/calibrate.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/log_reader.hpp"
#include "tcestd/estimators/torque/tire_radius.hpp"

namespace tcestd::daemon {
namespace {

using est::Role;

// One tick of a log, with the reference values current at it.
struct Row {
  std::size_t log = 0;
  double t_s = 0.0;
  double w_f = 0.0, w_r = 0.0, a = 0.0;
  bool inputs_ok = false;
  double v_ref = 0.0, t_ref = 0.0;
  bool v_ok = false, t_ok = false;
  double t_to = 0.0;  ///< transmission output torque as the ECM reports it (unscaled)
  bool t_to_ok = false;
  double v_est = 0.0;  ///< the pipeline's vehicle speed (4.11)
  bool v_est_ok = false;
};

struct Reference {
  config::SignalSource src;
  double value = 0.0;
  std::int64_t time_ns = 0;
  bool received = false;

  bool fresh(std::int64_t now) const {
    const std::int64_t timeout = src.timeout_ns > 0 ? src.timeout_ns : 500'000'000;
    return received && now - time_ns <= timeout;
  }
};

std::optional<Reference> resolve(const config::Config& c, const std::string& spec,
                                 std::string& error) {
  const auto dot = spec.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == spec.size()) {
    error = "reference '" + spec + "': expected MESSAGE.SIGNAL";
    return std::nullopt;
  }
  std::string why;
  auto src = config::find_dbc_signal(c, spec.substr(0, dot), spec.substr(dot + 1), why);
  if (!src) {
    error = "reference '" + spec + "': " + why;
    return std::nullopt;
  }
  return Reference{*src};
}

class Collector final : public TickSink {
 public:
  Collector(std::vector<Row>& rows, const Reference* v, const Reference* t)
      : rows_(rows), v_(v), t_(t) {}
  void on_snapshot(const est::Snapshot& s) override {
    Row r;
    r.log = log_;
    r.t_s = double(s.time_ns) * 1e-9;
    r.w_f = 0.5 * (s[Role::kWheelSpeedFl].value + s[Role::kWheelSpeedFr].value);
    r.w_r = 0.5 * (s[Role::kWheelSpeedRl].value + s[Role::kWheelSpeedRr].value);
    r.a = s[Role::kAccelX].value;
    r.inputs_ok = s[Role::kWheelSpeedFl].valid && s[Role::kWheelSpeedFr].valid &&
                  s[Role::kWheelSpeedRl].valid && s[Role::kWheelSpeedRr].valid &&
                  s[Role::kAccelX].valid;
    if (v_) {
      r.v_ok = v_->fresh(s.time_ns);
      r.v_ref = v_->value;
    }
    if (t_) {
      r.t_ok = t_->fresh(s.time_ns);
      r.t_ref = t_->value;
    }
    rows_.push_back(r);
  }
  void on_tick(const est::Outputs& o, const OutputFrameSet&) override {
    if (rows_.empty()) return;
    Row& r = rows_.back();
    r.t_to_ok = std::isfinite(o.t_to_nm);
    r.t_to = r.t_to_ok ? o.t_to_nm / scale_ : 0.0;
    r.v_est_ok = std::isfinite(o.v_mps);
    r.v_est = r.v_est_ok ? o.v_mps : 0.0;
  }
  void set_log(std::size_t k) { log_ = k; }
  void set_torque_scale(double s) { scale_ = s; }

 private:
  std::vector<Row>& rows_;
  const Reference* v_;
  const Reference* t_;
  std::size_t log_ = 0;
  double scale_ = 1.0;
};

void feed(Reference* ref, const can::Frame& f, std::int64_t t) {
  if (!ref || f.id != ref->src.id || f.extended != ref->src.extended) return;
  const auto v = can::decode(ref->src.layout, f.data.data(), f.len);
  if (!v) return;
  ref->value = *v * ref->src.si_scale + ref->src.si_offset;
  ref->time_ns = t;
  ref->received = true;
}

// Ordinary least squares through the normal equations (at most four unknowns, well scaled
// by construction); returns the estimate, the residual RMS and each estimate's standard
// error, or nothing when the normal matrix is singular.
template <int N>
struct Ls {
  Eigen::Matrix<double, N, N> ata = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, 1> aty = Eigen::Matrix<double, N, 1>::Zero();
  double yty = 0.0;
  std::size_t n = 0;
  void add(const Eigen::Matrix<double, N, 1>& x, double y) {
    ata += x * x.transpose();
    aty += x * y;
    yty += y * y;
    ++n;
  }
  struct Solution {
    Eigen::Matrix<double, N, 1> theta;
    Eigen::Matrix<double, N, 1> se;
    double rms = 0.0;
    double condition = 0.0;
  };
  std::optional<Solution> solve() const {
    if (n <= static_cast<std::size_t>(N)) return std::nullopt;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(ata);
    const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
    if (!(lo > 0.0)) return std::nullopt;
    Solution s;
    s.condition = hi / lo;
    const auto ldlt = ata.ldlt();
    s.theta = ldlt.solve(aty);
    const double sse = std::max(0.0, yty - 2.0 * s.theta.dot(aty) + s.theta.dot(ata * s.theta));
    const double sigma2 = sse / double(n - N);
    s.rms = std::sqrt(sse / double(n));
    const Eigen::Matrix<double, N, N> cov = ldlt.solve(Eigen::Matrix<double, N, N>::Identity());
    for (int k = 0; k < N; ++k) s.se(k) = std::sqrt(std::max(0.0, cov(k, k) * sigma2));
    return s;
  }
};

std::string fmt_value(double v) { return fmt::format("{:.6g}", v); }

// Key suffixes of (4.19)'s coefficients with their units, as the loader names them.
constexpr const char* kSuffix[3] = {"1_s4_per_m", "2_s2", "3_m"};


// Central-difference wheel acceleration over +-3 ticks of the same log, or nothing.
std::optional<std::array<double, 2>> wheel_accel(const std::vector<Row>& rows, std::size_t k) {
  if (k < 3 || k + 3 >= rows.size()) return std::nullopt;
  const Row &p = rows[k - 3], &q = rows[k + 3], &r = rows[k];
  if (p.log != r.log || q.log != r.log || !p.inputs_ok || !q.inputs_ok) return std::nullopt;
  const double dt = q.t_s - p.t_s;
  if (!(dt > 0.0)) return std::nullopt;
  return std::array<double, 2>{(q.w_f - p.w_f) / dt, (q.w_r - p.w_r) / dt};
}

// White-noise standard deviation of a sampled signal from its second differences over
// consecutive ticks of one log: var(x[k+1] - 2 x[k] + x[k-1]) = 6 sigma^2 for white noise on
// a signal smooth at the tick scale.
template <class Get, class Use>
std::pair<double, std::size_t> noise_sd(const std::vector<Row>& rows, Get get, Use use) {
  double s2 = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 1; k + 1 < rows.size(); ++k) {
    const Row &p = rows[k - 1], &r = rows[k], &q = rows[k + 1];
    if (p.log != r.log || q.log != r.log || !use(p) || !use(r) || !use(q)) continue;
    const double d2 = get(q) - 2.0 * get(r) + get(p);
    s2 += d2 * d2;
    ++n;
  }
  return {n ? std::sqrt(s2 / (6.0 * double(n))) : 0.0, n};
}

bool determined(double v, double se) { return v > 0.0 && se < 0.2 * v; }

// An ECM torque model more than 15 % off is a fault to report, not a scale to calibrate: a
// fit outside this range says the rear balance misses something (the converter's and the
// engine's inertia in launches, shift torque cuts), not that the ECM is that far off.
constexpr double kScaleLo = 0.85, kScaleHi = 1.15;

// Zero-phase moving average over +-half ticks of one log (offline, so no lag), applied alike
// to every signal of a fit. The slip term r - v/w is a small difference of two measured
// speeds: at 5 m/s a 0.03 m/s reference noise is 4 mm of it, as much as a brisk launch's slip,
// and noise in a regressor biases a least-squares slope towards zero (errors in variables).
std::vector<Row> smoothed(const std::vector<Row>& rows, std::size_t half) {
  std::vector<Row> out = rows;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& c = rows[k];
    if (k < half || k + half >= rows.size() || rows[k - half].log != c.log ||
        rows[k + half].log != c.log) {
      out[k].inputs_ok = false;
      continue;
    }
    Row sum{};
    bool ok = true;
    for (std::size_t i = k - half; i <= k + half; ++i) {
      const Row& r = rows[i];
      ok = ok && r.inputs_ok && r.v_ok && r.t_ok && r.t_to_ok;
      sum.w_f += r.w_f;
      sum.w_r += r.w_r;
      sum.a += r.a;
      sum.v_ref += r.v_ref;
      sum.t_ref += r.t_ref;
      sum.t_to += r.t_to;
    }
    const double n = double(2 * half + 1);
    Row& o = out[k];
    o.inputs_ok = o.inputs_ok && ok;
    o.w_f = sum.w_f / n;
    o.w_r = sum.w_r / n;
    o.a = sum.a / n;
    o.v_ref = sum.v_ref / n;
    o.t_ref = sum.t_ref / n;
    o.t_to = sum.t_to / n;
  }
  return out;
}

// Both axles driven through the transfer case (--driven both), with the front propeller-shaft
// torque T_f measured (a torque sensor, as in 4.4) and the vehicle speed from the reference:
//   front (4.2)-(4.4) at the wheels:  i_fd T_f = J_f w_f-dot + C_f (r_f - v/w_f) - C_f dr_f(a)
//   rear  (5.1) with T_r = s T_to - T_f:
//         i_rd T_f = s i_rd T_to - J_r w_r-dot - C_r (r_r - v/w_r) + C_r dr_r(a)
// where s is the scale of the ECM's torque report. Each axle is one least-squares fit; a
// parameter whose standard error exceeds 20 % of its value (or a non-positive one) is refused,
// and the inertia is then held at its configured value and the rest refitted.
void fit_four_wheel(const config::Config& c, const CalibrateOptions& opt,
                    const std::vector<Row>& raw, CalibrateReport& out) {
  const std::vector<Row> rows = smoothed(raw, opt.smoothing_half_ticks);
  const double ifd = c.pipeline.clutch.front_diff_ratio, ird = c.pipeline.clutch.rear_diff_ratio;
  const double rf = out.rolling_radius_front_m, rr = out.rolling_radius_rear_m;
  std::vector<std::size_t> use;
  double a_lo = 1e9, a_hi = -1e9;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    if (!r.inputs_ok || !r.v_ok || !r.t_ok || !r.t_to_ok || r.v_ref < opt.min_speed_mps ||
        r.a <= opt.accel_threshold_mps2 || !wheel_accel(rows, k))
      continue;
    use.push_back(k);
    a_lo = std::min(a_lo, r.a);
    a_hi = std::max(a_hi, r.a);
  }
  const bool a_excited = use.size() >= opt.min_ticks && a_hi - a_lo >= opt.min_accel_span_mps2;
  if (use.size() < opt.min_ticks) {
    out.fits.push_back({"tires.longitudinal_stiffness_front_n", 0, false,
                        fmt::format("only {} accelerating ticks with the torque reference and "
                                    "T_to, {} needed",
                                    use.size(), opt.min_ticks)});
    return;
  }
  // The front fit needs torque through the clutch: with it open (2WD) T_f is zero throughout
  // and any C_f would be fitted to noise.
  const auto n_torque = std::count_if(use.begin(), use.end(), [&](std::size_t k) {
    return std::fabs(rows[k].t_ref) > opt.free_rolling_torque_nm;
  });
  if (static_cast<std::size_t>(n_torque) < opt.min_ticks) {
    out.fits.push_back({"tires.longitudinal_stiffness_front_n", 0, false,
                        fmt::format("the data do not excite C_f: {} accelerating ticks carry "
                                    "more than {} N*m through the clutch, {} needed",
                                    n_torque, opt.free_rolling_torque_nm, opt.min_ticks)});
    return;
  }
  const std::string span = fmt::format("a_x {:.2f}..{:.2f} m/s^2", a_lo, a_hi);
  struct Axle {
    const char* name;
    char letter;
    double j_cfg;
    double resid_nm = 0.0;  // wheel-torque residual RMS of the accepted fit
    double j = 0.0;
  };
  Axle front{"front", 'f', c.pipeline.ctm1.front_inertia_kgm2};
  Axle rear{"rear", 'r', c.pipeline.ekf.model.rear_inertia_kgm2};

  // Front: theta = [C_f, J_f, C n1, C n2, C n3] (the (4.19) terms only when excited).
  {
    Ls<5> full;
    Ls<2> fixed_j;  // [C_f, C n3] with J_f held and no acceleration terms
    Ls<4> fixed_j_comp;  // [C_f, C n1, C n2, C n3] with J_f held
    for (std::size_t k : use) {
      const Row& r = rows[k];
      const double wd = (*wheel_accel(rows, k))[0];
      const double y = ifd * r.t_ref;
      const double x = rf - r.v_ref / r.w_f;
      Eigen::Matrix<double, 5, 1> v;
      v << x, wd, -r.a * r.a, -r.a, -1.0;
      full.add(v, y);
      fixed_j.add(Eigen::Vector2d(x, -1.0), y - front.j_cfg * wd);
      fixed_j_comp.add(Eigen::Vector4d(x, -r.a * r.a, -r.a, -1.0), y - front.j_cfg * wd);
    }
    const auto sol = full.solve();
    if (a_excited && sol && determined(sol->theta(0), sol->se(0)) &&
        determined(sol->theta(1), sol->se(1))) {
      const double cf = sol->theta(0);
      front.j = sol->theta(1);
      front.resid_nm = sol->rms;
      out.fits.push_back({"tires.longitudinal_stiffness_front_n", cf, true,
                          fmt::format("(4.2)-(4.4) against the shaft torque on {} accelerating "
                                      "ticks, {}, residual {:.1f} N*m RMS at the wheels, "
                                      "standard error {:.2g} N",
                                      full.n, span, sol->rms, sol->se(0))});
      out.fits.push_back({"vehicle.front_inertia_kgm2", front.j, true,
                          fmt::format("jointly with C_f, standard error {:.2g} kg m^2",
                                      sol->se(1))});
      for (int k = 0; k < 3; ++k)
        out.fits.push_back({std::string("estimators.radius_compensation.n_f") + kSuffix[k],
                            sol->theta(k + 2) / cf, true,
                            fmt::format("(4.19) jointly with C_f, {}", span)});
    } else {
      // J_f not determined (or acceleration not spread): hold it, refit.
      front.j = front.j_cfg;
      out.fits.push_back({"vehicle.front_inertia_kgm2", 0, false,
                          sol ? fmt::format("not determined: estimate {:.3g} kg m^2, standard "
                                            "error {:.2g}; held at {}",
                                            sol->theta(1), sol->se(1), front.j_cfg)
                              : std::string("the normal matrix is singular")});
      const auto s4 = fixed_j_comp.solve();
      const auto s2 = fixed_j.solve();
      if (a_excited && s4 && determined(s4->theta(0), s4->se(0))) {
        front.resid_nm = s4->rms;
        out.fits.push_back({"tires.longitudinal_stiffness_front_n", s4->theta(0), true,
                            fmt::format("with J_f held, {} ticks, residual {:.1f} N*m",
                                        fixed_j_comp.n, s4->rms)});
        for (int k = 0; k < 3; ++k)
          out.fits.push_back({std::string("estimators.radius_compensation.n_f") + kSuffix[k],
                              s4->theta(k + 1) / s4->theta(0), true,
                              fmt::format("(4.19) jointly with C_f, {}", span)});
      } else if (s2 && determined(s2->theta(0), s2->se(0))) {
        front.resid_nm = s2->rms;
        out.fits.push_back({"tires.longitudinal_stiffness_front_n", s2->theta(0), true,
                            fmt::format("with J_f held and a radius offset, {} ticks, residual "
                                        "{:.1f} N*m",
                                        fixed_j.n, s2->rms)});
        out.fits.push_back({"estimators.radius_compensation.n_f3_m", s2->theta(1) / s2->theta(0),
                            true, "radius offset while accelerating, jointly with C_f"});
      } else {
        out.fits.push_back({"tires.longitudinal_stiffness_front_n", 0, false,
                            "the data do not excite C_f"});
      }
    }
  }

  // Rear: theta = [s, C_r, J_r, C n1, C n2, C n3].
  {
    Ls<6> full;
    Ls<5> fixed_j;  // J_r held
    for (std::size_t k : use) {
      const Row& r = rows[k];
      const double wd = (*wheel_accel(rows, k))[1];
      const double y = ird * r.t_ref;
      const double x = rr - r.v_ref / r.w_r;
      Eigen::Matrix<double, 6, 1> v;
      v << ird * r.t_to, -x, -wd, r.a * r.a, r.a, 1.0;
      full.add(v, y);
      Eigen::Matrix<double, 5, 1> u;
      u << ird * r.t_to, -x, r.a * r.a, r.a, 1.0;
      fixed_j.add(u, y + rear.j_cfg * wd);
    }
    const auto sol = full.solve();
    const bool scale_ok = [&](const auto& s) {
      return s && s->theta(0) > kScaleLo && s->theta(0) < kScaleHi && s->se(0) < 0.05;
    }(sol);
    auto push_rear = [&](double scale, double scale_se, double cr, double cr_se, double n1,
                         double n2, double n3, double rms, std::size_t n) {
      rear.resid_nm = rms;
      out.fits.push_back({"vehicle.engine_torque_scale", scale, true,
                          fmt::format("T_r = s T_to - T_f through the rear tires, {} "
                                      "accelerating ticks, standard error {:.2g}",
                                      n, scale_se)});
      out.fits.push_back({"tires.longitudinal_stiffness_rear_n", cr, true,
                          fmt::format("(4.2)-(4.4) of the rear axle with T_r = s T_to - T_f, "
                                      "{}, residual {:.1f} N*m RMS at the wheels, standard "
                                      "error {:.2g} N",
                                      span, rms, cr_se)});
      const double nn[3] = {n1, n2, n3};
      for (int k = 0; k < 3; ++k)
        out.fits.push_back({std::string("estimators.radius_compensation.n_r") + kSuffix[k],
                            nn[k], true, fmt::format("(4.19) jointly with C_r, {}", span)});
    };
    if (a_excited && scale_ok && determined(sol->theta(1), sol->se(1)) &&
        determined(sol->theta(2), sol->se(2))) {
      const double cr = sol->theta(1);
      rear.j = sol->theta(2);
      out.fits.push_back({"vehicle.rear_inertia_kgm2", rear.j, true,
                          fmt::format("jointly with C_r, standard error {:.2g} kg m^2",
                                      sol->se(2))});
      push_rear(sol->theta(0), sol->se(0), cr, sol->se(1), sol->theta(3) / cr,
                sol->theta(4) / cr, sol->theta(5) / cr, sol->rms, full.n);
    } else {
      rear.j = rear.j_cfg;
      out.fits.push_back({"vehicle.rear_inertia_kgm2", 0, false,
                          sol ? fmt::format("not determined: estimate {:.3g} kg m^2, standard "
                                            "error {:.2g}; held at {}",
                                            sol->theta(2), sol->se(2), rear.j_cfg)
                              : std::string("the normal matrix is singular")});
      const auto s5 = fixed_j.solve();
      if (a_excited && s5 && s5->theta(0) > kScaleLo && s5->theta(0) < kScaleHi &&
          s5->se(0) < 0.05 && determined(s5->theta(1), s5->se(1))) {
        const double cr = s5->theta(1);
        push_rear(s5->theta(0), s5->se(0), cr, s5->se(1), s5->theta(2) / cr, s5->theta(3) / cr,
                  s5->theta(4) / cr, s5->rms, fixed_j.n);
      } else {
        // Last: no (4.19) terms, a constant radius offset only.
        Ls<3> small;
        for (std::size_t k : use) {
          const Row& r = rows[k];
          const double wd = (*wheel_accel(rows, k))[1];
          small.add(Eigen::Vector3d(ird * r.t_to, -(rr - r.v_ref / r.w_r), 1.0),
                    ird * r.t_ref + rear.j_cfg * wd);
        }
        const auto s3 = small.solve();
        if (s3 && s3->theta(0) > kScaleLo && s3->theta(0) < kScaleHi && s3->se(0) < 0.05 &&
            determined(s3->theta(1), s3->se(1))) {
          push_rear(s3->theta(0), s3->se(0), s3->theta(1), s3->se(1), 0.0, 0.0,
                    s3->theta(2) / s3->theta(1), s3->rms, small.n);
        } else {
          const auto& b = s3;
          out.fits.push_back(
              {"vehicle.engine_torque_scale", 0, false,
               b ? fmt::format("not determined or implausible (outside {}..{}): estimate {:.3g}, "
                               "standard error {:.2g}; held at {}",
                               kScaleLo, kScaleHi, b->theta(0), b->se(0),
                               c.pipeline.driveline.engine_torque_scale)
                 : std::string("the normal matrix is singular")});
          // C_r with the scale held at its configured value.
          const double s0 = c.pipeline.driveline.engine_torque_scale;
          Ls<2> held;
          for (std::size_t k : use) {
            const Row& r = rows[k];
            const double wd = (*wheel_accel(rows, k))[1];
            held.add(Eigen::Vector2d(rr - r.v_ref / r.w_r, -1.0),
                     ird * (s0 * r.t_to - r.t_ref) - rear.j_cfg * wd);
          }
          const auto s2 = held.solve();
          if (s2 && determined(s2->theta(0), s2->se(0))) {
            rear.resid_nm = s2->rms;
            out.fits.push_back(
                {"tires.longitudinal_stiffness_rear_n", s2->theta(0), true,
                 fmt::format("(4.2)-(4.4) of the rear axle with T_r = {} T_to - T_f and J_r "
                             "held, {}, residual {:.1f} N*m RMS at the wheels, standard error "
                             "{:.2g} N",
                             s0, span, s2->rms, s2->se(0))});
            out.fits.push_back({"estimators.radius_compensation.n_r3_m",
                                s2->theta(1) / s2->theta(0), true,
                                "radius offset while accelerating, jointly with C_r"});
          } else {
            out.fits.push_back({"tires.longitudinal_stiffness_rear_n", 0, false,
                                s2 ? fmt::format("the data do not excite C_r: estimate {:.3g} N, "
                                                 "standard error {:.2g}",
                                                 s2->theta(0), s2->se(0))
                                   : std::string("the normal matrix is singular")});
          }
        }
      }
    }
  }

  // EKF-UI noise (5.15) from what the fits leave. Measurement: the wheel-speed noise from
  // second differences; the speed output's error against the reference, less the reference's
  // own noise. Process: the axle's torque residual turned into a speed error per step,
  // T_s * residual / J. The speed state's process noise is not identified here.
  const double ts = c.pipeline.ekf.sample_time_s;
  auto moving = [&](const Row& r) { return r.inputs_ok && r.v_ok && r.v_ref > opt.min_speed_mps; };
  const auto [sd_w, n_w] = noise_sd(raw, [](const Row& r) { return r.w_f; }, moving);
  const auto [sd_g, n_g] = noise_sd(raw, [](const Row& r) { return r.v_ref; }, moving);
  double ev2 = 0.0;
  std::size_t n_v = 0;
  for (std::size_t k : use) {
    if (!raw[k].v_est_ok) continue;
    const double e = raw[k].v_est - raw[k].v_ref;
    ev2 += e * e;
    ++n_v;
  }
  if (n_w >= opt.min_ticks)
    out.fits.push_back({"estimators.ekf_ui.meas_sd_w_f_radps", sd_w, true,
                        fmt::format("white part of the front wheel speed, {} ticks", n_w)});
  if (n_v >= opt.min_ticks && n_g >= opt.min_ticks) {
    const double sd_v = std::sqrt(std::max(ev2 / double(n_v) - sd_g * sd_g, 1e-6));
    out.fits.push_back({"estimators.ekf_ui.meas_sd_v_mps", sd_v, true,
                        fmt::format("speed (4.11) against the reference on {} accelerating "
                                    "ticks, less the reference's own {:.3f} m/s",
                                    n_v, sd_g)});
  }
  if (front.resid_nm > 0.0)
    out.fits.push_back({"estimators.ekf_ui.process_sd_w_f_radps",
                        ts * front.resid_nm / front.j, true,
                        fmt::format("T_s x {:.1f} N*m front residual / J_f", front.resid_nm)});
  if (rear.resid_nm > 0.0)
    out.fits.push_back({"estimators.ekf_ui.process_sd_w_r_radps", ts * rear.resid_nm / rear.j,
                        true,
                        fmt::format("T_s x {:.1f} N*m rear residual / J_r", rear.resid_nm)});
}

}  // namespace

int run_calibrate(const config::Config& c, const CalibrateOptions& opt, CalibrateReport& out,
                  std::string& error) {
  if (opt.speed_ref.empty()) {
    error = "calibrate needs --speed-ref MESSAGE.SIGNAL (the car's own speed)";
    return 1;
  }
  std::optional<Reference> vref = resolve(c, opt.speed_ref, error);
  if (!vref) return 1;
  std::optional<Reference> tref;
  if (!opt.torque_ref.empty()) {
    tref = resolve(c, opt.torque_ref, error);
    if (!tref) return 1;
  }

  std::vector<Row> rows;
  Collector sink(rows, &*vref, tref ? &*tref : nullptr);
  sink.set_torque_scale(c.pipeline.driveline.engine_torque_scale);
  double span = 0.0;
  for (std::size_t k = 0; k < opt.logs.size(); ++k) {
    sink.set_log(k);
    vref->received = false;
    if (tref) tref->received = false;
    Engine engine(c, sink);
    LogReadCounts counts;
    const LogReadOptions ro{opt.logs[k], c.interfaces, false, false};
    Reference* vr = &*vref;
    Reference* tr = tref ? &*tref : nullptr;
    if (read_log(ro, counts, error, [&](const can::Frame& f, std::int64_t t) {
          engine.on_frame(f, t);
          feed(vr, f, t);
          feed(tr, f, t);
        }) != 0)
      return 1;
    span += double(counts.last_ns - counts.first_ns) * 1e-9;
  }
  out.ticks = rows.size();
  out.span_s = span;
  const bool front_driven = opt.driven_front;
  auto w_driven = [&](const Row& r) { return front_driven ? r.w_f : r.w_r; };
  auto w_undriven = [&](const Row& r) { return front_driven ? r.w_r : r.w_f; };
  const std::string dn = front_driven ? "front" : "rear";
  const std::string un = front_driven ? "rear" : "front";

  // 1. Rolling radii: r = sum(v w) / sum(w^2) over near-steady ticks, per axle.
  double sfv = 0, sff = 0, srv = 0, srr = 0, suv = 0, suu = 0;
  std::size_t n_steady = 0;
  const bool linear = c.role(Role::kWheelSpeedFl).source.speed_radius_m > 0.0;
  const double conv_r = c.role(Role::kWheelSpeedFl).source.speed_radius_m;
  std::size_t n_front_free = 0;
  for (const Row& r : rows) {
    if (!r.inputs_ok || !r.v_ok || r.v_ref < opt.min_speed_mps ||
        std::fabs(r.a) > opt.steady_accel_mps2)
      continue;
    // Four-wheel drive: the front axle rolls free only while the clutch passes no torque.
    if (!opt.four_wheel || (r.t_ok && std::fabs(r.t_ref) < opt.free_rolling_torque_nm)) {
      sfv += r.v_ref * r.w_f;
      sff += r.w_f * r.w_f;
      ++n_front_free;
    }
    srv += r.v_ref * r.w_r;
    srr += r.w_r * r.w_r;
    const double u = 0.5 * (r.w_f + r.w_r) * conv_r;  // the car's own mean wheel speed
    suv += r.v_ref * u;
    suu += u * u;
    ++n_steady;
  }
  const est::TireRadius tire(c.pipeline.tire);
  const est::TireRadiusOutput stat = tire.step(est::TireRadiusInput{});
  bool have_radius = false;
  if (n_steady >= opt.min_ticks && n_front_free >= opt.min_ticks && sff > 0 && srr > 0) {
    have_radius = true;
    out.rolling_radius_front_m = sfv / sff;
    out.rolling_radius_rear_m = srv / srr;
    double e2 = 0.0;
    for (const Row& r : rows) {
      if (!r.inputs_ok || !r.v_ok || r.v_ref < opt.min_speed_mps ||
          std::fabs(r.a) > opt.steady_accel_mps2)
        continue;
      const double ru = front_driven ? out.rolling_radius_rear_m : out.rolling_radius_front_m;
      const double e = (ru * w_undriven(r) - r.v_ref) / r.v_ref;
      e2 += e * e;
    }
    out.radius_residual_pct = 100.0 * std::sqrt(e2 / double(n_steady));
    if (linear && suu > 0) out.speed_ref_over_wheel_speed = suv / suu;
    // (4.12): the configured tire model gives r_e = r_w - z/3; the undeformed radius that
    // makes it equal the measured rolling radius at the nominal pressure.
    const std::string note = fmt::format(
        "rolling radius {{:.5f}} m from {} near-steady ticks, "
        "residual {:.3f} % RMS",
        n_steady, out.radius_residual_pct);
    out.fits.push_back({"tires.undeformed_radius_front_m",
                        out.rolling_radius_front_m + stat.deflection_front_m / 3.0, true,
                        fmt::format(fmt::runtime(note), out.rolling_radius_front_m)});
    out.fits.push_back({"tires.undeformed_radius_rear_m",
                        out.rolling_radius_rear_m + stat.deflection_rear_m / 3.0, true,
                        fmt::format(fmt::runtime(note), out.rolling_radius_rear_m)});
  } else {
    out.fits.push_back(
        {"tires.undeformed_radius_front_m", 0, false,
         fmt::format("needs {} ticks above {} m/s with |a_x| < {} m/s^2; the "
                     "data have {}",
                     opt.min_ticks, opt.min_speed_mps, opt.steady_accel_mps2, n_steady)});
  }
  const double r_u =
      have_radius ? (front_driven ? out.rolling_radius_rear_m : out.rolling_radius_front_m) : 0.0;
  const double r_d =
      have_radius ? (front_driven ? out.rolling_radius_front_m : out.rolling_radius_rear_m) : 0.0;

  // Accelerating ticks, (4.18): the compensation applies only there.
  std::vector<const Row*> acc;
  double a_lo = 1e9, a_hi = -1e9;
  for (const Row& r : rows) {
    if (!r.inputs_ok || !r.v_ok || r.v_ref < opt.min_speed_mps || r.a <= opt.accel_threshold_mps2)
      continue;
    acc.push_back(&r);
    a_lo = std::min(a_lo, r.a);
    a_hi = std::max(a_hi, r.a);
  }
  const bool a_excited = acc.size() >= opt.min_ticks && a_hi - a_lo >= opt.min_accel_span_mps2;
  const std::string a_why =
      acc.size() < opt.min_ticks
          ? fmt::format("only {} accelerating ticks (a_x > {} m/s^2), {} needed", acc.size(),
                        opt.accel_threshold_mps2, opt.min_ticks)
          : fmt::format(
                "accelerating ticks span a_x {:.2f}..{:.2f} m/s^2, a spread of {} m/s^2 "
                "is needed to identify the quadratic term",
                a_lo, a_hi, opt.min_accel_span_mps2);

  if (opt.four_wheel) {
    if (!tref || opt.torque_at_wheels) {
      error = "calibrate --driven both needs --torque-ref at the front shaft (--torque-at shaft)";
      return 1;
    }
    if (have_radius) fit_four_wheel(c, opt, rows, out);
    else out.fits.push_back({"tires.longitudinal_stiffness_front_n", 0, false,
                             "needs the rolling radius first"});
  } else {
  // 2. Undriven-axle compensation (4.19), (4.31): a free-rolling axle's apparent radius
  // v_ref / w changes with acceleration only through its load, so dr = r - v_ref / w.
  const std::string ukey = std::string("estimators.radius_compensation.n_") + un[0];
  if (have_radius && a_excited) {
    Ls<3> ls;
    for (const Row* r : acc) {
      const double dr = r_u - r->v_ref / w_undriven(*r);
      ls.add(Eigen::Vector3d(r->a * r->a, r->a, 1.0), dr);
    }
    if (const auto sol = ls.solve()) {
      for (int k = 0; k < 3; ++k)
        out.fits.push_back({ukey + kSuffix[k], sol->theta(k), true,
                            fmt::format("(4.19) on {} accelerating ticks, a_x {:.2f}..{:.2f} "
                                        "m/s^2, residual {:.3f} mm RMS, standard error {:.2g}",
                                        ls.n, a_lo, a_hi, sol->rms * 1e3, sol->se(k))});
    }
  } else {
    out.fits.push_back(
        {ukey + "1..3", 0, false,
         have_radius ? "the data do not excite them: " + a_why : "needs the rolling radius first"});
  }

  // 3. Driven-axle tire stiffness C and compensation: from the torque reference through
  // (4.2)-(4.4), T_w - J w-dot = C (r - v / w) - C dr(a), with v from the free-rolling axle;
  // without one, from the force balance (4.9).
  const std::string ckey = "tires.longitudinal_stiffness_" + dn + "_n";
  const std::string dkey = std::string("estimators.radius_compensation.n_") + dn[0];
  if (!have_radius) {
    out.fits.push_back({ckey, 0, false, "needs the rolling radius first"});
  } else if (tref) {
    const double j = c.pipeline.ctm1.front_inertia_kgm2;
    const double ratio =
        front_driven ? c.pipeline.clutch.front_diff_ratio : c.pipeline.clutch.rear_diff_ratio;
    Ls<4> full;
    Ls<1> conly;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row& r = rows[k];
      if (!r.inputs_ok || !r.v_ok || !r.t_ok || r.v_ref < opt.min_speed_mps ||
          r.a <= opt.accel_threshold_mps2 || k < 3 || k + 3 >= rows.size())
        continue;
      const Row& p = rows[k - 3];
      const Row& q = rows[k + 3];
      if (p.log != r.log || q.log != r.log || !p.inputs_ok || !q.inputs_ok) continue;
      const double wdot = (w_driven(q) - w_driven(p)) / (q.t_s - p.t_s);
      const double t_w = opt.torque_at_wheels ? r.t_ref : r.t_ref * ratio;
      const double y = t_w - j * wdot;  // (4.2) at the wheels: J_f w-dot + F r
      const double v = r_u * w_undriven(r);
      const double x0 = r_d - v / w_driven(r);
      full.add(Eigen::Vector4d(x0, -r.a * r.a, -r.a, -1.0), y);
      conly.add(Eigen::Matrix<double, 1, 1>(x0), y);
    }
    // The (4.19) compensation and the stiffness trade against each other (a radius offset
    // looks like a stiffness change), so they are fitted jointly; when acceleration does not
    // excite the compensation, C is fitted alone and the compensation refused.
    const auto sol = full.solve();
    const auto sol_c = conly.solve();
    const bool joint_ok =
        a_excited && sol && sol->theta(0) > 0.0 && sol->se(0) < 0.2 * sol->theta(0);
    if (joint_ok) {
      out.fits.push_back({ckey, sol->theta(0), true,
                          fmt::format("jointly with (4.19) from (4.2)-(4.4) against {} on {} "
                                      "accelerating ticks, residual {:.1f} N*m RMS (C alone: "
                                      "{:.4g} N, {:.1f} N*m)",
                                      opt.torque_ref, full.n, sol->rms,
                                      sol_c ? sol_c->theta(0) : 0.0, sol_c ? sol_c->rms : 0.0)});
      for (int k = 0; k < 3; ++k)
        out.fits.push_back({dkey + kSuffix[k], sol->theta(k + 1) / sol->theta(0), true,
                            fmt::format("(4.19) jointly with C, a_x {:.2f}..{:.2f} m/s^2", a_lo,
                                        a_hi)});
    } else if (sol_c && sol_c->theta(0) > 0.0 && sol_c->se(0) < 0.2 * sol_c->theta(0)) {
      out.fits.push_back({ckey, sol_c->theta(0), true,
                          fmt::format("from (4.2)-(4.4) against {} on {} accelerating ticks, "
                                      "residual {:.1f} N*m RMS, standard error {:.2g} N",
                                      opt.torque_ref, conly.n, sol_c->rms, sol_c->se(0))});
      out.fits.push_back({dkey + "1..3", 0, false,
                          a_excited ? "C is not determined jointly with them"
                                    : "the data do not excite them: " + a_why});
    } else {
      out.fits.push_back({ckey, 0, false,
                          sol_c ? fmt::format("the data do not excite C: estimate {:.3g} N with "
                                              "standard error {:.2g} N over {} ticks",
                                              sol_c->theta(0), sol_c->se(0), conly.n)
                                : fmt::format("too few accelerating ticks with the torque "
                                              "reference ({})",
                                              conly.n)});
      out.fits.push_back({dkey + "1..3", 0, false, "needs C"});
    }
  } else {
    const auto& sp = c.pipeline.speed;
    Ls<1> ls;
    for (const Row* r : acc) {
      const double v = r_u * w_undriven(*r);
      const double force =
          sp.mass_kg * r->a + 0.5 * sp.drag_product_kg_per_m * v * v +
          (sp.rolling_a + sp.rolling_b_s2_per_m2 * v * v) * sp.mass_kg * sp.gravity_mps2;
      ls.add(Eigen::Matrix<double, 1, 1>((r_d - v / w_driven(*r)) / r_d), force);
    }
    const auto sol = ls.solve();
    if (sol && sol->theta(0) > 0.0 && sol->se(0) < 0.2 * sol->theta(0) && a_excited) {
      out.fits.push_back({ckey, sol->theta(0), true,
                          fmt::format("from the force balance (4.9) on {} accelerating ticks, "
                                      "residual {:.0f} N RMS",
                                      ls.n, sol->rms)});
    } else {
      out.fits.push_back({ckey, 0, false, "the data do not excite C: " + a_why});
    }
  }

  }  // two-axle-driven or single-axle

  // The fragment: fitted keys grouped by section, refusals as comments.
  std::string frag = fmt::format("# tcestd calibrate: {} log(s), {} ticks, {:.1f} s of data\n",
                                 opt.logs.size(), out.ticks, out.span_s);
  if (out.speed_ref_over_wheel_speed > 0.0)
    frag += fmt::format("# {} reads {:+.2f} % against the mean wheel speed the car sends\n",
                        opt.speed_ref, 100.0 * (out.speed_ref_over_wheel_speed - 1.0));
  std::map<std::string, std::vector<const FitResult*>> sections;
  for (const FitResult& f : out.fits) {
    if (!f.fitted) continue;
    sections[f.key.substr(0, f.key.rfind('.'))].push_back(&f);
  }
  std::vector<std::string> open;  // the section path written last (sections come sorted)
  for (const auto& [section, fits] : sections) {
    std::vector<std::string> path;
    for (std::size_t pos = 0;;) {
      const std::size_t dot = section.find('.', pos);
      path.push_back(section.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos));
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
    std::size_t same = 0;
    while (same < path.size() && same < open.size() && path[same] == open[same]) ++same;
    std::string indent(2 * same, ' ');
    for (std::size_t i = same; i < path.size(); ++i) {
      frag += indent + path[i] + ":\n";
      indent += "  ";
    }
    open = path;
    for (const FitResult* f : fits)
      frag += indent + f->key.substr(f->key.rfind('.') + 1) + ": " + fmt_value(f->value) + "   # " +
              f->note + "\n";
  }
  for (const FitResult& f : out.fits)
    if (!f.fitted) frag += "# not fitted: " + f.key + ": " + f.note + "\n";
  out.fragment = std::move(frag);
  return 0;
}

}  // namespace tcestd::daemon
