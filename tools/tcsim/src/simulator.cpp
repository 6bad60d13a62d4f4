#include "tcestd/tcsim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "tcestd/can/integrity.hpp"
#include "tcestd/can/signal_codec.hpp"
#include "tcestd/tcsim/rng.hpp"

namespace tcestd::sim {

namespace {

using est::Role;

double quantize(double v, double step) {
  return std::round(v / step) * step;
}

// An ABS wheel-speed channel: a tone wheel with pitch errors and once-per-revolution runout
// (both in fractions of a pitch), edge times stamped by a timer, speed by the module's
// AbsSpeedMethod: from the tooth intervals between the last edge of the previous window and
// the last edge of this one, or between the first and last edge inside the window (either
// way the value lags by half the window), then the module's optional low-pass.
class ToneWheel {
 public:
  ToneWheel(const SensorTruth& p, Rng& rng)
      : p_(p),
        teeth_(p.tone_wheel_teeth),
        runout_rad_(p.runout_amplitude * (2.0 * std::numbers::pi / p.tone_wheel_teeth)) {
    pitch_err_.resize(teeth_);
    double mean = 0.0;
    for (double& e : pitch_err_) mean += (e = p.tooth_pitch_error_sd * rng.normal());
    mean /= teeth_;
    for (double& e : pitch_err_) e -= mean;  // the errors close over a revolution
    phase_ = rng.uniform(0.0, 2.0 * std::numbers::pi);
    next_ = boundary(1);
  }

  // Advance to wheel angle `phi` (rad, any sign: the ABS sees only tooth passings).
  void advance(double t0, double dt, double phi, Rng& rng) {
    const double d = std::fabs(phi - prev_phi_);
    const double a0 = abs_angle_, a1 = abs_angle_ + d;
    while (next_ <= a1 && d > 0.0) {
      const double t = t0 + dt * (next_ - a0) / d + p_.edge_jitter_sd_s * rng.normal();
      prev_edge_t_ = last_edge_t_;
      last_edge_t_ = std::floor(t / p_.edge_timer_resolution_s) * p_.edge_timer_resolution_s;
      if (++count_ == 1) first_edge_t_ = last_edge_t_;
      if (count_ == window_count_ + 1) window_first_edge_t_ = last_edge_t_;
      next_ = boundary(count_ + 1);
    }
    abs_angle_ = a1;
    prev_phi_ = phi;
  }

  // The module's speed computation at time t, once per transmitted frame.
  double measure(double t) {
    if (p_.abs_method == AbsSpeedMethod::kCountingWindow)
      count_in_window(t);
    else
      edge_period(t);
    if (p_.abs_filter_tau_s <= 0.0) return est_;
    filtered_ += (est_ - filtered_) * std::min(1.0, (t - filter_t_) / p_.abs_filter_tau_s);
    filter_t_ = t;
    return filtered_;
  }

 private:
  // The edges inside this report's window alone: the teeth between its first and last edge
  // over their time; with one edge in the window, the last tooth interval. Without an edge
  // the speed is at most one pitch over the time since the last edge, and 0 after the
  // zero-speed timeout.
  void count_in_window(double t) {
    const double pitch = 2.0 * std::numbers::pi / teeth_;
    const std::uint64_t k = count_ - window_count_;
    if (k >= 2 && last_edge_t_ > window_first_edge_t_)
      est_ = static_cast<double>(k - 1) * pitch / (last_edge_t_ - window_first_edge_t_);
    else if (k == 1 && count_ >= 2 && last_edge_t_ > prev_edge_t_)
      est_ = pitch / (last_edge_t_ - prev_edge_t_);
    else if (count_ > 0 && t - last_edge_t_ > p_.abs_zero_speed_timeout_s)
      est_ = 0.0;
    else if (count_ > 0)
      est_ = std::min(est_, pitch / std::max(t - last_edge_t_, 1e-6));
    window_count_ = count_;
  }

