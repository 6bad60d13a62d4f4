// The simulator's set-up (the plant, its sensors' fixed errors, the messages) and its 0.5 ms
// step: the scenario's events, the driver, the actuator and its controller at 10 kHz and
// 1 kHz, the driveline, the sensors, the frames and the truth.
#include "tcestd/tcsim/simulator.hpp"

#include <cmath>
#include <memory>

#include "simulator_impl.hpp"
#include "tcestd/tcsim/rng.hpp"

namespace tcestd::sim {

namespace {

double quantize(double v, double step) {
  return std::round(v / step) * step;
}

}  // namespace

Simulator::Impl::Impl(const PlantParams& pp, const Scenario& s, std::uint64_t seed,
                      const config::Config& c)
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
  if (sc.home_at_start) p.controller.home_at_start = *sc.home_at_start;
  ctl = ActuatorController(p.controller, p.actuator);
  act = ClutchActuator(p.actuator);
  veh = Vehicle(p);
  veh.reset(sc.initial_speed_mps, sc.initial_gear);
  act.set_theta2(p.controller.standby_theta2_rad);
  act.set_clutch_temperature(veh.clutch_temperature());
  ctl.reset(p.controller.standby_theta2_rad);
  if (p.controller.home_at_start) ctl.start_homing();
  Rng rng_fixed = stream(seed, 4);
  for (int k = 0; k < 4; ++k) abs.emplace_back(p.sensors, rng_fixed);
  accel_bias = p.sensors.accel_bias_mps2 * (0.5 + rng_fixed.uniform());
  yaw_bias = 0.003 * rng_fixed.normal();
  for (double& e : tp_err) e = p.sensors.pressure_error_kpa * 1e3 * rng_fixed.normal();
  add_messages(rng_fixed, seed);
  event_done.assign(sc.events.size(), false);
  v_target = sc.initial_speed_mps;
  cam_v_meas = cam_volts_true();
  ecm_torque = veh.engine_torque();
}

bool Simulator::Impl::step(Sink& sink) {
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
      cam_v_meas = quantize(cam_volts_true() + cam_drift(t) + sp.cam_noise_sd_v * rng_sens.normal(),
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
}  // namespace tcestd::sim
