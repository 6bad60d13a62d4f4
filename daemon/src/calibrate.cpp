#include "tcestd/daemon/calibrate.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/log_reader.hpp"
#include "tcestd/estimators/torque/ctm1.hpp"
#include "tcestd/estimators/torque/tire_radius.hpp"

namespace tcestd::daemon {
namespace {

using est::Role;

// One tick of a log, with the reference values current at it and what the pipeline made of
// it with the configuration of the pass that collected it.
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
  /// Axle accelerations as the replay filters them: CTM-1's w-dot of (4.2) (backward
  /// difference through its first-order low-pass, ctm1.accel_filter_tau_s), per axle.
  double wd_f = 0.0, wd_r = 0.0;
  double t_f = 0.0;  ///< the T_f the pipeline publishes
  bool t_f_ok = false;
  double t_f_sd = 0.0;  ///< its published standard deviation (0 when there is none)
  bool scored = false;  ///< accelerating with the clutch engaged, v >= 1 m/s: the (4.30) window
  bool held = false;    ///< held back from the fits for the validation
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
  Collector(std::vector<Row>& rows, const Reference* v, const Reference* t,
            const est::Ctm1Params& filter)
      : rows_(rows), v_(v), t_(t), accel_f_(filter), accel_r_(filter) {}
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
    // The derivative filter of (4.2) run as the pipeline runs it (with an open clutch the
    // step gives w-dot and no torque).
    const bool wheels_ok = r.inputs_ok && std::isfinite(r.w_f) && std::isfinite(r.w_r);
    r.wd_f = accel_f_.step({s.time_ns, r.w_f, 1.0, 0.0, 0.0, wheels_ok, est::ClutchState::kOpen})
                 .w_f_dot_radps2;
    r.wd_r = accel_r_.step({s.time_ns, r.w_r, 1.0, 0.0, 0.0, wheels_ok, est::ClutchState::kOpen})
                 .w_f_dot_radps2;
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
    // (4.11) at the wheel speeds' time, as the torque models take it: the published speed
    // less its prediction over the wheel speeds' delay (VehicleSpeedParams::wheel_speed_lag_s).
    r.v_est = r.v_est_ok ? o.v_mps - lag_s_ * r.a : 0.0;
    r.t_f_ok = std::isfinite(o.t_f_nm);
    r.t_f = r.t_f_ok ? o.t_f_nm : 0.0;
    r.t_f_sd = r.t_f_ok && std::isfinite(o.t_f_sd_nm) ? o.t_f_sd_nm : 0.0;
    const bool engaged =
        o.clutch_state == est::ClutchState::kOvertaken || o.clutch_state == est::ClutchState::kSlip;
    r.scored = o.accelerating && engaged && r.v_est_ok && o.v_mps >= 1.0;
  }
  void set_log(std::size_t k) {
    log_ = k;
    accel_f_.reset();
    accel_r_.reset();
  }
  void set_torque_scale(double s) { scale_ = s; }
  void set_wheel_speed_lag(double s) { lag_s_ = s; }

 private:
  std::vector<Row>& rows_;
  const Reference* v_;
  const Reference* t_;
  est::Ctm1Torque accel_f_, accel_r_;
  std::size_t log_ = 0;
  double scale_ = 1.0;
  double lag_s_ = 0.0;
};

void feed(Reference* ref, const can::Frame& f, std::int64_t t) {
  if (!ref || f.id != ref->src.id || f.extended != ref->src.extended) return;
  const auto v = can::decode(ref->src.layout, f.data.data(), f.len);
  if (!v) return;
  ref->value = *v * ref->src.si_scale + ref->src.si_offset;
  ref->time_ns = t;
  ref->received = true;
}

// A log read once into memory: every pass replays it (a log on standard input cannot be
// read twice).
struct TimedFrame {
  can::Frame frame;
  std::int64_t time_ns = 0;
};
struct LogData {
  std::vector<TimedFrame> frames;
  double span_s = 0.0;
};

// One replay of the logs through the engine with configuration `cc`, as `tcestd replay`
// runs it, collecting a Row per tick.
void collect(const config::Config& cc, const std::vector<LogData>& logs, Reference* vref,
             Reference* tref, std::vector<Row>& rows) {
  rows.clear();
  Collector sink(rows, vref, tref, cc.pipeline.ctm1);
  sink.set_torque_scale(cc.pipeline.driveline.engine_torque_scale);
  sink.set_wheel_speed_lag(cc.pipeline.speed.wheel_speed_lag_s);
  for (std::size_t k = 0; k < logs.size(); ++k) {
    sink.set_log(k);
    vref->received = false;
    if (tref) tref->received = false;
    Engine engine(cc, sink);
    for (const TimedFrame& f : logs[k].frames) {
      engine.on_frame(f.frame, f.time_ns);
      feed(vref, f.frame, f.time_ns);
      feed(tref, f.frame, f.time_ns);
    }
  }
}

// Ordinary least squares through the normal equations (at most six unknowns, well scaled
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

std::string fmt_value(double v) {
  return fmt::format("{:.6g}", v);
}

// Key suffixes of (4.19)'s coefficients with their units, as the loader names them.
constexpr const char* kSuffix[3] = {"1_s4_per_m", "2_s2", "3_m"};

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

bool determined(double v, double se) {
  return v > 0.0 && se < 0.2 * v;
}

// ---- Plausibility (docs/torque.md, calibration: why each range) ----

// The value a key has in the configuration given with -c (the design value), and the range a
// fitted value must fall in. Ranges relative to the design value come from the physics and
// the drawing tolerances of the part; they are not tuned on any vehicle.
struct Plausible {
  double design = 0.0;
  double lo = 0.0, hi = 0.0;
};

std::optional<Plausible> plausible(const config::Config& c, const std::string& key) {
  const est::PipelineParams& p = c.pipeline;
  auto rel = [](double d, double lo, double hi) { return Plausible{d, lo * d, hi * d}; };
  // A tire's rolling radius: manufacturing tolerance and the inflation range about 1.5 %,
  // tread wear up to 2 %; 4 % either way is a different tire size.
  if (key == "tires.undeformed_radius_front_m")
    return rel(p.tire.undeformed_radius_front_m, 0.96, 1.04);
  if (key == "tires.undeformed_radius_rear_m")
    return rel(p.tire.undeformed_radius_rear_m, 0.96, 1.04);
  // Slip stiffness follows load, pressure, wear, temperature and surface; for one tire size
  // it stays within a factor of two of its nominal value.
  if (key == "tires.longitudinal_stiffness_front_n") return rel(p.ctm1.stiffness_front_n, 0.5, 2.0);
  if (key == "tires.longitudinal_stiffness_rear_n")
    return rel(p.ekf.model.stiffness_rear_n, 0.5, 2.0);
  if (key == "tires.speed_stiffness_front_n") return rel(p.speed.stiffness_front_n, 0.5, 2.0);
  if (key == "tires.speed_stiffness_rear_n") return rel(p.speed.stiffness_rear_n, 0.5, 2.0);
  // An ABS speed's delay: half its measuring window (10-40 ms), its filter and the bus; a
  // wheel speed more than 100 ms old is a fault, not a delay to predict over.
  if (key == "estimators.vehicle_speed.wheel_speed_lag_s")
    return Plausible{p.speed.wheel_speed_lag_s, 0.0, 0.1};
  // An axle's inertia is the sum of drawn parts (wheels, tires, discs, shafts, differential
  // referred to the wheel); a tire or wheel size change moves it by tens of percent, never
  // by a factor of two.
  if (key == "vehicle.front_inertia_kgm2") return rel(p.ctm1.front_inertia_kgm2, 0.5, 2.0);
  if (key == "vehicle.rear_inertia_kgm2") return rel(p.ekf.model.rear_inertia_kgm2, 0.5, 2.0);
  // An ECM torque model more than 15 % off is a fault to report, not a scale to calibrate: a
  // fit outside says the rear balance misses something (the converter's and the engine's
  // inertia in launches, shift torque cuts), not that the ECM is that far off.
  if (key == "vehicle.engine_torque_scale")
    return Plausible{p.driveline.engine_torque_scale, 0.85, 1.15};
  // Noise: the design values are 5.5.1's initial tuning, not a property of a part, so only
  // the range applies. A wheel-speed sensor noisier than 0.5 rad/s (0.2 m/s at the tire) is
  // broken, one below 1e-4 rad/s is below any CAN scaling; a speed noise outside 1 mm/s..0.5
  // m/s likewise; a process noise above 5 rad/s per step is a wheel the model does not
  // describe at all.
  if (key == "estimators.ekf_ui.meas_sd_w_f_radps")
    return Plausible{p.ekf.meas_sd_w_f_radps, 1e-4, 0.5};
  if (key == "estimators.ekf_ui.meas_sd_v_mps") return Plausible{p.ekf.meas_sd_v_mps, 1e-3, 0.5};
  if (key == "estimators.ekf_ui.process_sd_w_f_radps")
    return Plausible{p.ekf.process_sd_w_f_radps, 1e-4, 5.0};
  if (key == "estimators.ekf_ui.process_sd_w_r_radps")
    return Plausible{p.ekf.process_sd_w_r_radps, 1e-4, 5.0};
  return std::nullopt;
}

