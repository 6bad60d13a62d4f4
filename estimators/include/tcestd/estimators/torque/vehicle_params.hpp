// The vehicle's values that several estimators share (Table 4.1, docs/torque.md "Losses at the
// wheels"): configured once under `vehicle` and `tires` (docs/configuration.md), held once in
// PipelineParams::vehicle, and copied whole by share_vehicle (pipeline.hpp) into the Params of
// each estimator that uses them.
#pragma once

namespace tcestd::est {

struct VehicleParams {
  double mass_kg = 2949.0;          ///< (kg) m, Table 4.1
  double gravity_mps2 = 9.80665;    ///< (m/s^2) g
  double front_inertia_kgm2 = 1.6;  ///< (kg m^2) J_f, Table 4.1
  double rear_inertia_kgm2 = 1.6;   ///< (kg m^2) J_r; assumed equal to J_f (not in the text)
  double front_diff_ratio = 3.09;   ///< (1) i_fd, Table 4.1
  double rear_diff_ratio = 3.09;    ///< (1) i_rd, Table 4.1
  /// (1) differential efficiencies while driving: the wheels get eta i_d T of the shaft
  /// torque T. 1 is the text's (4.2), (5.1)-(5.3); docs/torque.md "Losses at the wheels".
  double front_diff_efficiency = 1.0;
  double rear_diff_efficiency = 1.0;
  /// (N) C_f, C_r of the torque models (4.2), (5.1) and the EKF-UI, Table 4.1; the speed
  /// (4.10)-(4.11) has its own pair (VehicleSpeedParams, docs/torque.md "The speed pair").
  double stiffness_front_n = 2.5e5;
  double stiffness_rear_n = 2.5e5;
  /// (m) sigma of the transient slip (R.1)-(R.2) per axle (docs/equations.md): the slip force
  /// lags the slip by sigma / |v|. 0 is the text's quasi-static law (4.3)-(4.4), (5.4)-(5.5).
  double relaxation_length_front_m = 0.0;
  double relaxation_length_rear_m = 0.0;
  double drag_product_kg_per_m = 0.7965;  ///< (kg/m) C_a rho_a A_a of (4.6), Table 4.1
  /// Rolling resistance (4.7) as a moment at each wheel, (a_r + b_r v^2) F_z r per wheel with
  /// the static axle loads, in place of the text's force on the body in (4.9) and (5.6): a
  /// free-rolling wheel then carries no slip force and a driven one carries the moment too.
  bool rolling_at_wheels = false;
  /// (1, s^2/m^2) a_r, b_r of (4.7) (Table 4.1's a_v, b_v) on the body, (4.9) and (5.6); 0 when
  /// (4.7) acts at the wheels.
  double rolling_a = 0.0136;
  double rolling_b_s2_per_m2 = 5.18e-7;
  /// (N, N s^2/m^2) rolling resistance (a_r + b_r v^2) F_z per axle as a moment at its wheels
  /// (times the radius), at the static axle loads when rolling_at_wheels; 0 when (4.7) acts on
  /// the body, the text's.
  double front_rolling_a_n = 0.0;
  double front_rolling_b_n_s2_per_m2 = 0.0;
  double rear_rolling_a_n = 0.0;
  double rear_rolling_b_n_s2_per_m2 = 0.0;
};

}  // namespace tcestd::est
