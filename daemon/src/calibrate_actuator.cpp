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
  Feeder(est::ActuatorIdentifier& id, std::int64_t period_ns) : id_(id), period_ns_(period_ns) {}
  void on_snapshot(const est::Snapshot& s) override {
    ++ticks;
    const est::Sample& u = s[Role::kMotorVoltage];
    const est::Sample& cam = s[Role::kCamPosition];
    const est::Sample& brake = s[Role::kMotorBrake];
    // A gap longer than 1.5 periods restarts the identifier's filters, as in the stage.
    const bool contiguous = have_ && s.time_ns - last_ > 0 && s.time_ns - last_ < period_ns_ * 3 / 2;
    const bool valid = u.valid && cam.valid && contiguous;
    id_.step(est::ActuatorIdentifyInput{u.value, cam.value, brake.valid && brake.value > 0.5,
                                        valid});
    last_ = s.time_ns;
    have_ = true;
  }
  void on_tick(const est::Outputs&, const OutputFrameSet&) override {}
  void restart() { have_ = false; }
  std::uint64_t ticks = 0;

 private:
  est::ActuatorIdentifier& id_;
  std::int64_t period_ns_;
  std::int64_t last_ = 0;
  bool have_ = false;
};

}  // namespace

namespace {

// One pass over the logs into a fresh identifier.
int identify(const config::Config& c, const std::vector<std::string>& logs, std::int64_t period_ns,
             est::ActuatorIdentifier& id, std::uint64_t& ticks, std::string& error) {
  Feeder feeder(id, period_ns);
  for (const std::string& log : logs) {
    feeder.restart();
    Engine engine(c, feeder);
    LogReadCounts counts;
    const LogReadOptions ro{log, c.interfaces, false, false};
    if (read_log(ro, counts, error, [&](const can::Frame& f, std::int64_t t) {
          engine.on_frame(f, t);
        }) != 0)
      return 1;
  }
  ticks = feeder.ticks;
  return 0;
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
  ip.velocity_filter_tau_s = tp.velocity_filter_tau_s;
  ip.min_dwell_s = tp.trigger.min_dwell_s;
  const bool friction = opt.with_friction && tp.friction.model != est::FrictionModel::kNone;
  if (friction && tp.friction.model == est::FrictionModel::kMgkf) {
    // Only where the road's MGKF (2.33) is in its kinetic branch: below v_0 it holds the
    // estimate (the stuck branch) and the sample says nothing about the friction.
    ip.ball_velocity_max_mps = std::min(ip.ball_velocity_max_mps, -tp.friction.static_velocity_mps);
  }
  const auto period_ns = static_cast<std::int64_t>(tp.period_s * 1e9 + 0.5);
  est::ActuatorIdentifier id(ip);
  if (identify(c, logs, period_ns, id, out.ticks, error) != 0) return 1;
  out.fit = id.result(100, 0.05, opt.operating_theta2_rad, opt.quadratic);
  out.passes = 1;
  if (friction && out.fit.ok) {
    // Second pass: the estimators' friction torque (2.28) taken out of the load, with F_N from
    // the first fit, so the slope is the friction-free k_c c_f and not counted twice on the road.
    est::ActuatorIdentifyParams ip2 = ip;
    ip2.friction = tp.friction;
    for (int pass = 0; pass < 2; ++pass) {
      ip2.load_per_ball_nm_per_m = out.fit.load_per_ball_nm_per_m;
      ip2.touchpoint_m = out.fit.touchpoint_m;
      est::ActuatorIdentifier id2(ip2);
      if (identify(c, logs, period_ns, id2, out.ticks, error) != 0) return 1;
      out.fit = id2.result(100, 0.05, opt.operating_theta2_rad, opt.quadratic);
      ++out.passes;
    }
  }
  const est::ActuatorIdentifyResult& r = out.fit;
  if (r.ok) {
    const std::string how = fmt::format(
        "{} in x_b of the {} cam{}, tangent at cam {:.4f} rad",
        opt.quadratic ? "quadratic" : "straight line",
        est::ActuatorModel(ip.actuator).cam_is_affine() ? "affine" : "cubic",
        friction ? ", the estimators' friction taken out" : "", r.operating_theta2_rad);
    out.fragment = fmt::format(
        "actuator:\n"
        "{}"
        "  load_stiffness_nm_per_rad: {:.6g}  # identified: {} samples, cam {:.3f}..{:.3f} rad, "
        "{}, SE {:.2g}, residual {:.3g} N m RMS\n"
        "# k_c c_f = {:.6g} N m/m, d = {:.6g} N m (load at x_c0 SE {:.2g} N m): bench touchpoint "
        "{:.4f} mm by (2.16)\n",
        // Always written: K is the tangent at this angle (2.16), and a fragment applied
        // without it would leave the estimator on another tangent.
        fmt::format("  operating_cam_rad: {:.4f}  # {}\n", r.operating_theta2_rad,
                    std::isfinite(opt.operating_theta2_rad) ? "given by --at-cam-rad"
                                                            : "median cam angle of the bench samples"),
        r.k_nm_per_rad, r.samples, r.theta2_min_rad, r.theta2_max_rad, how, r.k_se, r.rms_nm,
        r.load_per_ball_nm_per_m, r.d_nm, r.d_se, r.touchpoint_m * 1e3);
  } else {
    out.fragment = fmt::format(
        "# actuator.load_stiffness_nm_per_rad refused: {} samples with the motor brake off and "
        "the ball beyond x_c0 moving back, cam spread {:.3f} rad (100 samples and 0.05 rad "
        "needed, and an operating angle inside the range; step the clutch to several loads at "
        "rest)\n",
        r.samples, r.samples ? r.theta2_max_rad - r.theta2_min_rad : 0.0);
  }
  return 0;
}

}  // namespace tcestd::daemon
