// Vehicle speed from the longitudinal force balance, eqs. (4.5)-(4.11).
#pragma once

#include "tcestd/estimators/torque/vehicle_params.hpp"

namespace tcestd::est {

struct VehicleSpeedParams {
  VehicleParams vehicle;  ///< m, C_a rho_a A_a of (4.6), a_r and b_r of (4.7), g
  /// (N) C_f, C_r of (4.10)-(4.11), linear longitudinal stiffness per axle, Table 4.1: the
  /// speed pair, the torque models' (vehicle) unless configured (docs/torque.md "The speed pair").
  double stiffness_front_n = 2.5e5;
  double stiffness_rear_n = 2.5e5;
  double min_tire_speed_mps = 0.2;  ///< (m/s) below this the slip ratio (4.3) is singular
  /// (s) delay of the wheel speeds behind the vehicle (the ABS speed's window, filter and bus
  /// latency). The published speed is predicted over it, v + lag a_x; the torque models take
  /// (4.11) as it is, at the wheel speeds' own time (docs/torque.md "The speed pair").
  double wheel_speed_lag_s = 0.0;
};

struct VehicleSpeedInput {
  /// Front tire speed r_ef*w_f of (4.11), or v_fc of (4.23) once CTM-3 compensates slip.
  double front_tire_speed_mps = 0.0;
  double rear_tire_speed_mps = 0.0;  ///< r_er*w_r
  double a_x_mps2 = 0.0;             ///< measured acceleration (4.8)
  bool inputs_valid = false;         ///< wheel speeds, radii and acceleration valid
};

struct VehicleSpeedOutput {
  double v_mps = 0.0;          ///< (4.11) at the wheel speeds' time
  double v_current_mps = 0.0;  ///< v_mps + wheel_speed_lag_s a_x: the speed now
  double total_force_n = 0.0;  ///< F of (4.9) at the solved speed
  bool valid = false;          ///< inputs valid, tires turning fast enough for (4.10), a real root
};

class VehicleSpeed {
 public:
  using Params = VehicleSpeedParams;
  explicit VehicleSpeed(const Params& p) : p_(p) {}
  VehicleSpeedOutput step(const VehicleSpeedInput& in) const;
  void reset() {}
  const Params& params() const { return p_; }

 private:
  Params p_;
};

}  // namespace tcestd::est