// (4.19): the radius change the compensation makes may not exceed the one of the axle's whole
// static load, z_0/3 by (4.12) with the configured tire model at its nominal pressure: a load
// transfer that large would lift the axle off or double its load. It is checked at the 95th
// percentile of the fitted ticks' acceleration (the largest a_x of a drive is a spike, where
// (4.19)'s quadratic is extrapolated).
double max_radius_change_m(const config::Config& c, char axle) {
  const est::TireRadiusOutput s = est::TireRadius(c.pipeline.tire).step(est::TireRadiusInput{});
  return (axle == 'f' ? s.deflection_front_m : s.deflection_rear_m) / 3.0;
}

std::string range_text(const Plausible& r) {
  return fmt::format("design {}, plausible {}..{}", fmt_value(r.design), fmt_value(r.lo),
                     fmt_value(r.hi));
}
std::string se_text(double se) {
  return se >= 0.0 ? fmt::format("standard error {:.2g}", se)
                   : std::string("standard error not estimated");
}

// Empty when `v` (standard error `se`) is a value to accept for `key`; else why not.
std::string implausible(const config::Config& c, const std::string& key, double v, double se) {
  const auto r = plausible(c, key);
  if (!r) return {};
  if (std::isfinite(v) && v >= r->lo && v <= r->hi) return {};
  return fmt::format("fitted {}, {}, {}: outside the plausible range, held at the design value",
                     fmt_value(v), se_text(se), range_text(*r));
}

// Empty when (4.19)'s coefficients `n` of an axle make a plausible radius change over
// 0..a_ref (see max_radius_change_m); else why not, with the design values' change.
std::string compensation_why(const config::Config& c, char axle, const double (&n)[3],
                             double a_ref) {
  const est::RadiusCompensationParams& d = c.pipeline.radius_comp;
  const double dn[3] = {axle == 'f' ? d.n_f1_s4_per_m : d.n_r1_s4_per_m,
                        axle == 'f' ? d.n_f2_s2 : d.n_r2_s2, axle == 'f' ? d.n_f3_m : d.n_r3_m};
  double worst = 0.0, at = 0.0;
  const double top = std::max(a_ref, 0.0);
  for (int i = 0; i <= 20; ++i) {
    const double a = top * i / 20.0;
    const double dr = n[0] * a * a + n[1] * a + n[2];
    if (!(std::fabs(dr) <= std::fabs(worst))) {
      worst = dr;
      at = a;
    }
  }
  const double bound = max_radius_change_m(c, axle);
  if (std::fabs(worst) <= bound) return {};
  return fmt::format(
      "the fitted (4.19) changes the radius by {:.2f} mm at a_x {:.2f} m/s^2 "
      "(design {:.2f} mm), plausible -{:.2f}..{:.2f} mm (the static deflection's "
      "z_0/3, 4.12)",
      worst * 1e3, at, (dn[0] * at * at + dn[1] * at + dn[2]) * 1e3, bound * 1e3, bound * 1e3);
}

// Set a fitted key in a configuration, with every copy the loader makes of it
// (config/src/loader.cpp, share_parameters), so that a replay runs with it.
void apply(config::Config& c, const std::string& key, double v) {
  est::PipelineParams& p = c.pipeline;
  if (key == "tires.undeformed_radius_front_m")
    p.tire.undeformed_radius_front_m = v;
  else if (key == "tires.undeformed_radius_rear_m")
    p.tire.undeformed_radius_rear_m = v;
  // The speed (4.11) follows the torque pair unless it has a pair of its own, as the loader
  // reads them (a pair of its own differs from the torque pair, or is applied after it).
  else if (key == "tires.longitudinal_stiffness_front_n") {
    if (p.speed.stiffness_front_n == p.ctm1.stiffness_front_n) p.speed.stiffness_front_n = v;
    p.ctm1.stiffness_front_n = p.ekf.model.stiffness_front_n = v;
  } else if (key == "tires.longitudinal_stiffness_rear_n") {
    if (p.speed.stiffness_rear_n == p.ekf.model.stiffness_rear_n) p.speed.stiffness_rear_n = v;
    p.ekf.model.stiffness_rear_n = v;
  } else if (key == "tires.speed_stiffness_front_n")
    p.speed.stiffness_front_n = v;
  else if (key == "tires.speed_stiffness_rear_n")
    p.speed.stiffness_rear_n = v;
  else if (key == "estimators.vehicle_speed.wheel_speed_lag_s")
    p.speed.wheel_speed_lag_s = v;
  else if (key == "vehicle.front_inertia_kgm2")
    p.ctm1.front_inertia_kgm2 = p.ekf.model.front_inertia_kgm2 = v;
  else if (key == "vehicle.rear_inertia_kgm2")
    p.ekf.model.rear_inertia_kgm2 = v;
  else if (key == "vehicle.engine_torque_scale")
    p.driveline.engine_torque_scale = v;
  else if (key == "estimators.radius_compensation.n_f1_s4_per_m")
    p.radius_comp.n_f1_s4_per_m = v;
  else if (key == "estimators.radius_compensation.n_f2_s2")
    p.radius_comp.n_f2_s2 = v;
  else if (key == "estimators.radius_compensation.n_f3_m")
    p.radius_comp.n_f3_m = v;
  else if (key == "estimators.radius_compensation.n_r1_s4_per_m")
    p.radius_comp.n_r1_s4_per_m = v;
  else if (key == "estimators.radius_compensation.n_r2_s2")
    p.radius_comp.n_r2_s2 = v;
  else if (key == "estimators.radius_compensation.n_r3_m")
    p.radius_comp.n_r3_m = v;
  else if (key == "estimators.ekf_ui.meas_sd_w_f_radps")
    p.ekf.meas_sd_w_f_radps = v;
  else if (key == "estimators.ekf_ui.meas_sd_v_mps")
    p.ekf.meas_sd_v_mps = v;
  else if (key == "estimators.ekf_ui.process_sd_w_f_radps")
    p.ekf.process_sd_w_f_radps = v;
  else if (key == "estimators.ekf_ui.process_sd_w_r_radps")
    p.ekf.process_sd_w_r_radps = v;
  else if (key == "estimators.ekf_ui.process_sd_t_f_nm")
    p.ekf.process_sd_t_f_nm = v;
  else if (key == "estimators.ekf_ui.process_sd_v_mps")
    p.ekf.process_sd_v_mps = v;
  else if (key == "estimators.ekf_ui.sd_model_error_rel")
    p.ekf.sd_model_error_rel = v;
  else if (key == "estimators.ekf_ui.input_model")
    p.ekf.input_model =
        v > 0.5 ? est::EkfInputModel::kRandomWalk : est::EkfInputModel::kUnknownInput;
}