  void edge_period(double t) {
    const double pitch = 2.0 * std::numbers::pi / teeth_;
    if (calc_count_ == 0 && count_ >= 2 && last_edge_t_ > first_edge_t_) {
      // First window after power-up: the intervals between this window's own edges.
      est_ = static_cast<double>(count_ - 1) * pitch / (last_edge_t_ - first_edge_t_);
    } else if (count_ > calc_count_ && calc_count_ > 0 && last_edge_t_ > calc_edge_t_) {
      est_ = static_cast<double>(count_ - calc_count_) * pitch / (last_edge_t_ - calc_edge_t_);
    } else if (count_ == calc_count_ && count_ > 0) {
      // No edge in this window: the speed is at most one pitch over the time since the last.
      if (t - last_edge_t_ > p_.abs_zero_speed_timeout_s)
        est_ = 0.0;
      else
        est_ = std::min(est_, pitch / std::max(t - last_edge_t_, 1e-6));
    }
    if (count_ > calc_count_) {
      calc_count_ = count_;
      calc_edge_t_ = last_edge_t_;
    }
  }

  double boundary(std::uint64_t n) const {
    const double pitch = 2.0 * std::numbers::pi / teeth_;
    const double theta = static_cast<double>(n) * pitch;
    return theta + pitch_err_[n % teeth_] * pitch + runout_rad_ * std::sin(theta + phase_);
  }

  const SensorTruth& p_;
  int teeth_;
  double runout_rad_;  ///< (rad) the runout's amplitude in wheel angle
  std::vector<double> pitch_err_;
  double phase_ = 0.0;
  double abs_angle_ = 0.0, prev_phi_ = 0.0, next_ = 0.0;
  std::uint64_t count_ = 0, calc_count_ = 0;
  double last_edge_t_ = 0.0, calc_edge_t_ = 0.0, first_edge_t_ = 0.0, est_ = 0.0;
  std::uint64_t window_count_ = 0;          ///< kCountingWindow: edges up to this window's start
  double window_first_edge_t_ = 0.0;        ///< kCountingWindow: this window's first edge
  double prev_edge_t_ = 0.0;                ///< the last edge but one
  double filtered_ = 0.0, filter_t_ = 0.0;  ///< abs_filter_tau_s's state
};

struct TxMessage {
  std::uint32_t id = 0;
  bool extended = false;
  std::uint8_t len = 8;
  double period_s = 0.01;
  double next_s = 0.0;
  double drift = 1.0;  ///< the sending ECU's clock
  std::vector<std::size_t> roles;
  std::vector<std::size_t> refs;                  ///< reference instruments in this message
  const can::IntegritySpec* integrity = nullptr;  ///< the configuration's counter and checksum
  std::uint16_t counter = 0;                      ///< the next frame's counter value
};

// Reference instruments a calibration car carries; emitted when the DBC names them. They are
// not input roles: the daemon never reads them, calibrate and the reports do.
enum class RefKind { kFrontShaftTorque, kGnssSpeed };
struct RefSpec {
  const char* message;
  const char* signal;
  RefKind kind;
};
constexpr RefSpec kRefSpecs[] = {
    {"TC_TORQUE_SENSOR", "FRONT_SHAFT_TORQUE", RefKind::kFrontShaftTorque},
    {"GNSS_REF", "GNSS_SPEED", RefKind::kGnssSpeed},
};
struct RefChannel {
  config::SignalSource src;
  RefKind kind;
};

struct Ready {
  double t_s;
  std::size_t msg;
};

}  // namespace

struct Simulator::Impl {
  PlantParams p;
  Scenario sc;
  const config::Config& cfg;
  ClutchActuator act;
  ActuatorController ctl;
  Vehicle veh;
  Rng rng_abs, rng_sens, rng_can;
  std::vector<ToneWheel> abs;
  std::vector<TxMessage> msgs;
  std::vector<RefChannel> refs;
  Rng rng_ref;
  double torque_sensor_filt = 0.0;
  std::vector<Ready> ready;
  double bus_free_s = 0.0;
  std::uint64_t frames = 0;
  std::int64_t steps = 0;
  double dt;
  // scenario progress
  std::size_t seg = 0;
  int rep = 0;
  double seg_t = 0.0;
  bool finished = false, guard_hit = false;
  double v_target = 0.0, drv_integ = 0.0;
  std::vector<bool> event_done;
  // sensor states
  double accel_filt = 0.0, accel_bias = 0.0, yaw_bias = 0.0;
  double ecm_torque = 0.0;
  std::array<double, 2> tp_err{};
  double cam_v_meas = 0.0, volt_meas = 0.0;
  double ctl_timer = 0.0, u_cmd = 0.0;
  double x_c0_nominal;
  DriverInput in;

