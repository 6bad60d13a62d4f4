// Effective tire radius from inflation pressure, eqs. (4.12)-(4.17) (CTM-1, Section 4.3.1.3).
#pragma once

#include <cstdint>

#include "tcestd/estimators/torque/vehicle_params.hpp"

namespace tcestd::est {

struct TireRadiusParams {
  double undeformed_radius_front_m = 0.407;  ///< (m) r_wf; assumed: 275/65R18 (not in the text)
  double undeformed_radius_rear_m = 0.407;   ///< (m) r_wr; assumed
  double lumped_tire_param = 507.94;         ///< (1) t_p of (4.16), Table 4.1
  double stiffness_a_front = 4.5e-4;         ///< (1) a_f of (4.16), Table 4.1
  double stiffness_b_front = 3.45;           ///< (1) b_f of (4.16), Table 4.1
  double stiffness_a_rear = 4.5e-4;          ///< (1) a_r of (4.16), Table 4.1
  double stiffness_b_rear = 3.45;            ///< (1) b_r of (4.16), Table 4.1
  /// (N/m) unit of the value (4.16) yields. The text gives none; read as kgf/mm it puts a
  /// loaded tire's deflection at 14 mm, inside the plausible 10-30 mm (docs/equations.md).
  double stiffness_unit_n_per_m = 9806.65;
  double nominal_pressure_front_pa =
      240e3;                                ///< (Pa) used when no pressure signal is valid; assumed
  double nominal_pressure_rear_pa = 240e3;  ///< (Pa) assumed
  VehicleParams vehicle;                    ///< m and g of the static loads (4.14)-(4.15)
  double cg_to_front_axle_m = 1.60;         ///< (m) L_f; assumed
  double cg_to_rear_axle_m = 1.95;          ///< (m) L_r; assumed
};

struct TireRadiusInput {
  double pressure_front_pa = 0.0;
  bool pressure_front_valid = false;
  double pressure_rear_pa = 0.0;
  bool pressure_rear_valid = false;
};

struct TireRadiusOutput {
  double r_ef_m = 0.0;              ///< effective front radius (4.12)
  double r_er_m = 0.0;              ///< effective rear radius (4.12)
  double deflection_front_m = 0.0;  ///< z_f (4.13)
  double deflection_rear_m = 0.0;   ///< z_r (4.13)
  bool front_from_nominal = false;  ///< no valid pressure: nominal pressure used
  bool rear_from_nominal = false;
  bool valid = false;  ///< false when the parameters give a non-positive stiffness or radius
};

class TireRadius {
 public:
  using Params = TireRadiusParams;
  explicit TireRadius(const Params& p) : p_(p) {}
  TireRadiusOutput step(const TireRadiusInput& in) const;
  void reset() {}
  const Params& params() const { return p_; }

  /// Vertical stiffness (N/m) of one tire at a pressure, eq. (4.16).
  double vertical_stiffness(double pressure_pa, double a, double b) const;

 private:
  Params p_;
};

}  // namespace tcestd::est