bool speed_pair_key(const std::string& key) {
  return key.rfind("tires.speed_stiffness", 0) == 0;
}

config::Config with_fits(const config::Config& c, const std::vector<FitResult>& fits) {
  config::Config out = c;
  // The speed pair last, so that it stays the speed's whatever the torque pair is.
  for (const FitResult& f : fits)
    if (f.fitted && !speed_pair_key(f.key)) apply(out, f.key, f.value);
  for (const FitResult& f : fits)
    if (f.fitted && speed_pair_key(f.key)) apply(out, f.key, f.value);
  return out;
}

// Zero-phase moving average over +-half ticks of one log (offline, so no lag), applied alike
// to every signal of a fit. The slip term r - v/w is a small difference of two measured
// speeds, and noise in a regressor biases a least-squares slope towards zero (errors in
// variables). Averaging both sides alike keeps any lag between them: a lag of the replay's
// signals stays in the fit as it stays in the published T_f.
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
      ok = ok && r.inputs_ok && r.v_ok && r.t_ok && r.t_to_ok && r.v_est_ok;
      sum.w_f += r.w_f;
      sum.w_r += r.w_r;
      sum.a += r.a;
      sum.v_ref += r.v_ref;
      sum.t_ref += r.t_ref;
      sum.t_to += r.t_to;
      sum.v_est += r.v_est;
      sum.wd_f += r.wd_f;
      sum.wd_r += r.wd_r;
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
    o.v_est = sum.v_est / n;
    o.wd_f = sum.wd_f / n;
    o.wd_r = sum.wd_r / n;
  }
  return out;
}

// The speed pair of (4.10)-(4.11) and the wheel speeds' delay, from the reference speed.
// (4.11) with both stiffnesses scaled by lambda reads v = A - B / lambda per tick (A the
// speed at zero force, B its slip correction; exact but for the drag's q v^2, which the
// solve of (4.11) takes at v), so two replays, at the configuration's pair (v1) and at twice
// it (v2), give B = 2 (v2 - v1) and A = 2 v2 - v1. The reference, current where the wheel
// speeds are delta old, is then linear in the unknowns:
//   v_ref = A - B mu + delta a_x,   mu = 1 / lambda.
// The slip correction B grows with v (slip ratio times speed) where the delay's error delta
// a_x does not, so the two are told apart by drives that accelerate at more than one speed.
// A scale alone would absorb the delay (it lowers v in every acceleration, as more slip
// would) and is not fitted.
void fit_speed_pair(const config::Config& c, const CalibrateOptions& opt,
                    const std::vector<Row>& v1, const std::vector<Row>& v2,
                    std::vector<FitResult>& fits) {
  const est::VehicleSpeedParams& sp = c.pipeline.speed;
  const std::string kf = "tires.speed_stiffness_front_n", kr = "tires.speed_stiffness_rear_n",
                    kl = "estimators.vehicle_speed.wheel_speed_lag_s";
  auto use = [&](const Row& a, const Row& b) {
    return a.inputs_ok && a.v_ok && a.v_est_ok && b.v_est_ok && a.v_ref >= opt.min_speed_mps;
  };
  // A (the speed at zero force) and B (its slip correction) of a tick from its two replays.
  struct AB {
    double a, b;
  };
  auto ab = [](const Row& v_1, const Row& v_2) {
    return AB{2.0 * v_2.v_est - v_1.v_est, 2.0 * (v_2.v_est - v_1.v_est)};
  };
  Ls<2> ls;
  Ls<1> at_bound;  // the delay held at its bound 0
  double b_lo = 0.0, b_hi = 0.0;
  for (std::size_t k = 0; k < v1.size(); ++k) {
    const Row &a = v1[k], &b = v2[k];
    if (a.held || !use(a, b)) continue;
    const auto [aa, bb] = ab(a, b);
    ls.add(Eigen::Vector2d(-bb, a.a), a.v_ref - aa);
    at_bound.add(Eigen::Matrix<double, 1, 1>(-bb), a.v_ref - aa);
    b_lo = std::min(b_lo, bb);
    b_hi = std::max(b_hi, bb);
  }
  auto sol = ls.solve();
  // A delay below zero (the wheel speeds ahead of the reference) is no delay: the fit is
  // projected onto its bound, the delay 0 and the scale alone.
  bool bounded = false;
  if (sol && sol->theta(1) < 0.0) {
    if (const auto one = at_bound.solve()) {
      sol->theta = Eigen::Vector2d(one->theta(0), 0.0);
      sol->se = Eigen::Vector2d(one->se(0), 0.0);
      bounded = true;
    }
  }
  auto refuse = [&](const std::string& why) {
    fits.push_back({kf, 0, false, why});
    fits.push_back({kr, 0, false, why});
    fits.push_back({kl, 0, false, why});
  };
  if (ls.n < opt.min_ticks || !sol) {
    refuse(
        fmt::format("the speed pair needs {} ticks above {} m/s with the reference speed; "
                    "the data have {}{}",
                    opt.min_ticks, opt.min_speed_mps, ls.n, sol ? "" : " (singular)"));
    return;
  }
  const double mu = sol->theta(0), se_mu = sol->se(0);
  const double delta = sol->theta(1), se_delta = sol->se(1);
  if (!(mu > 0.0) || !determined(mu, se_mu)) {
    refuse(
        fmt::format("not determined: 1/lambda {:.4g}, {} (slip corrections {:.3f}..{:.3f} "
                    "m/s)",
                    mu, se_text(se_mu), b_lo, b_hi));
    return;
  }
  const double lambda = 1.0 / mu, se_lambda = se_mu / (mu * mu);
  // Held back: the reference speed's error with the fitted values and with the design values.
  double e_fit = 0.0, e_design = 0.0, e_in = 0.0;
  std::size_t n_held = 0;
  for (std::size_t k = 0; k < v1.size(); ++k) {
    const Row &a = v1[k], &b = v2[k];
    if (!use(a, b)) continue;
    const auto [aa, bb] = ab(a, b);
    const double e = aa - bb * mu + delta * a.a - a.v_ref;
    if (!a.held) {
      e_in += e * e;
      continue;
    }
    e_fit += e * e;
    e_design += std::pow(a.v_est + sp.wheel_speed_lag_s * a.a - a.v_ref, 2);
    ++n_held;
  }
  const std::string held =
      n_held ? fmt::format(
                   "; held back: speed error {:.4f} m/s RMS with it, {:.4f} with the "
                   "design values, on {} ticks",
                   std::sqrt(e_fit / double(n_held)), std::sqrt(e_design / double(n_held)), n_held)
             : std::string("; nothing held back");
  const std::string how = fmt::format(
      "(4.11) against the reference speed on {} ticks: lambda {:.4f} ({}) on the pair {} / {} N "
      "with a delay {:.1f} ms ({}), residual {:.4f} m/s RMS{}",
      ls.n, lambda, se_text(se_lambda), fmt_value(sp.stiffness_front_n),
      fmt_value(sp.stiffness_rear_n), delta * 1e3, se_text(se_delta),
      std::sqrt(e_in / double(ls.n)), held);
  if (n_held && e_fit > e_design) {
    refuse("fitted " + how +
           ", refused: the held-back speed error is above the design "
           "values'");
    return;
  }
  fits.push_back({kf, lambda * sp.stiffness_front_n, true, how, se_lambda * sp.stiffness_front_n});
  fits.push_back({kr, lambda * sp.stiffness_rear_n, true, "lambda times the design rear value",
                  se_lambda * sp.stiffness_rear_n});
  fits.push_back({kl, delta, true,
                  bounded ? std::string("the wheel speeds' delay, at its bound 0 (the fit "
                                        "free gives a negative one)")
                          : std::string("the wheel speeds' delay behind the reference speed, "
                                        "fitted with the speed pair"),
                  bounded ? -1.0 : se_delta});
}

