#include "drives.hpp"

#include <algorithm>
#include <cmath>

#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/log_reader.hpp"
#include "tcestd/estimators/torque/ctm.hpp"

namespace tcestd::daemon::calibration {
namespace {

using est::Role;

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
            const est::CtmParams& filter)
      : rows_(rows), v_(v), t_(t), accel_f_(filter), accel_r_(filter) {}
  void on_snapshot(const est::Snapshot& s) override {
    Row r;
    r.log = log_;
    r.t_s = double(s.time_ns) * 1e-9;
    r.t_ns = s.time_ns;
    r.gear_ok = s[Role::kGear].valid && std::isfinite(s[Role::kGear].value);
    r.gear = r.gear_ok ? s[Role::kGear].value : 0.0;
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
  est::CtmTorque accel_f_, accel_r_;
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

// One replay of the logs through the engine with configuration `cc`, as `tcestd replay`
// runs it, collecting a Row per tick.
void collect(const config::Config& cc, const std::vector<LogData>& logs, Reference* vref,
             Reference* tref, std::vector<Row>& rows) {
  rows.clear();
  Collector sink(rows, vref, tref, cc.pipeline.ctm);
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

}  // namespace

bool Drives::mark(std::vector<Row>& rs) const {
  // Every replay of the same logs has the same ticks (the tick clock does not depend on the
  // estimator parameters), so the held-back ticks are the same indices in each.
  for (std::size_t k = 0; k < rs.size(); ++k) rs[k].held = rs[k].log >= n_fit_logs || k >= split;
  return rs.size() == rows.size();
}

bool Drives::replay(const config::Config& cc, std::vector<Row>& rs) {
  collect(cc, logs, &*speed_ref, torque_ref ? &*torque_ref : nullptr, rs);
  return mark(rs);
}

bool read_drives(const config::Config& c, const CalibrateOptions& opt, Drives& d,
                 std::string& error) {
  if (opt.speed_ref.empty()) {
    error = "calibrate needs --speed-ref MESSAGE.SIGNAL (the car's own speed)";
    return false;
  }
  d.speed_ref = resolve(c, opt.speed_ref, error);
  if (!d.speed_ref) return false;
  if (!opt.torque_ref.empty()) {
    d.torque_ref = resolve(c, opt.torque_ref, error);
    if (!d.torque_ref) return false;
  }
  if (opt.four_wheel && (!d.torque_ref || opt.torque_at_wheels)) {
    error = "calibrate --driven both needs --torque-ref at the front shaft (--torque-at shaft)";
    return false;
  }

  // Every log read once; the validation drive (4WD only) after the calibration logs.
  std::vector<std::string> paths = opt.logs;
  d.validate_log = opt.four_wheel && !opt.validation_log.empty();
  if (d.validate_log) paths.push_back(opt.validation_log);
  d.logs.assign(paths.size(), LogData{});
  double span = 0.0;
  for (std::size_t k = 0; k < paths.size(); ++k) {
    LogReadCounts counts;
    const LogReadOptions ro{paths[k], c.interfaces, false, false, {}};
    std::vector<TimedFrame>& frames = d.logs[k].frames;
    if (read_log(ro, counts, error, [&](const can::Frame& f, std::int64_t t) {
          frames.push_back({f, t});
        }) != 0)
      return false;
    d.logs[k].span_s = double(counts.last_ns - counts.first_ns) * 1e-9;
    if (k < opt.logs.size()) span += d.logs[k].span_s;
  }
  d.span_s = span;
  collect(c, d.logs, &*d.speed_ref, d.torque_ref ? &*d.torque_ref : nullptr, d.rows);
  // Held back: the validation drive, or the last hold_back of the calibration ticks (4WD).
  d.n_fit_logs = opt.logs.size();
  d.n_fit_rows = static_cast<std::size_t>(std::count_if(
      d.rows.begin(), d.rows.end(), [&](const Row& r) { return r.log < d.n_fit_logs; }));
  d.hold = opt.four_wheel && !d.validate_log && opt.hold_back > 0.0;
  d.split = d.hold ? d.n_fit_rows - static_cast<std::size_t>(opt.hold_back * double(d.n_fit_rows))
                   : d.n_fit_rows;
  d.mark(d.rows);
  return true;
}

}  // namespace tcestd::daemon::calibration
