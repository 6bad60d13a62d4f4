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
  void on_tick(const est::Outputs&, const std::array<can::Frame, kOutputFrameCount>&) override {}
  void set_log(std::size_t k) { log_ = k; }

 private:
  std::vector<Row>& rows_;
  const Reference* v_;
  const Reference* t_;
  std::size_t log_ = 0;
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
  for (const Row& r : rows) {
    if (!r.inputs_ok || !r.v_ok || r.v_ref < opt.min_speed_mps ||
        std::fabs(r.a) > opt.steady_accel_mps2)
      continue;
    sfv += r.v_ref * r.w_f;
    sff += r.w_f * r.w_f;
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
  if (n_steady >= opt.min_ticks && sff > 0 && srr > 0) {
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
  for (const auto& [section, fits] : sections) {
    std::string indent;
    std::size_t pos = 0;
    for (;;) {
      const std::size_t dot = section.find('.', pos);
      frag += indent +
              section.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos) + ":\n";
      indent += "  ";
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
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
