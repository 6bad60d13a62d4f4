#include "tcestd/daemon/calibrate_actuator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/log_reader.hpp"

namespace tcestd::daemon {
namespace {

using est::Role;

class Feeder final : public TickSink {
 public:
  Feeder(est::ActuatorIdentifier& id, est::CamReference& home, std::int64_t period_ns)
      : id_(id), home_(home), period_ns_(period_ns) {}
  void on_snapshot(const est::Snapshot& s) override {
    ++ticks;
    const est::Sample& u = s[Role::kMotorVoltage];
    const est::Sample& cam = s[Role::kCamPosition];
    const est::Sample& brake = s[Role::kMotorBrake];
    // A gap longer than 1.5 periods restarts the identifier's filters, as in the stage.
    const bool contiguous =
        have_ && s.time_ns - last_ > 0 && s.time_ns - last_ < period_ns_ * 3 / 2;
    const bool valid = u.valid && cam.valid && contiguous;
    id_.step(
        est::ActuatorIdentifyInput{u.value, cam.value, brake.valid && brake.value > 0.5, valid});
    home_out =
        home_.step(est::CamReferenceInput{s.time_ns, cam.value, u.value, u.valid && cam.valid});
    last_ = s.time_ns;
    have_ = true;
  }
  void on_tick(const est::Outputs&, const OutputFrameSet&) override {}
  void restart() { have_ = false; }
  std::uint64_t ticks = 0;
  est::CamReferenceOutput home_out;

