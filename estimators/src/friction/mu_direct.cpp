#include "tcestd/estimators/friction/mu_direct.hpp"

#include <cmath>

namespace tcestd::est {

MuDirectOutput MuDirect::step(const MuDirectInput& in) {
  MuDirectOutput out;
  // The window of (6.3): the clutch slips, so T_c = n_c mu F_N R_ceff (6.1) holds with the
  // kinetic mu; a locked clutch transmits less than its capacity and says nothing about mu.
  if (!in.slipping || !std::isfinite(in.slip_rpm) || std::fabs(in.slip_rpm) < p_.min_slip_rpm)
    out.health |= mu_direct_health::kNotSlipping;
  if (!in.f_n_valid || !std::isfinite(in.f_n_n) || in.f_n_n < p_.min_normal_force_n)
    out.health |= mu_direct_health::kLowForce;
  if (!in.t_c_valid || !std::isfinite(in.t_c_nm)) out.health |= mu_direct_health::kNoTorque;
  if (out.health == 0) {
    const double mu = in.t_c_nm / (p_.geometry.torque_arm_m() * in.f_n_n);  // eq. (6.3)
    if (std::isfinite(mu) && mu >= p_.min_mu && mu <= p_.max_mu) {
      held_ = mu;
      out.fresh = true;
      out.health |= mu_direct_health::kFresh;
    } else {
      out.health |= mu_direct_health::kImplausible;
    }
  }
  out.mu = held_;
  out.valid = std::isfinite(held_);
  if (out.valid && !out.fresh) out.health |= mu_direct_health::kHeld;
  return out;
}

}  // namespace tcestd::est