// Both axles driven through the transfer case (--driven both), with the front propeller-shaft
// torque T_f measured (a torque sensor, as in 4.4). The fits minimise the error of the T_f the
// replay publishes: the slip term takes the pipeline's vehicle speed (4.11) from the ABS wheel
// speeds and the wheel accelerations as the replay filters them (Row), never the reference
// speed, so that a lag of the wheel speeds is in the fit where it is in the replay and no
// parameter absorbs it:
//   front (4.2)-(4.4) at the wheels:  i_fd T_f - J_f w_f-dot = C_f (r_f - v/w_f) - C_f dr_f(a)
//   rear  (5.1) with T_r = s T_to - T_f:
//         i_rd T_f + J_r w_r-dot = s i_rd T_to - C_r (r_r - v/w_r) + C_r dr_r(a)
// where s is the scale of the ECM's torque report. The inertias are held at their design
// values (the configuration's); a fit with them free is run only as a check and reported.
// A value not determined (standard error above 20 %) or outside its plausible range is
// refused with the reason and a smaller model refitted.
void fit_four_wheel(const config::Config& c, const CalibrateOptions& opt,
                    const std::vector<Row>& raw, CalibrateReport& out, double& a_ref_out) {
  const std::vector<Row> rows = smoothed(raw, opt.smoothing_half_ticks);
  // The wheels get eta i_d T of a shaft torque T, and carry the rolling moments when (4.7)
  // acts at the wheels (docs/torque.md "Losses at the wheels"); both 1 and 0 in the text.
  const est::ekf_ui::ModelParams& mp = c.pipeline.ekf.model;
  const double ifd = c.pipeline.clutch.front_diff_ratio * mp.front_diff_efficiency;
  const double ird = c.pipeline.clutch.rear_diff_ratio * mp.rear_diff_efficiency;
  const double rf = out.rolling_radius_front_m, rr = out.rolling_radius_rear_m;
  auto roll_f = [&](const Row& r) {
    return (mp.front_rolling_a_n + mp.front_rolling_b_n_s2_per_m2 * r.v_est * r.v_est) * rf;
  };
  auto roll_r = [&](const Row& r) {
    return (mp.rear_rolling_a_n + mp.rear_rolling_b_n_s2_per_m2 * r.v_est * r.v_est) * rr;
  };
  std::vector<std::size_t> use;
  double a_lo = 1e9, a_hi = -1e9;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    if (r.held || !r.inputs_ok || !r.v_ok || !r.t_ok || !r.t_to_ok || !r.v_est_ok ||
        r.v_est < opt.min_speed_mps || r.a <= opt.accel_threshold_mps2)
      continue;
    use.push_back(k);
    a_lo = std::min(a_lo, r.a);
    a_hi = std::max(a_hi, r.a);
  }
  // The acceleration (4.19) is checked at (max_radius_change_m): the 95th percentile.
  std::vector<double> accels;
  for (std::size_t k : use) accels.push_back(rows[k].a);
  std::sort(accels.begin(), accels.end());
  const double a_ref = accels.empty() ? 0.0 : accels[accels.size() * 95 / 100];
  a_ref_out = a_ref;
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
    double j_cfg;
    double resid_nm = 0.0;  // wheel-torque residual RMS of the accepted fit
  };
  Axle front{c.pipeline.ctm1.front_inertia_kgm2};
  Axle rear{c.pipeline.ekf.model.rear_inertia_kgm2};
  // The inertia check: held, with the free fit's estimate against the range.
  auto inertia_note = [&](const std::string& key, const char* with, const auto& sol, int idx) {
    const Plausible r = *plausible(c, key);
    if (!sol)
      return fmt::format(
          "held at the design value {} kg m^2; the fit with it free is "
          "singular",
          fmt_value(r.design));
    const double j = sol->theta(idx), se = sol->se(idx);
    const bool in = j >= r.lo && j <= r.hi;
    return fmt::format(
        "held at the design value {} kg m^2; with it free jointly with {} the "
        "fit gives {:.3g} kg m^2, {}, plausible {}..{}{}",
        fmt_value(r.design), with, j, se_text(se), fmt_value(r.lo), fmt_value(r.hi),
        in ? ""
           : ": outside it, so a free inertia would absorb what (4.2) "
             "lacks at the design value (a sensor lag is one such term)");
  };
  // Accept a fitted stiffness: determined and plausible; else the reason.
  auto stiffness_why = [&](const std::string& key, double v, double se) -> std::string {
    if (!determined(v, se))
      return fmt::format("not determined: estimate {:.4g} N, {}", v, se_text(se));
    return implausible(c, key, v, se);
  };

  // Front: theta = [C_f, C n1, C n2, C n3] with J_f held; [C_f, J_f, ...] only as the check.
  {
    const std::string ckey = "tires.longitudinal_stiffness_front_n";
    Ls<5> free_j;
    Ls<2> fixed_j;       // [C_f, C n3] with J_f held and no acceleration terms
    Ls<4> fixed_j_comp;  // [C_f, C n1, C n2, C n3] with J_f held
    for (std::size_t k : use) {
      const Row& r = rows[k];
      const double wd = r.wd_f;
      const double y = ifd * r.t_ref - roll_f(r);
      const double x = rf - r.v_est / r.w_f;
      Eigen::Matrix<double, 5, 1> v;
      v << x, wd, -r.a * r.a, -r.a, -1.0;
      free_j.add(v, y);
      fixed_j.add(Eigen::Vector2d(x, -1.0), y - front.j_cfg * wd);
      fixed_j_comp.add(Eigen::Vector4d(x, -r.a * r.a, -r.a, -1.0), y - front.j_cfg * wd);
    }
    const auto sj = free_j.solve();
    out.fits.push_back({"vehicle.front_inertia_kgm2", 0, false,
                        inertia_note("vehicle.front_inertia_kgm2", "C_f and (4.19)", sj, 1),
                        sj ? sj->se(1) : -1.0});
    const auto s4 = fixed_j_comp.solve();
    const auto s2 = fixed_j.solve();
    std::string why4 = !a_excited ? std::string("the accelerations do not excite (4.19)")
                       : !s4      ? std::string("the normal matrix is singular")
                                  : stiffness_why(ckey, s4->theta(0), s4->se(0));
    if (why4.empty()) {
      const double n[3] = {s4->theta(1) / s4->theta(0), s4->theta(2) / s4->theta(0),
                           s4->theta(3) / s4->theta(0)};
      why4 = compensation_why(c, 'f', n, a_ref);
    }
    if (why4.empty()) {
      const double cf = s4->theta(0);
      front.resid_nm = s4->rms;
      out.fits.push_back({ckey, cf, true,
                          fmt::format("(4.2)-(4.4) with J_f held, v (4.11) from the wheel "
                                      "speeds, against the shaft torque on {} accelerating "
                                      "ticks, {}, residual {:.1f} N*m RMS at the wheels, "
                                      "standard error {:.2g} N",
                                      fixed_j_comp.n, span, s4->rms, s4->se(0)),
                          s4->se(0)});
      for (int k = 0; k < 3; ++k)
        out.fits.push_back({std::string("estimators.radius_compensation.n_f") + kSuffix[k],
                            s4->theta(k + 1) / cf, true,
                            fmt::format("(4.19) jointly with C_f, {}", span), s4->se(k + 1) / cf});
    } else {
      const std::string why2 =
          s2 ? stiffness_why(ckey, s2->theta(0), s2->se(0)) : std::string("singular");
      if (why2.empty()) {
        front.resid_nm = s2->rms;
        out.fits.push_back({ckey, s2->theta(0), true,
                            fmt::format("with J_f held and a radius offset, v (4.11) from the "
                                        "wheel speeds, {} ticks, residual {:.1f} N*m (with "
                                        "(4.19): {})",
                                        fixed_j.n, s2->rms, why4),
                            s2->se(0)});
        out.fits.push_back({"estimators.radius_compensation.n_f3_m", s2->theta(1) / s2->theta(0),
                            true, "radius offset while accelerating, jointly with C_f",
                            s2->se(1) / s2->theta(0)});
      } else {
        out.fits.push_back(
            {ckey, 0, false,
             fmt::format("with (4.19): {}; with a radius offset only: {}", why4, why2),
             s2 ? s2->se(0) : -1.0});
      }
    }
  }

  // Rear: theta = [s, C_r, C n1, C n2, C n3] with J_r held; with J_r free only as the check.
  {
    const std::string ckey = "tires.longitudinal_stiffness_rear_n";
    const double s0 = c.pipeline.driveline.engine_torque_scale;
    Ls<6> free_j;
    Ls<5> fixed_j;
    Ls<3> small;  // [s, C_r, C n3]
    Ls<2> held;   // [C_r, C n3] with s held
    for (std::size_t k : use) {
      const Row& r = rows[k];
      const double wd = r.wd_r;
      const double y = ird * r.t_ref + roll_r(r);
      const double x = rr - r.v_est / r.w_r;
      Eigen::Matrix<double, 6, 1> v;
      v << ird * r.t_to, -x, -wd, r.a * r.a, r.a, 1.0;
      free_j.add(v, y);
      Eigen::Matrix<double, 5, 1> u;
      u << ird * r.t_to, -x, r.a * r.a, r.a, 1.0;
      fixed_j.add(u, y + rear.j_cfg * wd);
      small.add(Eigen::Vector3d(ird * r.t_to, -x, 1.0), y + rear.j_cfg * wd);
      held.add(Eigen::Vector2d(x, -1.0),
               ird * (s0 * r.t_to - r.t_ref) - rear.j_cfg * wd - roll_r(r));
    }
    const auto sj = free_j.solve();
    out.fits.push_back({"vehicle.rear_inertia_kgm2", 0, false,
                        inertia_note("vehicle.rear_inertia_kgm2", "s, C_r and (4.19)", sj, 2),
                        sj ? sj->se(2) : -1.0});
    auto scale_why = [&](const auto& s) -> std::string {
      if (!s) return "the normal matrix is singular";
      const double v = s->theta(0), se = s->se(0);
      if (!(se < 0.05)) return fmt::format("not determined: estimate {:.3g}, {}", v, se_text(se));
      return implausible(c, "vehicle.engine_torque_scale", v, se);
    };
    auto push_rear = [&](double scale, double scale_se, double cr, double cr_se,
                         const double(&nn)[3], const double(&nn_se)[3], double rms, std::size_t n,
                         bool all_n) {
      rear.resid_nm = rms;
      out.fits.push_back({"vehicle.engine_torque_scale", scale, true,
                          fmt::format("T_r = s T_to - T_f through the rear tires, {} "
                                      "accelerating ticks, standard error {:.2g}",
                                      n, scale_se),
                          scale_se});
      out.fits.push_back({ckey, cr, true,
                          fmt::format("(4.2)-(4.4) of the rear axle with T_r = s T_to - T_f "
                                      "and J_r held, v (4.11) from the wheel speeds, {}, "
                                      "residual {:.1f} N*m RMS at the wheels, standard error "
                                      "{:.2g} N",
                                      span, rms, cr_se),
                          cr_se});
      for (int k = all_n ? 0 : 2; k < 3; ++k)
        out.fits.push_back({std::string("estimators.radius_compensation.n_r") + kSuffix[k], nn[k],
                            true, fmt::format("(4.19) jointly with C_r, {}", span), nn_se[k]});
    };
    const auto s5 = fixed_j.solve();
    std::string why5 =
        !a_excited ? std::string("the accelerations do not excite (4.19)") : scale_why(s5);
    if (why5.empty()) why5 = stiffness_why(ckey, s5->theta(1), s5->se(1));
    if (why5.empty()) {
      const double n[3] = {s5->theta(2) / s5->theta(1), s5->theta(3) / s5->theta(1),
                           s5->theta(4) / s5->theta(1)};
      why5 = compensation_why(c, 'r', n, a_ref);
    }
    if (why5.empty()) {
      const double cr = s5->theta(1);
      push_rear(s5->theta(0), s5->se(0), cr, s5->se(1),
                {s5->theta(2) / cr, s5->theta(3) / cr, s5->theta(4) / cr},
                {s5->se(2) / cr, s5->se(3) / cr, s5->se(4) / cr}, s5->rms, fixed_j.n, true);
    } else {
      const auto s3 = small.solve();
      std::string why3 = scale_why(s3);
      if (why3.empty()) why3 = stiffness_why(ckey, s3->theta(1), s3->se(1));
      if (why3.empty()) {
        const double cr = s3->theta(1);
        push_rear(s3->theta(0), s3->se(0), cr, s3->se(1), {0.0, 0.0, s3->theta(2) / cr},
                  {0.0, 0.0, s3->se(2) / cr}, s3->rms, small.n, false);
      } else {
        out.fits.push_back({"vehicle.engine_torque_scale", 0, false,
                            fmt::format("with (4.19): {}; with a radius offset only: {}; held "
                                        "at {}",
                                        why5, why3, fmt_value(s0)),
                            s3 ? s3->se(0) : -1.0});
        // C_r with the scale held at its configured value.
        const auto s2 = held.solve();
        const std::string why2 =
            s2 ? stiffness_why(ckey, s2->theta(0), s2->se(0)) : std::string("singular");
        if (why2.empty()) {
          rear.resid_nm = s2->rms;
          out.fits.push_back(
              {ckey, s2->theta(0), true,
               fmt::format("(4.2)-(4.4) of the rear axle with T_r = {} T_to - T_f and J_r "
                           "held, v (4.11) from the wheel speeds, {}, residual {:.1f} N*m RMS "
                           "at the wheels, standard error {:.2g} N",
                           s0, span, s2->rms, s2->se(0)),
               s2->se(0)});
          out.fits.push_back({"estimators.radius_compensation.n_r3_m", s2->theta(1) / s2->theta(0),
                              true, "radius offset while accelerating, jointly with C_r",
                              s2->se(1) / s2->theta(0)});
        } else {
          out.fits.push_back(
              {ckey, 0, false, "with the scale held: " + why2, s2 ? s2->se(0) : -1.0});
        }
      }
    }
  }

  // EKF-UI noise (5.15) from what the fits leave. Measurement: the wheel-speed noise from
  // second differences; the speed output's error against the reference, less the reference's
  // own noise. Process: the axle's torque residual turned into a speed error per step,
  // T_s * residual / J. The speed state's process noise is not identified here.
  const double ts = c.pipeline.ekf.sample_time_s;
  auto moving = [&](const Row& r) {
    return !r.held && r.inputs_ok && r.v_ok && r.v_ref > opt.min_speed_mps;
  };
  const auto [sd_w, n_w] = noise_sd(
      raw, [](const Row& r) { return r.w_f; }, moving);
  const auto [sd_g, n_g] = noise_sd(
      raw, [](const Row& r) { return r.v_ref; }, moving);
  double ev2 = 0.0;
  std::size_t n_v = 0;
  for (std::size_t k : use) {
    if (!raw[k].v_est_ok || !raw[k].v_ok) continue;
    const double e = raw[k].v_est - raw[k].v_ref;
    ev2 += e * e;
    ++n_v;
  }
  if (n_w >= opt.min_ticks)
    out.fits.push_back({"estimators.ekf_ui.meas_sd_w_f_radps", sd_w, true,
                        fmt::format("white part of the front wheel speed, {} ticks", n_w),
                        sd_w / std::sqrt(2.0 * double(n_w))});
  if (n_v >= opt.min_ticks && n_g >= opt.min_ticks) {
    const double sd_v = std::sqrt(std::max(ev2 / double(n_v) - sd_g * sd_g, 1e-6));
    out.fits.push_back({"estimators.ekf_ui.meas_sd_v_mps", sd_v, true,
                        fmt::format("speed (4.11) against the reference on {} accelerating "
                                    "ticks, less the reference's own {:.3f} m/s",
                                    n_v, sd_g),
                        sd_v / std::sqrt(2.0 * double(n_v))});
  }
  if (front.resid_nm > 0.0)
    out.fits.push_back({"estimators.ekf_ui.process_sd_w_f_radps", ts * front.resid_nm / front.j_cfg,
                        true,
                        fmt::format("T_s x {:.1f} N*m front residual / J_f", front.resid_nm)});
  if (rear.resid_nm > 0.0)
    out.fits.push_back({"estimators.ekf_ui.process_sd_w_r_radps", ts * rear.resid_nm / rear.j_cfg,
                        true, fmt::format("T_s x {:.1f} N*m rear residual / J_r", rear.resid_nm)});
}

