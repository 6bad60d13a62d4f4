// Vehicle speed from the longitudinal force balance, eqs. (4.5)-(4.11), and with the transient
// tire (R.1)-(R.2) the balance of the lagged slip forces (R.3) (docs/equations.md).
#pragma once

#include <cstdint>

#include "tcestd/estimators/torque/vehicle_params.hpp"

namespace tcestd::est {

struct VehicleSpeedParams {
  /// m, C_a rho_a A_a of (4.6), a_r and b_r of (4.7), g, and the relaxation lengths of (R.1)
  VehicleParams vehicle;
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
  std::int64_t time_ns = 0;          ///< the tick's time: the lag (R.2) runs over it
};

struct VehicleSpeedOutput {
  double v_mps = 0.0;          ///< (4.11) at the wheel speeds' time
  double v_current_mps = 0.0;  ///< v_mps + wheel_speed_lag_s a_x: the speed now
  double total_force_n = 0.0;  ///< F of (4.9) at the solved speed
  /// The slips (4.3) the tires carry at the solved speed: the transient ones (R.2) when a
  /// relaxation length is configured, else the quasi-static ones.
  double slip_front = 0.0, slip_rear = 0.0;
  bool valid = false;  ///< inputs valid, tires turning fast enough for (4.10), a real root
};

class VehicleSpeed {
 public:
  using Params = VehicleSpeedParams;
  explicit VehicleSpeed(const Params& p) : p_(p) {}
  VehicleSpeedOutput step(const VehicleSpeedInput& in);
  /// The next step starts relaxed (the transient slips at the quasi-static solution).
  void reset() { have_ = false; }
  const Params& params() const { return p_; }

 private:
  Params p_;
  bool have_ = false;  ///< the transient slips below hold the last step's
  std::int64_t last_ns_ = 0;
  double last_v_ = 0.0;
  double slip_f_ = 0.0, slip_r_ = 0.0;
};

}  // namespace tcestd::est
