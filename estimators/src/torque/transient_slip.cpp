#include "tcestd/estimators/torque/transient_slip.hpp"

#include <algorithm>
#include <cmath>

namespace tcestd::est {

double TransientSlip::step(std::int64_t time_ns, double steady, double speed_mps) {
  const double dt = static_cast<double>(time_ns - last_ns_) * 1e-9;
  if (!have_ || !(p_.relaxation_length_m > 0.0) || !(dt > 0.0) || dt > p_.max_dt_s) {
    k_ = steady;
  } else {
    // (R.2): the time constant sigma / |V| with |V| kept off zero.
    k_ += relaxation_gain(dt, speed_mps, p_.relaxation_length_m, p_.min_speed_mps) * (steady - k_);
  }
  have_ = true;
  last_ns_ = time_ns;
  return k_;
}

}  // namespace tcestd::est
