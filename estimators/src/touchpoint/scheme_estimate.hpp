// What both touchpoint schemes publish from their estimate theta of d (2.16)/(2.27): x_ct by
// (2.16), its SD, and the convergence rule (docs/touchpoint.md "Health").
#pragma once

#include <cstdint>

#include "tcestd/estimators/touchpoint/actuator_model.hpp"

namespace tcestd::est::detail {

/// Fills d, x_ct, its SD (from the SD of theta, sd_nm), the sample count and convergence:
/// converged while at least min_samples updates were made and the SD is below converged_sd_m;
/// valid (kept in `valid`) from the first convergence on.
template <class SchemeOutput, class SchemeParams>
void publish_estimate(SchemeOutput& out, const ActuatorModel& model, const SchemeParams& p,
                      double theta_nm, double sd_nm, std::uint32_t samples, bool& valid) {
  out.d_nm = theta_nm;
  out.x_ct_m = model.touchpoint_from_d(theta_nm);
  out.sd_m = sd_nm / model.d_per_touchpoint_nm_per_m();
  out.samples = samples;
  out.converged = samples >= p.min_samples && out.sd_m < p.converged_sd_m;
  valid = valid || out.converged;
  out.valid = valid;
}

}  // namespace tcestd::est::detail