  Impl(const PlantParams& pp, const Scenario& s, std::uint64_t seed, const config::Config& c)
      : p(pp),
        sc(s),
        cfg(c),
        act(pp.actuator),
        ctl(pp.controller, pp.actuator),
        veh(pp),
        rng_abs(stream(seed, 1)),
        rng_sens(stream(seed, 2)),
        rng_can(stream(seed, 3)),
        rng_ref(stream(seed, 5)),
        dt(pp.actuator_dt_s * pp.actuator_substeps),
        x_c0_nominal(c.actuator.nominal_touchpoint_m) {
    if (sc.wear_per_engagement_um)
      p.actuator.wear_per_engagement_m = *sc.wear_per_engagement_um * 1e-6;
    if (sc.initial_clutch_temp_c) p.clutch.initial_temp_c = *sc.initial_clutch_temp_c;
    act = ClutchActuator(p.actuator);
    veh = Vehicle(p);
    veh.reset(sc.initial_speed_mps, sc.initial_gear);
    act.set_theta2(p.controller.standby_theta2_rad);
    act.set_clutch_temperature(veh.clutch_temperature());
    ctl.reset(p.controller.standby_theta2_rad);
    Rng rng_fixed = stream(seed, 4);
    for (int k = 0; k < 4; ++k) abs.emplace_back(p.sensors, rng_fixed);
    accel_bias = p.sensors.accel_bias_mps2 * (0.5 + rng_fixed.uniform());
    yaw_bias = 0.003 * rng_fixed.normal();
    for (double& e : tp_err) e = p.sensors.pressure_error_kpa * 1e3 * rng_fixed.normal();
    // Messages from the configured input layouts, one per identifier, each from its ECU's clock.
    for (std::size_t r = 0; r < est::kRoleCount; ++r) {
      const auto& role = cfg.inputs[r];
      if (!role.configured) continue;
      auto it = std::find_if(msgs.begin(), msgs.end(), [&](const TxMessage& m) {
        return m.id == role.source.id && m.extended == role.source.extended;
      });
      if (it == msgs.end()) {
        TxMessage m;
        m.id = role.source.id;
        m.extended = role.source.extended;
        m.len = role.source.frame_len;
        m.period_s =
            static_cast<double>(role.source.period_ns > 0 ? role.source.period_ns : 10'000'000) *
            1e-9;
        msgs.push_back(m);
        it = msgs.end() - 1;
      }
      it->period_s = std::min(
          it->period_s,
          static_cast<double>(role.source.period_ns > 0 ? role.source.period_ns : 10'000'000) *
              1e-9);
      it->roles.push_back(r);
    }
    for (TxMessage& m : msgs) {
      m.next_s = rng_fixed.uniform(0.05e-3, m.period_s);
      m.drift = 1.0 + p.sensors.clock_drift_ppm * 1e-6 * rng_fixed.uniform(-1.0, 1.0);
    }
    // Reference instruments, after the inputs and from their own stream, so a DBC without
    // them gives the same drive as before they existed.
    Rng rng_ref_fixed = stream(seed, 6);
    for (const RefSpec& spec : kRefSpecs) {
      std::string why;
      const auto src = config::find_dbc_signal(cfg, spec.message, spec.signal, why);
      if (!src) continue;
      auto it = std::find_if(msgs.begin(), msgs.end(), [&](const TxMessage& m) {
        return m.id == src->id && m.extended == src->extended;
      });
      if (it == msgs.end()) {
        TxMessage m;
        m.id = src->id;
        m.extended = src->extended;
        m.len = src->frame_len;
        m.period_s = static_cast<double>(src->period_ns > 0 ? src->period_ns : 10'000'000) * 1e-9;
        m.next_s = rng_ref_fixed.uniform(0.05e-3, m.period_s);
        m.drift = 1.0 + p.sensors.clock_drift_ppm * 1e-6 * rng_ref_fixed.uniform(-1.0, 1.0);
        msgs.push_back(m);
        it = msgs.end() - 1;
      }
      it->refs.push_back(refs.size());
      refs.push_back({*src, spec.kind});
    }
    // The sender's counter and checksum, as the configuration declares them (`integrity`).
    for (TxMessage& m : msgs)
      for (const config::MessageIntegrity& mi : cfg.integrity)
        if (mi.id == m.id && mi.extended == m.extended) m.integrity = &mi.spec;
    event_done.assign(sc.events.size(), false);
    v_target = sc.initial_speed_mps;
    cam_v_meas = cam_volts_true();
    ecm_torque = veh.engine_torque();
  }

