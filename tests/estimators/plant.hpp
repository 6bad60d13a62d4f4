// A simulated linear-tire plant for the torque tests: the propulsion model of Section 5.2
// (5.1)-(5.7) integrated in fine steps, with measurement noise. Not the test track (tcsim):
// it is the filter's own model, so the filter's claims can be checked against it exactly.
#pragma once

#include <cmath>
#include <random>

#include "tcestd/estimators/torque/ekf_ui.hpp"

namespace tcestd::test {

struct LinearTirePlant {
  est::ekf_ui::ModelParams m;
  double r_f = 0.4, r_r = 0.4;
  double w_f = 0.0, w_r = 0.0, v = 0.0;  // true state

  void start(double v0, double t_f, double t_to) {
    // Start at the quasi-static slip the torques demand, so no wheel transient.
    v = v0;
    const double f_f = t_f * m.vehicle.front_diff_ratio / r_f;
    const double f_r = (t_to - t_f) * m.vehicle.rear_diff_ratio / r_r;
    w_f = v / (r_f * (1.0 - f_f / m.vehicle.stiffness_front_n));
    w_r = v / (r_r * (1.0 - f_r / m.vehicle.stiffness_rear_n));
  }
  // Integrate dt with n substeps of semi-implicit Euler on the stiff wheel modes (the tire
  // slip time constant is a fraction of a millisecond).
  void advance(double dt, double t_f, double t_to, int n = 200) {
    const double h = dt / n;
    for (int i = 0; i < n; ++i) {
      const double f_f = m.vehicle.stiffness_front_n * (1.0 - v / (r_f * w_f));
      const double f_r = m.vehicle.stiffness_rear_n * (1.0 - v / (r_r * w_r));
      const double res = 0.5 * m.vehicle.drag_product_kg_per_m * v * v +
                         (m.vehicle.rolling_a + m.vehicle.rolling_b_s2_per_m2 * v * v) *
                             m.vehicle.mass_kg * m.vehicle.gravity_mps2;
      const double dwf =
          (t_f * m.vehicle.front_diff_ratio - f_f * r_f) / m.vehicle.front_inertia_kgm2;
      const double dwr =
          ((t_to - t_f) * m.vehicle.rear_diff_ratio - f_r * r_r) / m.vehicle.rear_inertia_kgm2;
      const double dv = (f_f + f_r - res) / m.vehicle.mass_kg;
      w_f += h * dwf;
      w_r += h * dwr;
      v += h * dv;
    }
  }
};

}  // namespace tcestd::test
