// The corrections that turn CTM-1 into CTM-2 and CTM-3 (Sections 4.3.2-4.3.3), and the
// acceleration-phase detector that decides where they (and the EKF-UI) apply.
#pragma once

#include <cstdint>

#include "tcestd/estimators/torque/clutch_state.hpp"

namespace tcestd::est {

/// Acceleration phase: the dissertation's "accelerating" of (4.18) and the window where its
/// estimators run (4.4, 5.5.2). On when the low-passed a_x exceeds `on_mps2`, off when it falls
/// below `off_mps2` or the brake is applied (docs/torque.md, "The acceleration-phase gate").
struct AccelPhaseParams {
  double on_mps2 = 0.15;       ///< (m/s^2) filtered a_x above this starts a phase
  double off_mps2 = 0.05;      ///< (m/s^2) filtered a_x below this ends it
  double filter_tau_s = 0.05;  ///< (s) first-order low-pass on a_x for the decision only
  double max_dt_s = 0.1;       ///< (s) a longer gap restarts the filter
};

struct AccelPhaseInput {
  std::int64_t time_ns = 0;
  double a_x_mps2 = 0.0;
  bool a_x_valid = false;
  bool brake = false;  ///< brake switch on (or unknown: then false)
};

struct AccelPhaseOutput {
  bool accelerating = false;
  double a_x_filtered_mps2 = 0.0;
  bool valid = false;  ///< a_x valid and finite: the decision and the filtered a_x are made
};

class AccelerationPhase {
 public:
  using Params = AccelPhaseParams;
  explicit AccelerationPhase(const Params& p) : p_(p) {}
  AccelPhaseOutput step(const AccelPhaseInput& in);
  void reset();
  const Params& params() const { return p_; }

 private:
  Params p_;
  bool have_ = false;
  bool on_ = false;
  double a_f_ = 0.0;
  std::int64_t last_ns_ = 0;
};

/// CTM-2: the quadratic acceleration compensation of the effective radii, (4.18)-(4.19),
/// dr_i = n_i1 a_x^2 + n_i2 a_x + n_i3 while accelerating. The coefficients are free in sign
/// (docs/torque.md "Choices where the text is wrong or silent"); the defaults are the text's
/// (4.27): n_f1 = 3e-4, all others 0, and (4.31) is the rear n_r1.
struct RadiusCompensationParams {
  double n_f1_s4_per_m = 3e-4;  ///< (s^4/m) front quadratic coefficient, (4.27)
  double n_f2_s2 = 0.0;         ///< (s^2) front linear coefficient
  double n_f3_m = 0.0;          ///< (m) front constant
  double n_r1_s4_per_m = 0.0;   ///< (s^4/m) rear quadratic coefficient, (4.31)
  double n_r2_s2 = 0.0;         ///< (s^2)
  double n_r3_m = 0.0;          ///< (m)
};

struct RadiusCompensationOutput {
  double r_efc_m = 0.0;
  double r_erc_m = 0.0;
  bool valid = false;
};

class RadiusCompensation {
 public:
  using Params = RadiusCompensationParams;
  explicit RadiusCompensation(const Params& p) : p_(p) {}
  RadiusCompensationOutput step(double r_ef_m, double r_er_m, double a_x_mps2,
                                bool accelerating) const;
  void reset() {}
  const Params& params() const { return p_; }

 private:
  Params p_;
};

/// CTM-3: the slip-speed compensation of the front tire speed, (4.22)-(4.23) read as (5.10):
/// Delta v_f = k r_efc Delta_omega / i_fd, with Delta_omega the propeller-shaft slip speed of
/// (4.20) in rad/s and k the text's 1/2 (docs/equations.md "Slips in the text"). So that one filter
/// moves between overtaken and slip without a jump, the compensation enters through a weight that
/// ramps between 0 (overtaken) and 1 (slip) over `blend_time_s` (docs/torque.md).
struct SlipCompensationParams {
  double slip_speed_factor = 0.5;  ///< (1) the 1/2 of (4.22)/(5.10)
  VehicleParams vehicle;           ///< i_fd of (4.22)
  double blend_time_s = 0.1;       ///< (s) time for the weight to move from 0 to 1; 0: switch
  double max_dt_s = 0.1;           ///< (s) a longer gap sets the weight to its target
};

struct SlipCompensationInput {
  std::int64_t time_ns = 0;
  double slip_radps = 0.0;  ///< w_r i_rd - w_f i_fd (rad/s), (4.20)
  double r_efc_m = 0.0;
  ClutchState clutch = ClutchState::kUnknown;
};

struct SlipCompensationOutput {
  double weight = 0.0;         ///< 0 overtaken .. 1 slip
  double slip_radps = 0.0;     ///< weight * Delta_omega: the known input u_3 of the slip variant
  double delta_v_f_mps = 0.0;  ///< (4.22) with the weight
  bool valid = false;          ///< the slip speed was finite: slip_radps and delta_v_f_mps made
};

class SlipCompensation {
 public:
  using Params = SlipCompensationParams;
  explicit SlipCompensation(const Params& p) : p_(p) {}
  SlipCompensationOutput step(const SlipCompensationInput& in);
  void reset();
  const Params& params() const { return p_; }

 private:
  Params p_;
  bool have_ = false;
  double weight_ = 0.0;
  std::int64_t last_ns_ = 0;
};

}  // namespace tcestd::est