  double cam_drift(double t) const {
    if (sc.cam_drift_v == 0.0) return 0.0;
    return sc.cam_drift_v * std::clamp((t - sc.cam_drift_start_s) / sc.cam_drift_ramp_s, 0.0, 1.0);
  }
  double cam_volts_true() const {
    return p.actuator.cam_sensor_offset_v + p.actuator.cam_sensor_gain_v_per_rad * act.theta2();
  }

  // --- driver and scenario ---
  const Segment& segment() const { return sc.segments[seg]; }

  void advance_segment() {
    seg_t = 0.0;
    drv_integ *= 0.5;
    if (++seg >= sc.segments.size()) {
      seg = 0;
      if (++rep >= sc.repeat) finished = true;
    }
  }

  void drive(double t) {
    const Segment& s = segment();
    in.brake = s.brake;
    in.gear_request = s.gear;
    in.grade_rad = std::atan((s.grade_pct ? *s.grade_pct : sc.grade_pct) / 100.0);
    in.road_mu = s.mu ? *s.mu : sc.mu;
    if (s.speed_mps) {
      // A driver holding a target speed: the target moves at accel_mps2, a PI on speed works
      // the pedal, the brake takes over when well above it.
      const double step = s.accel_mps2 * dt;
      v_target += std::clamp(*s.speed_mps - v_target, -1.5 * step, step);
      const double e = v_target - veh.speed();
      drv_integ = std::clamp(drv_integ + 0.04 * e * dt, -0.2, 0.5);
      const double ff = 0.06 + 0.00035 * v_target * v_target;
      in.pedal = std::clamp(ff + 0.18 * e + drv_integ, 0.0, 1.0);
      in.brake = std::max(s.brake, std::clamp(-0.15 * (e + 0.8), 0.0, 0.6));
      // Stopping: hold the car on the brake once the target is standstill.
      if (*s.speed_mps < 0.1 && v_target < 0.1 && veh.speed() < 2.0)
        in.brake = std::max(in.brake, 0.3);
      if (in.brake > 0.0) in.pedal = 0.0;
    } else {
      const double p0 = s.pedal.value_or(0.0);
      const double p1 = s.pedal_end.value_or(p0);
      in.pedal = p0 + (p1 - p0) * std::clamp(seg_t / s.duration_s, 0.0, 1.0);
      v_target = veh.speed();
    }
    (void)t;
  }

  bool segment_over() const {
    const Segment& s = segment();
    if (seg_t >= s.duration_s - 1e-9) return true;
    if (s.until_speed_above_mps && veh.speed() > *s.until_speed_above_mps) return true;
    if (s.until_speed_below_mps && veh.speed() < *s.until_speed_below_mps) return true;
    return false;
  }

