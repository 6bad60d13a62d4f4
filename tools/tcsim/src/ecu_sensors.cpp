// The sensors as each ECU reports them (SI units): the ABS tone wheels, the accelerometer, the
// ECM's torque model, the TCM, the actuator's ECU, the TPMS, and the calibration car's
// reference instruments.
#include <algorithm>
#include <cmath>

#include "simulator_impl.hpp"

namespace tcestd::sim {

using est::Role;

// --- reference instruments (SI units) ---
double Simulator::Impl::ref_value(RefKind k) {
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
double Simulator::Impl::role_value(Role r, double t) {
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
    // One TPMS sensor per wheel, with its axle's calibration error (no random draw of its
    // own: a vehicle's other streams are the same with and without these roles).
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

void Simulator::Impl::update_sensors(double t0) {
  const SensorTruth& sp = p.sensors;
  for (int k = 0; k < 4; ++k) abs[k].advance(t0, dt, veh.wheel_angle(k), rng_abs);
  // The accelerometer on the sprung body reads dv/dt plus gravity along its tilted axis (4.8).
  const double a_meas = veh.accel() + kGravity * std::sin(veh.grade() + veh.pitch());
  accel_filt += (a_meas - accel_filt) * std::min(1.0, dt / sp.accel_tau_s);
  torque_sensor_filt +=
      (veh.front_shaft_torque() - torque_sensor_filt) * std::min(1.0, dt / sp.torque_sensor_tau_s);
}

// The ECM's torque model: it trails the real torque by its own filter and misses part of a
// shift's torque cut (it reports the spark retard it asked for, not all it got).
void Simulator::Impl::update_ecm(double t_true_uncut, double cut) {
  const double target =
      t_true_uncut > 0.0 ? t_true_uncut * (1.0 - cut * (1.0 - p.sensors.engine_torque_shift_error))
                         : t_true_uncut;
  ecm_torque += (target - ecm_torque) * std::min(1.0, dt / 0.02);
}

}  // namespace tcestd::sim
