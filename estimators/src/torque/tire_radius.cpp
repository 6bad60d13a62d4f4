#include "tcestd/estimators/torque/tire_radius.hpp"

#include <cmath>

namespace tcestd::est {

double TireRadius::vertical_stiffness(double pressure_pa, double a, double b) const {
  // eq. (4.16): k = t_p a p + b with p in kPa (t_p already lumps AR, S_N and D_R).
  const double p_kpa = pressure_pa * 1e-3;
  return (p_.lumped_tire_param * a * p_kpa + b) * p_.stiffness_unit_n_per_m;
}

TireRadiusOutput TireRadius::step(const TireRadiusInput& in) const {
  TireRadiusOutput out;
  // Static axle loads, eqs. (4.14)-(4.15); pitch is neglected in CTM-1. Each axle carries
  // two tires, and (4.13) is a per-tire relation.
  const double wheelbase = p_.cg_to_front_axle_m + p_.cg_to_rear_axle_m;
  const double weight = p_.vehicle.mass_kg * p_.vehicle.gravity_mps2;
  const double fz_front_tire = 0.5 * weight * p_.cg_to_rear_axle_m / wheelbase;
  const double fz_rear_tire = 0.5 * weight * p_.cg_to_front_axle_m / wheelbase;

  const bool pf_ok =
      in.pressure_front_valid && std::isfinite(in.pressure_front_pa) && in.pressure_front_pa > 0.0;
  const bool pr_ok =
      in.pressure_rear_valid && std::isfinite(in.pressure_rear_pa) && in.pressure_rear_pa > 0.0;
  out.front_from_nominal = !pf_ok;
  out.rear_from_nominal = !pr_ok;
  const double pf = pf_ok ? in.pressure_front_pa : p_.nominal_pressure_front_pa;
  const double pr = pr_ok ? in.pressure_rear_pa : p_.nominal_pressure_rear_pa;

  const double kf = vertical_stiffness(pf, p_.stiffness_a_front, p_.stiffness_b_front);
  const double kr = vertical_stiffness(pr, p_.stiffness_a_rear, p_.stiffness_b_rear);
  if (!(kf > 0.0) || !(kr > 0.0)) return out;
  out.deflection_front_m = fz_front_tire / kf;  // eq. (4.13)
  out.deflection_rear_m = fz_rear_tire / kr;
  out.r_ef_m = p_.undeformed_radius_front_m - out.deflection_front_m / 3.0;  // eq. (4.12)
  out.r_er_m = p_.undeformed_radius_rear_m - out.deflection_rear_m / 3.0;
  out.valid = out.r_ef_m > 0.0 && out.r_er_m > 0.0;
  return out;
}

}  // namespace tcestd::est