  // --- reference instruments (SI units) ---
  double ref_value(RefKind k) {
    const SensorTruth& sp = p.sensors;
    switch (k) {
      case RefKind::kFrontShaftTorque:
        return (1.0 + sp.torque_sensor_gain_error) * torque_sensor_filt +
               sp.torque_sensor_noise_nm * rng_ref.normal();
      case RefKind::kGnssSpeed:
        return std::max(0.0, veh.speed() + sp.gnss_speed_noise_mps * rng_ref.normal());
    }
    return 0.0;
  }

  // --- sensors as each ECU reports them (SI units) ---
  double role_value(Role r, double t) {
    Rng& n = rng_sens;
    const SensorTruth& sp = p.sensors;
    switch (r) {
      case Role::kWheelSpeedFl:
        return abs[0].measure(t);
      case Role::kWheelSpeedFr:
        return abs[1].measure(t);
      case Role::kWheelSpeedRl:
        return abs[2].measure(t);
      case Role::kWheelSpeedRr:
        return abs[3].measure(t);
      case Role::kAccelX:
        return accel_filt + accel_bias + sp.accel_noise_sd_mps2 * n.normal() +
               sp.accel_vibration_sd_per_mps * std::fabs(veh.speed()) * n.normal();
      case Role::kYawRate:
        return yaw_bias + sp.yaw_noise_sd_radps * n.normal();
      case Role::kSteeringAngle:
        return sp.steer_noise_sd_rad * n.normal();
      case Role::kEngineTorque:
        return (1.0 + sp.engine_torque_gain_error) * ecm_torque + sp.engine_torque_offset_nm +
               sp.engine_torque_noise_nm * n.normal();
      case Role::kTorqueRatio: {
        if (veh.gear() <= 0) return 0.0;
        // The TCM's own converter map (a little flatter than the real one).
        const double tr =
            veh.lockup_engaged() ? 1.0 : 1.0 + 0.93 * (veh.converter_torque_ratio() - 1.0);
        return p.powertrain.gear_ratios[veh.gear()] * tr;
      }
      case Role::kGear:
        return veh.gear();
      case Role::kMotorVoltage:
        return volt_meas;
      case Role::kCamPosition:
        return cam_v_meas;
      case Role::kMotorBrake:
        return act.state().brake_engaged ? 1.0 : 0.0;
      case Role::kClutchPositionRequest:
        // The position the 4WD logic asks its controller for, as a ball position (control
        // mode's reference; docs/touchpoint.md): exact, a request has no sensor noise.
        return act.ball_position_at(ctl.target_theta2());
      case Role::kTirePressureFront:
        return 0.5 * (veh.tire_pressure_pa(0) + veh.tire_pressure_pa(1)) + tp_err[0];
      case Role::kTirePressureRear:
        return 0.5 * (veh.tire_pressure_pa(2) + veh.tire_pressure_pa(3)) + tp_err[1];
      // One TPMS sensor per wheel, with its axle's calibration error (no new random draw: a
      // vehicle's other streams stay as they are).
      case Role::kTirePressureFl:
        return veh.tire_pressure_pa(0) + tp_err[0];
      case Role::kTirePressureFr:
        return veh.tire_pressure_pa(1) + tp_err[0];
      case Role::kTirePressureRl:
        return veh.tire_pressure_pa(2) + tp_err[1];
      case Role::kTirePressureRr:
        return veh.tire_pressure_pa(3) + tp_err[1];
      case Role::kBrakeSwitch:
        return in.brake > p.driveline.brake_switch_threshold ? 1.0 : 0.0;
      case Role::kShiftInProgress:
        return veh.shifting() ? 1.0 : 0.0;
      case Role::kTractionControl:
        return 0.0;  // the plant has no traction control
      // The ECM's crank speed, the TCM's turbine speed and lock-up bit: exact (their tooth
      // counts are fine; the DBC's resolution is the error), no random draw.
      case Role::kEngineSpeed:
        return veh.engine_speed();
      case Role::kTurbineSpeed:
        return veh.turbine_speed();
      case Role::kConverterLocked:
        return veh.lockup_engaged() ? 1.0 : 0.0;
      default:
        return 0.0;
    }
  }