// The published T_f against the torque reference over the (4.30) window: every scored tick
// for the RMS error, those with |T_ref| >= 20 N m for the relative one (a near-zero
// denominator), as tools/compare-truth scores it.
TorqueScore score(const std::vector<Row>& rows, bool held) {
  TorqueScore s;
  double e2 = 0.0, rel2 = 0.0;
  std::size_t n_rel = 0;
  for (const Row& r : rows) {
    if (r.held != held || !r.scored || !r.t_ok || !r.t_f_ok) continue;
    const double e = r.t_f - r.t_ref;
    e2 += e * e;
    ++s.ticks;
    if (std::fabs(r.t_ref) >= 20.0) {
      rel2 += (e / r.t_ref) * (e / r.t_ref);
      ++n_rel;
    }
  }
  if (s.ticks) s.rms_nm = std::sqrt(e2 / double(s.ticks));
  if (n_rel) s.rmse_pct = 100.0 * std::sqrt(rel2 / double(n_rel));
  return s;
}

// The 95th percentile of a_x over the ticks score() scores (held back or fitted): how far the
// held-back ticks reach beyond the accelerations the fits saw ((4.19) is a quadratic in a_x,
// extrapolated there).
double scored_accel_p95(const std::vector<Row>& rows, bool held) {
  std::vector<double> a;
  for (const Row& r : rows)
    if (r.held == held && r.scored && r.t_ok && r.t_f_ok) a.push_back(r.a);
  if (a.empty()) return 0.0;
  std::sort(a.begin(), a.end());
  return a[a.size() * 95 / 100];
}