 private:
  est::ActuatorIdentifier& id_;
  est::CamReference& home_;
  std::int64_t period_ns_;
  std::int64_t last_ = 0;
  bool have_ = false;
};

}  // namespace

namespace {

// What a refusal on a standard error asks for: the bench runs like the given ones that would
// bring `se` below `limit`. The fit's samples are independent to the SE's own assumption, so
// the SE falls with the square root of their number, and n runs of the same procedure give
// se / sqrt(n / runs). The figure is what the SE promises, not a guarantee: a further run
// adds its own draw of the noise.
std::string more_runs(double se, double limit, std::size_t runs) {
  if (!(se > 0.0) || !(limit > 0.0) || runs == 0) return {};
  const double ratio = se / limit;
  const auto needed =
      static_cast<std::size_t>(std::ceil(ratio * ratio * static_cast<double>(runs) * 1.05));
  if (needed <= runs || needed > 100 * runs) return {};
  return fmt::format(
      "; about {} bench run{} like {} would (the SE falls as the square root of the samples): "
      "record {} more and give them all to one calibrate-actuator",
      needed, needed == 1 ? "" : "s", runs == 1 ? "this one" : "these", needed - runs);
}

// One pass over the logs into a fresh identifier.
int identify(const config::Config& c, const std::vector<std::string>& logs, std::int64_t period_ns,
             est::ActuatorIdentifier& id, est::CamReference& home, std::uint64_t& ticks,
             est::CamReferenceOutput& home_out, std::string& error) {
  Feeder feeder(id, home, period_ns);
  for (const std::string& log : logs) {
    feeder.restart();
    Engine engine(c, feeder);
    LogReadCounts counts;
    const LogReadOptions ro{log, c.interfaces, false, false, {}};
    if (read_log(ro, counts, error,
                 [&](const can::Frame& f, std::int64_t t) { engine.on_frame(f, t); }) != 0)
      return 1;
  }
  ticks = feeder.ticks;
  home_out = feeder.home_out;
  return 0;
}

}  // namespace

namespace {

// The home stop's keys into the fragment's `estimators` block (a new one when it has none),
// or the note that the bench never stalled there.
void add_home(std::string& fragment, const std::string& keys, const std::string& note) {
  if (keys.empty()) {
    fragment += note;
    return;
  }
  const std::string block = "estimators:\n";
  const std::size_t at = fragment.find(block);
  if (at == std::string::npos)
    fragment += block + keys;
  else
    fragment.insert(at + block.size(), keys);
}

// A value as a multiple of its design value.
std::string versus(double value, double design) {
  return design != 0.0 ? fmt::format("{:.2f}x", value / design) : std::string("-");
}

}  // namespace

int run_calibrate_actuator(const config::Config& c, const std::vector<std::string>& logs,
                           const CalibrateActuatorOptions& opt, CalibrateActuatorReport& out,
                           std::string& error) {
  if (!c.role(Role::kMotorVoltage).configured || !c.role(Role::kCamPosition).configured) {
    error = "calibrate-actuator needs the motor_voltage and cam_position roles";
    return 1;
  }
  const est::TouchpointParams& tp = c.pipeline.touchpoint;
  est::ActuatorIdentifyParams ip;
  ip.actuator = tp.actuator;
  ip.actuator.load_stiffness_nm_per_rad = 0.0;  // identify it, whatever is configured
  ip.period_s = tp.period_s;
  ip.min_dwell_s = tp.trigger.min_dwell_s;
  ip.friction = tp.friction;
  if (tp.friction.model == est::BallRampFrictionModel::kMgkf) {
    // Only where the road's MGKF (2.33) is in its kinetic branch: below v_0 it holds the
    // estimate (the stuck branch) and the sample says nothing about the kinetic friction.
    ip.ball_velocity_max_mps = std::min(ip.ball_velocity_max_mps, -tp.friction.static_velocity_mps);
    ip.engage_velocity_min_mps =
        std::max(ip.engage_velocity_min_mps, tp.friction.static_velocity_mps);
  }
  const auto period_ns = static_cast<std::int64_t>(tp.period_s * 1e9 + 0.5);
  est::ActuatorIdentifier id(ip);
  // The home stop: stalls captured around the configured stop voltage, else the cam sensor's
  // configured reading at theta_2 = 0; the mean reading there is the reference the drives'
  // check compares with (docs/touchpoint.md "Cam sensor drift").
  est::CamReferenceParams hp = c.pipeline.cam_reference;
  if (!std::isfinite(hp.home_stop_v)) hp.home_stop_v = tp.actuator.cam_sensor_offset_v;
  hp.period_s = tp.period_s;
  est::CamReference home(hp);
  est::CamReferenceOutput home_out;
  if (identify(c, logs, period_ns, id, home, out.ticks, home_out, error) != 0) return 1;
  out.home_stops = home_out.stops;
  out.home_stop_v = home_out.stop_v;
  const std::string home_keys =
      home_out.valid
          ? fmt::format(
                "  cam_reference:\n    home_stop_v: {:.4f}  # cam reading at the home stop, "
                "mean of {} end-stop learn{} of the bench\n",
                home_out.stop_v, home_out.stops, home_out.stops == 1 ? "" : "s")
          : std::string();
  const std::string no_home = home_out.valid
                                  ? std::string()
                                  : "# no end-stop learn in the bench run: "
                                    "estimators.cam_reference.home_stop_v not measured\n";
  const bool two = opt.with_friction;
  out.fit = id.result(100, 0.05, opt.operating_theta2_rad, opt.quadratic, two);
  out.one_direction = id.result(100, 0.05, out.fit.operating_theta2_rad, opt.quadratic, false);
  // The constant level is the difference of the two directions extrapolated to F_N = 0: a
  // negative or undetermined one is refused and held at the configuration's value.
  std::string constant_note;
  if (two && out.fit.ok) {
    const est::FittedLevel& f0 = out.fit.stiction_n;
    if (!(f0.value > -2.0 * f0.se))
      constant_note = fmt::format(
          "fitted {:.4g} N (SE {:.2g}) is negative, a friction that "
          "drives the motion",
          f0.value, f0.se);
    else if (!(f0.se < 0.5 * std::max(std::fabs(f0.value), tp.friction.stiction_n)))
      constant_note = fmt::format(
          "fitted {:.4g} N with SE {:.2g}: not determined to half its "
          "value by the bench",
          f0.value, f0.se);
    if (!constant_note.empty()) {
      out.unconstrained = out.fit;
      out.fit = id.result(100, 0.05, out.fit.operating_theta2_rad, opt.quadratic, true,
                          tp.friction.stiction_n);
    }
  }
  const est::ActuatorIdentifyResult& r = out.fit;

  // Design values. K by virtual work through the drawing (2.12)-(2.16): the load at the motor
  // is dx_b/dtheta_1 F_N divided by eta engaging and times eta back-driven; the spring is the
  // mean of the two, k_c (dx_b/dtheta_1)^2 (1/eta + eta)/2 (docs/touchpoint.md).
  const est::ActuatorParams& a = tp.actuator;
  est::ActuatorParams at = a;
  at.operating_cam_rad = r.operating_theta2_rad;
  at.load_stiffness_nm_per_rad = 0.0;
  const est::ActuatorModel op(at);
  const double eta = a.reduction_efficiency * a.lever_efficiency * a.ramp_efficiency;
  const double lever = op.ball_per_motor_rad_m();
  out.design_k_nm_per_rad =
      a.clutch_stiffness_n_per_m * lever * lever * (eta > 0.0 ? 0.5 * (1.0 / eta + eta) : 1.0);
  const double design_k = out.design_k_nm_per_rad;

  // Refusals: what the bench does not excite, then what is implausible.
  std::string& why = out.refused;
  if (!r.ok) {
    why = fmt::format(
        "{} samples{}, cam spread {:.3f} rad (100 samples{}, 0.05 rad and an "
        "operating angle inside the range needed; step the clutch {}to several "
        "loads at rest)",
        r.samples,
        two ? fmt::format(" ({} engaging, {} back-driven)", r.engage_samples, r.back_samples)
            : std::string(" back-driven"),
        r.samples ? r.theta2_max_rad - r.theta2_min_rad : 0.0,
        two ? ", 25 of each direction to tell the spring from the friction" : "",
        two ? "up and down " : "");
  } else if (!(r.k_se < 0.1 * r.k_nm_per_rad)) {
    why = fmt::format("K {:.4g} N m/rad with SE {:.2g}: not determined to 10 % by the bench{}",
                      r.k_nm_per_rad, r.k_se, more_runs(r.k_se, 0.1 * r.k_nm_per_rad, logs.size()));
  } else if (two && !(r.k_nm_per_rad > 0.5 * design_k && r.k_nm_per_rad < 2.0 * design_k)) {
    why = fmt::format(
        "K {:.4g} N m/rad is {} the design {:.4g} (virtual work through the "
        "configured cam, ball ramp, k_c and efficiency): outside 0.5x..2x, the "
        "bench or the configuration is wrong",
        r.k_nm_per_rad, versus(r.k_nm_per_rad, design_k), design_k);
  } else if (!(r.touchpoint_m >= tp.touchpoint_min_m && r.touchpoint_m <= tp.touchpoint_max_m)) {
    why = fmt::format(
        "bench touchpoint {:.4f} mm is outside the touchpoint bounds {:.3f}..{:.3f} "
        "mm (x_c0 {:.4f} mm): the fit's frame disagrees with the configured cam and "
        "ball ramp",
        r.touchpoint_m * 1e3, tp.touchpoint_min_m * 1e3, tp.touchpoint_max_m * 1e3,
        a.nominal_touchpoint_m * 1e3);
  } else if (two) {
    const est::FittedLevel& mu = r.stiction_per_load;
    if (!(mu.value > -2.0 * mu.se && mu.value < 1.0))
      why = fmt::format(
          "stiction_per_load {:.4g} (SE {:.2g}) is outside [0, 1): the spring "
          "could not back-drive the actuator, or the friction would push it",
          mu.value, mu.se);
    else if (!(mu.se < 0.5 * std::max(std::fabs(mu.value), tp.friction.stiction_per_load)))
      why = fmt::format(
          "stiction_per_load {:.4g} (SE {:.2g}) not determined to half its value "
          "by the bench{}",
          mu.value, mu.se,
          more_runs(mu.se, 0.5 * std::max(std::fabs(mu.value), tp.friction.stiction_per_load),
                    logs.size()));
  }
  const bool accepted = why.empty();
  const std::string angle = fmt::format(
      "  operating_cam_rad: {:.4f}  # {}\n", r.operating_theta2_rad,
      std::isfinite(opt.operating_theta2_rad) ? "given by --at-cam-rad"
                                              : "median cam angle of the bench samples");
  const std::string shape =
      fmt::format("{} in x_b of the {} cam, tangent at cam {:.4f} rad",
                  opt.quadratic ? "quadratic" : "straight line",
                  op.cam_is_affine() ? "affine" : "cubic", r.operating_theta2_rad);
  const std::string touch = fmt::format(
      "# bench touchpoint x_ct {:.4f} mm (SE {:.4f} mm) by (2.16): x_c0 {:+.4f} mm ({:+.2f} % of "
      "x_c0 {:.4f} mm), at cam {:.4f} rad ({:.3f} V) on the configured cam and ball ramp; "
      "touchpoint bounds {:.3f}..{:.3f} mm\n",
      r.touchpoint_m * 1e3, r.touchpoint_se_m * 1e3,
      (r.touchpoint_m - a.nominal_touchpoint_m) * 1e3,
      100.0 * (r.touchpoint_m - a.nominal_touchpoint_m) / a.nominal_touchpoint_m,
      a.nominal_touchpoint_m * 1e3, op.cam_angle_at_ball_rad(r.touchpoint_m),
      op.cam_volts(op.cam_angle_at_ball_rad(r.touchpoint_m)), tp.touchpoint_min_m * 1e3,
      tp.touchpoint_max_m * 1e3);
  if (!accepted) {
    out.fragment =
        fmt::format("# actuator.load_stiffness_nm_per_rad refused: {}{}\n{}", why,
                    two ? "; the friction levels with it" : "", r.ok ? touch : std::string());
    out.fit.ok = false;
    add_home(out.fragment, home_keys, no_home);
    return 0;
  }
  const est::ActuatorIdentifyResult& f = out.fit;
  if (!two) {
    out.fragment = fmt::format(
        "actuator:\n{}"
        "  load_stiffness_nm_per_rad: {:.6g}  # identified, one direction: {} back-driven "
        "samples, cam {:.3f}..{:.3f} rad, {}, SE {:.2g}, residual {:.3g} N m RMS; the release "
        "friction is in K (design {:.4g}, {})\n"
        "# k_c c_f = {:.6g} N m/m, d = {:.6g} N m (load at the angle SE {:.2g} N m)\n{}",
        angle, f.k_nm_per_rad, f.samples, f.theta2_min_rad, f.theta2_max_rad, shape, f.k_se,
        f.rms_nm, design_k, versus(f.k_nm_per_rad, design_k), f.load_per_ball_nm_per_m, f.d_nm,
        f.d_se, touch);
    add_home(out.fragment, home_keys, no_home);
    return 0;
  }
  const est::BallRampFrictionParams& cfg = tp.friction;
  const double rho =
      cfg.stiction_per_load > 0.0 ? cfg.coulomb_per_load / cfg.stiction_per_load : 1.0;
  auto level = [&](const char* key, const est::FittedLevel& l, double design, const char* unit) {
    const bool constant = unit[0] != '\0';
    if (constant && !constant_note.empty()) {
      // Held: the configuration's value stays (a comment, so the fragment does not change it).
      if (!l.fitted && std::string(key) == "coulomb_n")
        return fmt::format(
            "      # coulomb_n not fitted: tied to stiction_n, which is refused; "
            "the configuration's {:.4g} N stays\n",
            design);
      return fmt::format(
          "      # {} refused: {}; the configuration's {:.4g}{} stays, the other "
          "levels are fitted with it\n",
          key, constant_note, design, unit);
    }
    const std::string how =
        l.fitted ? fmt::format("fitted, SE {:.2g}{}", l.se, unit)
                 : fmt::format(
                       "not excited: Stribeck weight {:.2f}..{:.2f} over the samples does "
                       "not separate F_c from F_s; tied to the fitted {} by the "
                       "configuration's ratio {:.3g}",
                       f.stribeck_weight_min, f.stribeck_weight_max,
                       std::string(key).replace(0, 7, "stiction"), rho);
    return fmt::format("      {}: {:.4g}  # {}; design {:.4g}{}\n", key, l.value, how, design,
                       unit);
  };
  out.fragment = fmt::format(
      "actuator:\n{}"
      "  load_stiffness_nm_per_rad: {:.6g}  # spring, both directions: {} engaging + {} "
      "back-driven samples, cam {:.3f}..{:.3f} rad, {}, SE {:.2g}; design {:.4g} by virtual work "
      "({}); residual {:.3g} N m RMS\n"
      "estimators:\n"
      "  touchpoint:\n"
      "    friction:  # (2.32)-(2.33) kinetic levels from the two directions' difference\n"
      "{}{}{}{}"
      "# k_c c_f = {:.6g} N m/m, d = {:.6g} N m (SE {:.2g} N m)\n{}"
      "# one direction (back-driven samples only, as the estimator sees them): K {:.4g} N m/rad "
      "({} the spring), bench touchpoint {:.4f} mm\n",
      angle, f.k_nm_per_rad, f.engage_samples, f.back_samples, f.theta2_min_rad, f.theta2_max_rad,
      shape, f.k_se, design_k, versus(f.k_nm_per_rad, design_k), f.rms_nm,
      level("coulomb_n", f.coulomb_n, cfg.coulomb_n, " N"),
      level("coulomb_per_load", f.coulomb_per_load, cfg.coulomb_per_load, ""),
      level("stiction_n", f.stiction_n, cfg.stiction_n, " N"),
      level("stiction_per_load", f.stiction_per_load, cfg.stiction_per_load, ""),
      f.load_per_ball_nm_per_m, f.d_nm, f.d_se, touch, out.one_direction.k_nm_per_rad,
      versus(out.one_direction.k_nm_per_rad, f.k_nm_per_rad), out.one_direction.touchpoint_m * 1e3);
  add_home(out.fragment, home_keys, no_home);
  return 0;
}

}  // namespace tcestd::daemon