  void update_sensors(double t0) {
    const SensorTruth& sp = p.sensors;
    for (int k = 0; k < 4; ++k) abs[k].advance(t0, dt, veh.wheel_angle(k), rng_abs);
    // The accelerometer on the sprung body reads dv/dt plus gravity along its tilted axis (4.8).
    const double a_meas = veh.accel() + kGravity * std::sin(veh.grade() + veh.pitch());
    accel_filt += (a_meas - accel_filt) * std::min(1.0, dt / sp.accel_tau_s);
    torque_sensor_filt += (veh.front_shaft_torque() - torque_sensor_filt) *
                          std::min(1.0, dt / sp.torque_sensor_tau_s);
  }

  // The ECM's torque model: it trails the real torque by its own filter and misses part of a
  // shift's torque cut (it reports the spark retard it asked for, not all it got).
  void update_ecm(double t_true_uncut, double cut) {
    const double target =
        t_true_uncut > 0.0
            ? t_true_uncut * (1.0 - cut * (1.0 - p.sensors.engine_torque_shift_error))
            : t_true_uncut;
    ecm_torque += (target - ecm_torque) * std::min(1.0, dt / 0.02);
  }

  void schedule_frames(double t_end, Sink& sink) {
    for (std::size_t i = 0; i < msgs.size(); ++i) {
      TxMessage& m = msgs[i];
      while (m.next_s <= t_end) {
        const double jitter = rng_can.uniform(-p.sensors.tx_jitter_s, p.sensors.tx_jitter_s);
        ready.push_back({std::max(0.0, m.next_s + jitter + p.sensors.tx_jitter_s), i});
        m.next_s += m.period_s * m.drift;
      }
    }
    if (ready.empty()) return;
    // Arbitration: in time order, and a frame waits while the bus carries another.
    std::sort(ready.begin(), ready.end(), [&](const Ready& a, const Ready& b) {
      return a.t_s != b.t_s ? a.t_s < b.t_s : msgs[a.msg].id < msgs[b.msg].id;
    });
    for (const Ready& r : ready) {
      const TxMessage& m = msgs[r.msg];
      can::Frame f;
      f.id = m.id;
      f.extended = m.extended;
      f.len = m.len;
      for (std::size_t role : m.roles) {
        const auto& src = cfg.inputs[role].source;
        const double si = role_value(static_cast<Role>(role), r.t_s);
        can::encode(src.layout, f.data.data(), f.len, (si - src.si_offset) / src.si_scale);
      }
      for (std::size_t k : m.refs) {
        const auto& src = refs[k].src;
        const double si = ref_value(refs[k].kind);
        can::encode(src.layout, f.data.data(), f.len, (si - src.si_offset) / src.si_scale);
      }
      if (m.integrity) {
        can::seal_frame(*m.integrity, f, m.counter);
        msgs[r.msg].counter = can::next_counter(m.integrity->counter, m.counter);
      }
      // 8-byte classic frame with stuffing: about 125 bits; 29-bit ids 20 more.
      const double bits = 47.0 + 8.0 * m.len * 1.1 + (m.extended ? 20.0 : 0.0);
      const double start = std::max(r.t_s, bus_free_s);
      bus_free_s = start + bits / p.sensors.bitrate_bps;
      const auto ns = static_cast<std::int64_t>(std::llround(bus_free_s * 1e9 / 1000.0)) * 1000;
      sink.on_frame(kLogEpochNs + ns, f);
      ++frames;
    }
    ready.clear();
  }