std::string score_text(const TorqueScore& s) {
  return fmt::format("{:.1f} N*m RMS, {:.2f} % (4.30) on {} ticks", s.rms_nm, s.rmse_pct, s.ticks);
}

// Every fitted value against its plausible range (plausible()); (4.19)'s three coefficients
// of an axle together, by the radius change they make over the fitted accelerations. A
// refused stiffness takes its (4.19) terms with it (they are fitted as C n, divided by C).
void vet(const config::Config& c, double a_ref, std::vector<FitResult>& fits) {
  for (FitResult& f : fits) {
    if (!f.fitted) continue;
    const std::string why = implausible(c, f.key, f.value, f.se);
    if (!why.empty()) {
      f.fitted = false;
      f.note = why + " (" + f.note + ")";
    }
  }
  // The speed pair and the delay are one fit: one refused, all three go.
  const auto joint = [](const std::string& k) {
    return speed_pair_key(k) || k == "estimators.vehicle_speed.wheel_speed_lag_s";
  };
  const auto refused = std::find_if(fits.begin(), fits.end(),
                                    [&](const FitResult& f) { return joint(f.key) && !f.fitted; });
  if (refused != fits.end()) {
    const std::string why = "fitted jointly with " + refused->key + ", which is refused";
    for (FitResult& f : fits)
      if (f.fitted && joint(f.key)) {
        f.fitted = false;
        f.note = fmt::format("fitted {}, {}: {}", fmt_value(f.value), se_text(f.se), why);
      }
  }
  for (const char axle : {'f', 'r'}) {
    const std::string prefix = std::string("estimators.radius_compensation.n_") + axle;
    const std::string ckey =
        std::string("tires.longitudinal_stiffness_") + (axle == 'f' ? "front" : "rear") + "_n";
    double n[3] = {0, 0, 0};
    bool any = false, c_refused = false;
    for (const FitResult& f : fits) {
      if (f.key == ckey && !f.fitted) c_refused = true;
      for (int k = 0; k < 3; ++k)
        if (f.fitted && f.key == prefix + kSuffix[k]) {
          n[k] = f.value;
          any = true;
        }
    }
    if (!any) continue;
    const std::string why = c_refused ? "fitted jointly with " + ckey + ", which is refused"
                                      : compensation_why(c, axle, n, a_ref);
    if (why.empty()) continue;
    for (FitResult& f : fits)
      if (f.fitted && f.key.rfind(prefix, 0) == 0) {
        f.fitted = false;
        f.note = fmt::format("fitted {}, {}: {}", fmt_value(f.value), se_text(f.se), why);
      }
  }
}

}  // namespace

