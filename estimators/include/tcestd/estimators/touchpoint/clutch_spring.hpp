// The clutch pack's spring: (2.11) with a soft first contact (a knee) and a progression.
//
// (2.11) is F_N = k_c (x_b - x_ct), straight from the touchpoint. A real pack is soft at first
// contact (separator springs, plate waviness) and reaches k_c only beyond a knee e_k, and its
// discs stiffen as they flatten (the progression k_c2):
//   F_N(e) = k_c (e - e_k (1 - e^{-e/e_k})) (1 + k_c2 e),  e = x_b - x_ct > 0;  0 for e <= 0.
// The slope is 0 at contact and k_c beyond a few e_k, where the force is k_c (e - e_k): a
// straight spring fitted there starts at x_ct + e_k, the touchpoint (2.11) reports. With
// e_k = 0 and k_c2 = 0 this is (2.11) (docs/touchpoint.md, "The physical touchpoint").
#pragma once

#include <cmath>

#include "tcestd/estimators/touchpoint/actuator_params.hpp"

namespace tcestd::est {

/// (m) what the knee takes off the compression: F_N = k_c (e + departure) (1 + k_c2 e), the
/// departure -e_k (1 - e^{-e/e_k}) for e > 0; 0 without a knee or off the clutch.
inline double clutch_knee_departure_m(const ActuatorParams& a, double e_m) {
  const double ek = a.clutch_spring_knee_m;
  if (!(ek > 0.0) || !(e_m > 0.0)) return 0.0;
  return -ek * -std::expm1(-e_m / ek);
}

/// (N) F_N at the compression e = x_b - x_ct (the formula above); 0 off the clutch.
inline double clutch_normal_force_n(const ActuatorParams& a, double e_m) {
  if (!(e_m > 0.0)) return 0.0;
  return a.clutch_stiffness_n_per_m * (e_m + clutch_knee_departure_m(a, e_m)) *
         (1.0 + a.clutch_spring_progression_per_m * e_m);
}

}  // namespace tcestd::est