  void emit_truth(Sink& sink) {
    TruthRow r;
    r.time_ns = kLogEpochNs + steps * static_cast<std::int64_t>(std::llround(dt * 1e9));
    r.x_ct_m = act.touchpoint();
    r.x_0_m = r.x_ct_m - x_c0_nominal;
    r.x_ct_linear_m = r.x_ct_m + p.actuator.spring_knee_m;
    r.f_n_n = act.normal_force();
    r.t_f_nm = veh.front_shaft_torque();
    r.t_c_nm = veh.clutch_torque();
    r.t_r_nm = veh.rear_shaft_torque();
    r.t_to_nm = veh.transmission_output_torque();
    r.mu_c = r.f_n_n > 0.0 ? veh.clutch_mu() : std::numeric_limits<double>::quiet_NaN();
    r.v_mps = veh.speed();
    r.a_mps2 = veh.accel();
    r.r_ef_m = 0.5 * (veh.effective_radius(0) + veh.effective_radius(1));
    r.r_er_m = 0.5 * (veh.effective_radius(2) + veh.effective_radius(3));
    r.slip_rpm = veh.clutch_slip_radps() * kRpmPerRadps;
    r.clutch_state = r.f_n_n <= 0.0 ? 1 : veh.clutch_locked() ? 2 : 3;
    r.gear = veh.gear();
    for (int k = 0; k < 4; ++k) r.wheel_radps[k] = veh.wheel_speed(k);
    r.x_b_m = act.ball_position();
    r.theta2_rad = act.theta2();
    r.cam_v = cam_volts_true();
    r.motor_v = act.applied_voltage();
    r.current_a = act.state().current_a;
    r.motor_brake = act.state().brake_engaged;
    r.clutch_temp_c = veh.clutch_temperature();
    r.engine_nm = veh.engine_torque();
    r.engine_rpm = veh.engine_speed() * kRpmPerRadps;
    r.pedal = in.pedal;
    r.brake = in.brake;
    r.grade_rad = veh.grade();
    r.road_mu = in.road_mu;
    r.fz_front_n = veh.normal_load(0) + veh.normal_load(1);
    r.fz_rear_n = veh.normal_load(2) + veh.normal_load(3);
    r.kappa_front = 0.5 * (veh.slip_ratio(0) + veh.slip_ratio(1));
    r.kappa_rear = 0.5 * (veh.slip_ratio(2) + veh.slip_ratio(3));
    r.engagements = act.engagements();
    sink.on_truth(r);
  }

