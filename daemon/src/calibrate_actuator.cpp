#include "tcestd/daemon/calibrate_actuator.hpp"

#include <fmt/format.h>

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
  void on_tick(const est::Outputs&, const std::array<can::Frame, kOutputFrameCount>&) override {}
  void restart() { have_ = false; }
  std::uint64_t ticks = 0;

 private:
  est::ActuatorIdentifier& id_;
  std::int64_t period_ns_;
  std::int64_t last_ = 0;
  bool have_ = false;
};

}  // namespace

int run_calibrate_actuator(const config::Config& c, const std::vector<std::string>& logs,
                           double operating_theta2_rad, CalibrateActuatorReport& out,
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
  est::ActuatorIdentifier id(ip);
  Feeder feeder(id, static_cast<std::int64_t>(tp.period_s * 1e9 + 0.5));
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
  out.ticks = feeder.ticks;
  out.fit = id.result(100, 0.05, operating_theta2_rad);
  const est::ActuatorIdentifyResult& r = out.fit;
  if (r.ok) {
    out.fragment = fmt::format(
        "actuator:\n"
        "  load_stiffness_nm_per_rad: {:.6g}  # identified: {} samples, cam {:.3f}..{:.3f} rad, "
        "{}, SE {:.2g}, residual {:.3g} N m RMS\n"
        "# d = {:.6g} N m (SE {:.2g}): bench touchpoint {:.4f} mm by (2.16)\n",
        r.k_nm_per_rad, r.samples, r.theta2_min_rad, r.theta2_max_rad,
        std::isfinite(operating_theta2_rad)
            ? fmt::format("tangent of a quadratic at cam {:.3f} rad", operating_theta2_rad)
            : std::string("straight line"),
        r.k_se, r.rms_nm, r.d_nm, r.d_se, r.touchpoint_m * 1e3);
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
