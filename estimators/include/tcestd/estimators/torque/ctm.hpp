// The clutch torque equation of CTM-1 (4.2)-(4.4) and of CTM-2/3 (4.25)-(4.26): tire dynamics
// with the linear tire force. CTM-1 feeds it the static radius and the speed of (4.11); CTM-2
// the compensated radius of (4.18); CTM-3 also the front slip speed Delta v_f of (4.22), so
// that the front tire speed is v_fc of (4.23) and the speed is that of (4.24) (pipeline.cpp).
#pragma once

#include <cstdint>

#include "tcestd/estimators/torque/clutch_state.hpp"
#include "tcestd/estimators/torque/transient_slip.hpp"
#include "tcestd/estimators/torque/vehicle_params.hpp"

namespace tcestd::est {

struct CtmParams {
  /// J_f, i_fd, C_f, eta_fd (the wheels get eta_fd i_fd T_f), the front axle's rolling
  /// moment (times r_ef) and the front relaxation length (R.1) of the vehicle.
  VehicleParams vehicle;
  double min_speed_mps = 1.0;  ///< (m/s) below this T_f is not computed (slip ratio singular)
  /// (s) time constant of the first-order filter on the wheel-speed difference that gives
  /// w_f-dot; assumed, see docs/equations.md.
  double accel_filter_tau_s = 0.04;
  double max_dt_s = 0.1;  ///< (s) a longer gap between steps restarts the derivative
};

struct CtmInput {
  std::int64_t time_ns = 0;
  double w_f_radps = 0.0;
  double r_ef_m = 0.0;
  double v_mps = 0.0;
  double delta_v_f_mps = 0.0;  ///< Delta v_f of (4.22); 0 for CTM-1 and CTM-2
  bool inputs_valid = false;   ///< wheel speeds, radius and speed all valid
  ClutchState clutch = ClutchState::kUnknown;
};

struct CtmOutput {
  double t_f_nm = 0.0;
  double slip_ratio_front = 0.0;  ///< lambda_f of (4.3), transient (R.1) when sigma_f > 0
  double w_f_dot_radps2 = 0.0;
  bool valid = false;
};

class CtmTorque {
 public:
  using Params = CtmParams;
  explicit CtmTorque(const Params& p)
      : p_(p), slip_(TransientSlipParams{p.vehicle.relaxation_length_front_m}) {}
  CtmOutput step(const CtmInput& in);
  void reset();
  const Params& params() const { return p_; }

 private:
  Params p_;
  TransientSlip slip_;
  bool have_prev_ = false;
  std::int64_t prev_time_ns_ = 0;
  double prev_w_f_ = 0.0;
  double w_f_dot_ = 0.0;
};

}  // namespace tcestd::est