  bool step(Sink& sink) {
    if (finished) return false;
    const double t0 = static_cast<double>(steps) * dt;
    if (steps == 0) emit_truth(sink);
    if (t0 >= sc.max_duration_s) {
      finished = guard_hit = true;
      return false;
    }
    for (std::size_t i = 0; i < sc.events.size(); ++i)
      if (!event_done[i] && t0 >= sc.events[i].at_s) {
        event_done[i] = true;
        veh.pothole(sc.events[i].pothole);
      }
    drive(t0);
    const Segment& s = segment();
    // Actuator at 10 kHz, its controller at 1 kHz on the ADC's reading of the cam sensor.
    const double adt = p.actuator_dt_s;
    const SensorTruth& sp = p.sensors;
    for (int k = 0; k < p.actuator_substeps; ++k) {
      ctl_timer -= adt;
      if (ctl_timer <= 0.0) {
        ctl_timer += 1.0 / p.controller.rate_hz;
        const double t = t0 + k * adt;
        cam_v_meas =
            quantize(cam_volts_true() + cam_drift(t) + sp.cam_noise_sd_v * rng_sens.normal(),
                     sp.cam_adc_step_v);
        u_cmd = ctl.update(1.0 / p.controller.rate_hz, cam_v_meas, s.clutch, s.clutch_nm);
      }
      act.step(adt, u_cmd, ctl.brake());
      volt_meas = quantize(act.applied_voltage() + sp.voltage_noise_sd_v * rng_sens.normal(),
                           sp.voltage_adc_step_v);
    }
    veh.step(dt, in, act.normal_force());
    act.set_clutch_temperature(veh.clutch_temperature());
    act.add_slip_energy(veh.clutch_slip_energy_step());
    update_ecm(veh.engine_torque_uncut(), veh.engine_torque_cut());
    update_sensors(t0);
    ++steps;
    const double t1 = static_cast<double>(steps) * dt;
    schedule_frames(t1, sink);
    if (steps % 20 == 0) emit_truth(sink);
    seg_t += dt;
    if (segment_over()) advance_segment();
    return !finished;
  }
};

Simulator::Simulator(const PlantParams& p, const Scenario& s, std::uint64_t seed,
                     const config::Config& cfg)
    : d_(std::make_unique<Impl>(p, s, seed, cfg)) {}
Simulator::~Simulator() = default;

bool Simulator::step(Sink& sink) {
  return d_->step(sink);
}
bool Simulator::run(Sink& sink) {
  while (d_->step(sink)) {
  }
  return !d_->guard_hit;
}
double Simulator::time() const {
  return static_cast<double>(d_->steps) * d_->dt;
}
const Vehicle& Simulator::vehicle() const {
  return d_->veh;
}
const ClutchActuator& Simulator::actuator() const {
  return d_->act;
}
std::uint64_t Simulator::frames() const {
  return d_->frames;
}
std::size_t Simulator::segment_index() const {
  return d_->seg;
}

std::string truth_csv_header() {
  return "t_s,x_ct_mm,x_0_mm,t_f_nm,t_c_nm,t_r_nm,t_to_nm,mu_c,f_n_n,v_mps,a_mps2,r_ef_m,r_er_m,"
         "slip_rpm,clutch_state,gear,x_ct_lin_mm,w_fl_radps,w_fr_radps,w_rl_radps,w_rr_radps,"
         "x_b_mm,theta2_rad,cam_v,motor_v,current_a,motor_brake,clutch_temp_c,engine_nm,"
         "engine_rpm,pedal,brake,grade_rad,road_mu,fz_front_n,fz_rear_n,kappa_front,kappa_rear,"
         "engagements";
}

std::size_t format_truth_row(char* buf, std::size_t size, const TruthRow& r) {
  const std::int64_t t = r.time_ns;
  char mu[32];
  if (std::isfinite(r.mu_c))
    std::snprintf(mu, sizeof mu, "%.5f", r.mu_c);
  else
    std::snprintf(mu, sizeof mu, "nan");
  const int n = std::snprintf(
      buf, size,
      "%lld.%06lld,%.5f,%.5f,%.2f,%.2f,%.2f,%.2f,%s,%.1f,%.4f,%.4f,%.5f,%.5f,%.3f,%d,%d,%.5f,"
      "%.3f,%.3f,%.3f,%.3f,%.5f,%.5f,%.4f,%.3f,%.2f,%d,%.2f,%.1f,%.0f,%.3f,%.3f,%.5f,%.2f,%.0f,"
      "%.0f,%.5f,%.5f,%u\n",
      static_cast<long long>(t / 1'000'000'000), static_cast<long long>(t % 1'000'000'000 / 1000),
      r.x_ct_m * 1e3, r.x_0_m * 1e3, r.t_f_nm, r.t_c_nm, r.t_r_nm, r.t_to_nm, mu, r.f_n_n, r.v_mps,
      r.a_mps2, r.r_ef_m, r.r_er_m, r.slip_rpm, r.clutch_state, r.gear, r.x_ct_linear_m * 1e3,
      r.wheel_radps[0], r.wheel_radps[1], r.wheel_radps[2], r.wheel_radps[3], r.x_b_m * 1e3,
      r.theta2_rad, r.cam_v, r.motor_v, r.current_a, r.motor_brake ? 1 : 0, r.clutch_temp_c,
      r.engine_nm, r.engine_rpm, r.pedal, r.brake, r.grade_rad, r.road_mu, r.fz_front_n,
      r.fz_rear_n, r.kappa_front, r.kappa_rear, r.engagements);
  return n < 0 ? 0 : std::min(static_cast<std::size_t>(n), size - 1);
}

}  // namespace tcestd::sim