// The EKF-UI's noise, chosen on the calibration ticks against the torque reference (the
// choice tools/tune-ekf-noise makes on a tcsim drive, made here on the user's log): the
// configured input model, and the random walk of docs/torque.md over a grid of its T_f step
// q_T, the speed state's W and the front wheel's W (the value fitted from the residual among
// them). The choice is the smallest T_f error (AMSE, 5.32) among the candidates whose
// published sigma holds 60-76 % of the errors (a consistent sigma; the smallest error when
// none does); then sd_model_error_rel, the relative model error added to that sigma, the
// smallest of 0, 0.01, ... 0.2 that holds 68 % of them. Only the fitted ticks take part; the
// held-back validation judges the choice with the rest of the calibration.
template <class Replay>
bool choose_ekf_noise(const config::Config& cc, Replay replay, std::vector<FitResult>& fits) {
  struct Candidate {
    est::EkfInputModel model;
    double q_t, sd_v, sd_w;
    double rms = 0.0, cover = 0.0;
    std::size_t n = 0;
  };
  const est::EkfUiParams& e = cc.pipeline.ekf;
  std::vector<Candidate> cands{
      {e.input_model, e.process_sd_t_f_nm, e.process_sd_v_mps, e.process_sd_w_f_radps}};
  for (double q : {1.0, 2.0, 5.0, 10.0, 20.0})
    for (double sv : {0.0005, 0.002, 0.005})
      for (double sw : {0.003, 0.03, e.process_sd_w_f_radps})
        cands.push_back({est::EkfInputModel::kRandomWalk, q, sv, sw});
  std::vector<Row> rows;
  auto configured = [&](const Candidate& k) {
    config::Config t = cc;
    t.pipeline.ekf.input_model = k.model;
    t.pipeline.ekf.process_sd_t_f_nm = k.q_t;
    t.pipeline.ekf.process_sd_v_mps = k.sd_v;
    t.pipeline.ekf.process_sd_w_f_radps = k.sd_w;
    t.pipeline.ekf.sd_model_error_rel = 0.0;
    return t;
  };
  auto errors = [](const std::vector<Row>& rs, auto each) {
    for (const Row& r : rs)
      if (!r.held && r.scored && r.t_ok && r.t_f_ok) each(r, r.t_f - r.t_ref);
  };
  for (Candidate& k : cands) {
    if (!replay(configured(k), rows)) return false;
    double e2 = 0.0;
    std::size_t in = 0;
    errors(rows, [&](const Row& r, double err) {
      e2 += err * err;
      in += std::fabs(err) <= r.t_f_sd;
      ++k.n;
    });
    if (k.n) {
      k.rms = std::sqrt(e2 / double(k.n));
      k.cover = double(in) / double(k.n);
    }
  }
  const Candidate* best = nullptr;
  for (bool consistent : {true, false}) {
    for (const Candidate& k : cands)
      if (k.n && (!consistent || (k.cover >= 0.60 && k.cover <= 0.76)) &&
          (!best || k.rms < best->rms))
        best = &k;
    if (best) break;
  }
  if (!best) return true;  // no scored tick: the fits' noise stays
  if (!replay(configured(*best), rows)) return false;
  double rel = 0.0, cover = 0.0;
  for (int step = 0; step <= 20; ++step) {
    rel = 0.01 * step;
    std::size_t in = 0, n = 0;
    errors(rows, [&](const Row& r, double err) {
      in += std::fabs(err) <= std::hypot(r.t_f_sd, rel * r.t_f);
      ++n;
    });
    cover = n ? double(in) / double(n) : 0.0;
    if (cover >= 0.68) break;
  }
  const bool walk = best->model == est::EkfInputModel::kRandomWalk;
  const std::string how = fmt::format(
      "chosen on {} fitted ticks among {} candidates: T_f error {:.1f} N*m RMS, {:.0f} % of "
      "the errors within the sigma (the configured noise: {:.1f} N*m, {:.0f} %)",
      best->n, cands.size(), best->rms, 100.0 * best->cover, cands[0].rms, 100.0 * cands[0].cover);
  auto put = [&](const std::string& key, double v, const std::string& note,
                 const std::string& text = "") {
    auto f =
        std::find_if(fits.begin(), fits.end(), [&](const FitResult& x) { return x.key == key; });
    FitResult r{key, v, true, note, -1.0, text};
    if (f != fits.end())
      *f = r;
    else
      fits.push_back(r);
  };
  put("estimators.ekf_ui.input_model", walk ? 1.0 : 0.0, how,
      walk ? "random_walk" : "unknown_input");
  if (walk) put("estimators.ekf_ui.process_sd_t_f_nm", best->q_t, "with the input model");
  put("estimators.ekf_ui.process_sd_v_mps", best->sd_v, "with the input model");
  const auto fitted_w = std::find_if(fits.begin(), fits.end(), [](const FitResult& x) {
    return x.key == "estimators.ekf_ui.process_sd_w_f_radps";
  });
  const std::string w_note =
      fitted_w != fits.end() && fitted_w->fitted && fitted_w->value != best->sd_w
          ? fmt::format("with the input model (from the residual: {})", fmt_value(fitted_w->value))
          : std::string("with the input model");
  put("estimators.ekf_ui.process_sd_w_f_radps", best->sd_w, w_note);
  put("estimators.ekf_ui.sd_model_error_rel", rel,
      fmt::format("{:.0f} % of the fitted ticks' errors within the published sigma",
                  100.0 * cover));
  return true;
}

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
  if (opt.four_wheel && (!tref || opt.torque_at_wheels)) {
    error = "calibrate --driven both needs --torque-ref at the front shaft (--torque-at shaft)";
    return 1;
  }

  // Every log read once; the validation drive (4WD only) after the calibration logs.
  std::vector<std::string> paths = opt.logs;
  const bool validate_log = opt.four_wheel && !opt.validation_log.empty();
  if (validate_log) paths.push_back(opt.validation_log);
  std::vector<LogData> logs(paths.size());
  double span = 0.0;
  for (std::size_t k = 0; k < paths.size(); ++k) {
    LogReadCounts counts;
    const LogReadOptions ro{paths[k], c.interfaces, false, false, {}};
    std::vector<TimedFrame>& frames = logs[k].frames;
    if (read_log(ro, counts, error, [&](const can::Frame& f, std::int64_t t) {
          frames.push_back({f, t});
        }) != 0)
      return 1;
    logs[k].span_s = double(counts.last_ns - counts.first_ns) * 1e-9;
    if (k < opt.logs.size()) span += logs[k].span_s;
  }
  Reference* vr = &*vref;
  Reference* tr = tref ? &*tref : nullptr;
  std::vector<Row> rows;  // the replay with the design values (the configuration given)
  collect(c, logs, vr, tr, rows);
  // Held back: the validation drive, or the last hold_back of the calibration ticks (4WD).
  const std::size_t n_fit_logs = opt.logs.size();
  const std::size_t n_fit_rows = static_cast<std::size_t>(
      std::count_if(rows.begin(), rows.end(), [&](const Row& r) { return r.log < n_fit_logs; }));
  const bool hold = opt.four_wheel && !validate_log && opt.hold_back > 0.0;
  const std::size_t split =
      hold ? n_fit_rows - static_cast<std::size_t>(opt.hold_back * double(n_fit_rows)) : n_fit_rows;
  // Every replay of the same logs has the same ticks (the tick clock does not depend on the
  // estimator parameters), so the held-back ticks are the same indices in each.
  auto mark = [&](std::vector<Row>& rs) {
    for (std::size_t k = 0; k < rs.size(); ++k) rs[k].held = rs[k].log >= n_fit_logs || k >= split;
    return rs.size() == rows.size();
  };
  mark(rows);
  out.ticks = n_fit_rows;
  out.span_s = span;
  const bool front_driven = opt.driven_front;
  auto w_driven = [&](const Row& r) { return front_driven ? r.w_f : r.w_r; };
  auto w_undriven = [&](const Row& r) { return front_driven ? r.w_r : r.w_f; };
  const std::string dn = front_driven ? "front" : "rear";
  const std::string un = front_driven ? "rear" : "front";

  // 1. Rolling radii from the reference speed (the only use of it in the 4WD fits):
  // r = sum(v w) / sum(w^2) over near-steady ticks, per axle.
  double sfv = 0, sff = 0, srv = 0, srr = 0, suv = 0, suu = 0;
  std::size_t n_steady = 0;
  const bool linear = c.role(Role::kWheelSpeedFl).source.speed_radius_m > 0.0;
  const double conv_r = c.role(Role::kWheelSpeedFl).source.speed_radius_m;
  std::size_t n_front_free = 0;
  auto steady = [&](const Row& r) {
    return !r.held && r.inputs_ok && r.v_ok && r.v_ref >= opt.min_speed_mps &&
           std::fabs(r.a) <= opt.steady_accel_mps2;
  };
  auto front_free = [&](const Row& r) {
    // Four-wheel drive: the front axle rolls free only while the clutch passes no torque.
    return !opt.four_wheel || (r.t_ok && std::fabs(r.t_ref) < opt.free_rolling_torque_nm);
  };
  for (const Row& r : rows) {
    if (!steady(r)) continue;
    if (front_free(r)) {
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
    double e2 = 0.0, ef2 = 0.0, er2 = 0.0;
    for (const Row& r : rows) {
      if (!steady(r)) continue;
      const double ru = front_driven ? out.rolling_radius_rear_m : out.rolling_radius_front_m;
      const double e = (ru * w_undriven(r) - r.v_ref) / r.v_ref;
      e2 += e * e;
      if (front_free(r)) ef2 += std::pow(r.v_ref - out.rolling_radius_front_m * r.w_f, 2);
      er2 += std::pow(r.v_ref - out.rolling_radius_rear_m * r.w_r, 2);
    }
    out.radius_residual_pct = 100.0 * std::sqrt(e2 / double(n_steady));
    if (linear && suu > 0) out.speed_ref_over_wheel_speed = suv / suu;
    // Standard error of r = sum(v w)/sum(w^2): sqrt(residual variance / sum(w^2)).
    const double se_f = std::sqrt(ef2 / double(n_front_free - 1) / sff);
    const double se_r = std::sqrt(er2 / double(n_steady - 1) / srr);
    // (4.12): the configured tire model gives r_e = r_w - z/3; the undeformed radius that
    // makes it equal the measured rolling radius at the nominal pressure.
    const std::string note = fmt::format(
        "rolling radius {{:.5f}} m from {} near-steady ticks, "
        "residual {:.3f} % RMS",
        n_steady, out.radius_residual_pct);
    out.fits.push_back({"tires.undeformed_radius_front_m",
                        out.rolling_radius_front_m + stat.deflection_front_m / 3.0, true,
                        fmt::format(fmt::runtime(note), out.rolling_radius_front_m), se_f});
    out.fits.push_back({"tires.undeformed_radius_rear_m",
                        out.rolling_radius_rear_m + stat.deflection_rear_m / 3.0, true,
                        fmt::format(fmt::runtime(note), out.rolling_radius_rear_m), se_r});
    vet(c, 0.0, out.fits);
    for (const FitResult& f : out.fits) have_radius = have_radius && f.fitted;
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
    if (r.held || !r.inputs_ok || !r.v_ok || r.v_ref < opt.min_speed_mps ||
        r.a <= opt.accel_threshold_mps2)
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
    if (!have_radius) {
      out.fits.push_back(
          {"tires.longitudinal_stiffness_front_n", 0, false, "needs the rolling radius first"});
    } else {
      // The torque fits run on the replay's own signal chain: a replay with the fitted radii
      // gives v (4.11) and the compensated radii, the fit on it; a second replay with that
      // fit's values and the fit again, so that the speed the fit saw is the one the replay
      // will compute with the values written.
      std::vector<Row> chain;
      {
        // The speed pair first, on the fitted radii: the torque fits then see the speed the
        // replay computes with it.
        const config::Config c1 = with_fits(c, out.fits);
        config::Config c2 = c1;
        c2.pipeline.speed.stiffness_front_n *= 2.0;
        c2.pipeline.speed.stiffness_rear_n *= 2.0;
        std::vector<Row> v2;
        collect(c1, logs, vr, tr, chain);
        collect(c2, logs, vr, tr, v2);
        if (!mark(chain) || !mark(v2)) {
          error = "calibrate: the replays of the logs differ in their ticks";
          return 1;
        }
        fit_speed_pair(c, opt, chain, v2, out.fits);
        vet(c, 0.0, out.fits);
      }
      const std::vector<FitResult> radii = out.fits;
      config::Config cc = with_fits(c, out.fits);
      double a_ref = 0.0;
      for (int pass = 0; pass < 2; ++pass) {
        collect(cc, logs, vr, tr, chain);
        if (!mark(chain)) {
          error = "calibrate: the replays of the logs differ in their ticks";
          return 1;
        }
        out.fits = radii;
        fit_four_wheel(c, opt, chain, out, a_ref);
        vet(c, a_ref, out.fits);
        cc = with_fits(c, out.fits);
      }
      if (c.pipeline.torque.model == est::TorqueModel::kEkfUi) {
        auto replay = [&](const config::Config& k, std::vector<Row>& rs) {
          collect(k, logs, vr, tr, rs);
          return mark(rs);
        };
        if (!choose_ekf_noise(cc, replay, out.fits)) {
          error = "calibrate: the replays of the logs differ in their ticks";
          return 1;
        }
        cc = with_fits(c, out.fits);
      }
      // Held-back validation: the published T_f with the values written and with the design
      // values, on the ticks no fit saw.
      Validation& v = out.validation;
      if (!hold && !validate_log) {
        v.note = "none (--hold-back 0)";
      } else {
        collect(cc, logs, vr, tr, chain);
        if (!mark(chain)) {
          error = "calibrate: the replays of the logs differ in their ticks";
          return 1;
        }
        double t0 = 0.0;  // the start of the log the held-back ticks are in
        for (const Row& r : rows)
          if (split < rows.size() && r.log == rows[split].log) {
            t0 = r.t_s;
            break;
          }
        v.what = validate_log
                     ? "the drive " + opt.validation_log
                     : fmt::format(
                           "the last {:.0f} % of the ticks (t >= {:.1f} s of "
                           "{})",
                           100.0 * opt.hold_back, split < rows.size() ? rows[split].t_s - t0 : 0.0,
                           opt.logs.back());
        v.fitted = score(chain, false);
        v.held_back = score(chain, true);
        v.held_back_design = score(rows, true);
        if (v.held_back.ticks < opt.min_ticks || v.fitted.ticks < opt.min_ticks) {
          v.note = fmt::format("not possible: {} scored ticks held back, {} fitted, {} needed",
                               v.held_back.ticks, v.fitted.ticks, opt.min_ticks);
        } else {
          v.done = true;
          const bool far = v.held_back.rms_nm > opt.max_held_back_ratio * v.fitted.rms_nm;
          const bool worse = v.held_back.rms_nm > v.held_back_design.rms_nm;
          v.refused = far || worse;
          v.note = fmt::format(
              "T_f held back on {}: {} with the fitted values, {} with the "
              "design values; on the fitted ticks {}",
              v.what, score_text(v.held_back), score_text(v.held_back_design),
              score_text(v.fitted));
          v.note += fmt::format(
              "; a_x 95th percentile of the scored ticks {:.2f} m/s^2 held "
              "back, {:.2f} m/s^2 fitted",
              scored_accel_p95(chain, true), scored_accel_p95(chain, false));
          if (v.refused) {
            // Worse than the design values is the reason named first: it says the calibration
            // would do harm, where far above the fitted ticks says only that it does not carry.
            const std::string why =
                worse ? fmt::format(
                            "held-back T_f error {:.1f} N*m RMS with the fitted values is "
                            "above the design values' {:.1f} N*m",
                            v.held_back.rms_nm, v.held_back_design.rms_nm)
                      : fmt::format(
                            "held-back T_f error {:.1f} N*m RMS is more than {} times the "
                            "fitted ticks' {:.1f} N*m",
                            v.held_back.rms_nm, opt.max_held_back_ratio, v.fitted.rms_nm);
            v.note += "; refused: " + why;
            // The torque calibration goes; the radii (from the reference speed) and the
            // measurement noise stay.
            for (FitResult& f : out.fits) {
              if (!f.fitted) continue;
              const bool torque = f.key.rfind("tires.longitudinal_stiffness", 0) == 0 ||
                                  f.key.rfind("estimators.radius_compensation", 0) == 0 ||
                                  f.key == "vehicle.engine_torque_scale" ||
                                  (f.key.rfind("estimators.ekf_ui.", 0) == 0 &&
                                   f.key.rfind("estimators.ekf_ui.meas_sd", 0) != 0);
              if (!torque) continue;
              f.fitted = false;
              f.note = fmt::format("fitted {}, {}, refused by the held-back validation: {}",
                                   fmt_value(f.value), se_text(f.se), why);
            }
          }
        }
      }
    }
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
      out.fits.push_back({ukey + "1..3", 0, false,
                          have_radius ? "the data do not excite them: " + a_why
                                      : "needs the rolling radius first"});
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
          out.fits.push_back(
              {dkey + kSuffix[k], sol->theta(k + 1) / sol->theta(0), true,
               fmt::format("(4.19) jointly with C, a_x {:.2f}..{:.2f} m/s^2", a_lo, a_hi)});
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
    std::vector<double> accels;
    for (const Row* r : acc) accels.push_back(r->a);
    std::sort(accels.begin(), accels.end());
    vet(c, accels.empty() ? 0.0 : accels[accels.size() * 95 / 100], out.fits);
  }  // two-axle-driven or single-axle

  // The fragment: fitted keys grouped by section, refusals as comments.
  std::string frag = fmt::format("# tcestd calibrate: {} log(s), {} ticks, {:.1f} s of data\n",
                                 opt.logs.size(), out.ticks, out.span_s);
  if (out.speed_ref_over_wheel_speed > 0.0)
    frag += fmt::format("# {} reads {:+.2f} % against the mean wheel speed the car sends\n",
                        opt.speed_ref, 100.0 * (out.speed_ref_over_wheel_speed - 1.0));
  if (!out.validation.note.empty()) frag += "# held-back validation: " + out.validation.note + "\n";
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
      frag += indent + f->key.substr(f->key.rfind('.') + 1) + ": " +
              (f->text.empty() ? fmt_value(f->value) : f->text) + "   # " + f->note + "\n";
  }
  for (const FitResult& f : out.fits)
    if (!f.fitted) frag += "# not fitted: " + f.key + ": " + f.note + "\n";
  out.fragment = std::move(frag);
  return 0;
}

}  // namespace tcestd::daemon
