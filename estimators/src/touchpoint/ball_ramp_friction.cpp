#include "tcestd/estimators/touchpoint/ball_ramp_friction.hpp"

#include <cmath>

namespace tcestd::est {

namespace {
double sgn(double x) {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}  // eq. (2.31)
}  // namespace

double BallRampFriction::coulomb_level(double f_n) const {
  return p_.coulomb_n + kinetic_per_load_ * (f_n > 0.0 ? f_n : 0.0);
}

double BallRampFriction::stiction_level(double f_n) const {
  return p_.stiction_n + p_.stiction_per_load * (f_n > 0.0 ? f_n : 0.0);
}

double BallRampFriction::kinetic(double v, double f_n) const {
  const double f_c = coulomb_level(f_n);
  const double f_s = stiction_level(f_n);
  // eq. (2.32), second line; the Stribeck term decays with speed, in (2.33) too
  // (docs/equations.md "Slips in the text").
  const double stribeck =
      std::exp(-std::pow(std::fabs(v / p_.stribeck_velocity_mps), p_.stribeck_exponent));
  return (f_c + (f_s - f_c) * stribeck) * sgn(v) + p_.viscous_n_s_per_m * v;
}

BallRampFrictionResult BallRampFriction::force(double v, double f_n, double f_e) const {
  switch (p_.model) {
    case BallRampFrictionModel::kNone:
      return {0.0, BallRampFrictionBranch::kNone};
    case BallRampFrictionModel::kCoulomb:  // eq. (2.30)
      return {coulomb_level(f_n) * sgn(v), BallRampFrictionBranch::kKinetic};
    case BallRampFrictionModel::kGkf:
    case BallRampFrictionModel::kMgkf:
      break;
  }
  // GKF (2.32) tests v against exactly zero; MGKF (2.33) against the threshold v_0.
  const double v0 = p_.model == BallRampFrictionModel::kMgkf ? p_.static_velocity_mps : 0.0;
  if (std::fabs(v) > v0 || (p_.model == BallRampFrictionModel::kGkf && v != 0.0))
    return {kinetic(v, f_n), BallRampFrictionBranch::kKinetic};
  const double f_s = stiction_level(f_n);
  if (std::fabs(f_e) < f_s) return {-f_e, BallRampFrictionBranch::kStatic};  // stuck
  // At the stiction limit. The text writes F_s sign(v); inside the dead band sign(v) is noise,
  // so the direction the ball is pushed, -sign(F_e), is used: continuous with -F_e at
  // |F_e| = F_s (docs/touchpoint.md).
  return {-f_s * sgn(f_e), BallRampFrictionBranch::kBreakaway};
}

}  // namespace tcestd::est
