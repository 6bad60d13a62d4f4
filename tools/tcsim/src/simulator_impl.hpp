// The simulator's state (simulator.hpp Simulator::Impl) and the steps that work on it, each
// in a file of its own: the driver (driver.cpp), the sensors as the ECUs report them
// (ecu_sensors.cpp), the frames on the bus (can_bus.cpp) and the truth rows (truth_row.cpp);
// simulator.cpp sets it up and runs the step.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tcestd/can/integrity.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/tcsim/actuator.hpp"
#include "tcestd/tcsim/params.hpp"
#include "tcestd/tcsim/rng.hpp"
#include "tcestd/tcsim/scenario.hpp"
#include "tcestd/tcsim/simulator.hpp"
#include "tcestd/tcsim/vehicle.hpp"
#include "tone_wheel.hpp"

namespace tcestd::sim {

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
struct RefChannel {
  config::SignalSource src;
  RefKind kind;
};

struct Ready {
  double t_s;
  std::size_t msg;
};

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

  Impl(const PlantParams& pp, const Scenario& s, std::uint64_t seed, const config::Config& c);
  // The messages of the configured input layouts and of the reference instruments the DBC
  // names (can_bus.cpp).
  void add_messages(Rng& rng_fixed, std::uint64_t seed);

  double cam_drift(double t) const {
    if (sc.cam_drift_v == 0.0) return 0.0;
    return sc.cam_drift_v * std::clamp((t - sc.cam_drift_start_s) / sc.cam_drift_ramp_s, 0.0, 1.0);
  }
  double cam_volts_true() const {
    return p.actuator.cam_sensor_offset_v + p.actuator.cam_sensor_gain_v_per_rad * act.theta2();
  }

  // --- driver and scenario (driver.cpp) ---
  const Segment& segment() const { return sc.segments[seg]; }
  void advance_segment();
  void drive(double t);
  bool segment_over() const;

  // --- sensors as each ECU reports them (ecu_sensors.cpp) ---
  double ref_value(RefKind k);
  double role_value(est::Role r, double t);
  void update_sensors(double t0);
  void update_ecm(double t_true_uncut, double cut);

  // --- the bus (can_bus.cpp) and the truth (truth_row.cpp) ---
  void schedule_frames(double t_end, Sink& sink);
  void emit_truth(Sink& sink);

  bool step(Sink& sink);
};

}  // namespace tcestd::sim
