// Ball-ramp friction of Section 2.5: Coulomb (2.30), GKF (2.32) and MGKF (2.33), with the
// Stribeck term decaying (docs/equations.md "Slips in the text") and the Coulomb and stiction
// levels proportional to the load the ramp carries plus a constant (docs/touchpoint.md "Choices
// where the text is wrong or silent").
//
// Sign convention (that of 2.28): F_f is the friction force as it adds to the clutch normal
// force in the load the actuator feels, T_l1 = c_f (F_N + F_f); it has the sign of the ball
// velocity when kinetic (it resists motion). F_e, the external force of the static branch, is
// defined in docs/touchpoint.md: F_e = F_N - F_a, the clutch spring's push on the ball minus
// the actuator's drive force, so that a stuck ball carries F_f = -F_e = F_a - F_N.
#pragma once

#include <cstdint>

namespace tcestd::est {

enum class BallRampFrictionModel : std::uint8_t { kNone, kCoulomb, kGkf, kMgkf };

/// Which branch of the model produced F_f.
enum class BallRampFrictionBranch : std::uint8_t {
  kNone,      ///< no friction model
  kKinetic,   ///< F_g (or F_c sgn(v) for Coulomb)
  kStatic,    ///< stuck: F_f = -F_e
  kBreakaway  ///< at the stiction limit: |F_e| >= F_s
};

struct BallRampFrictionParams {
  BallRampFrictionModel model = BallRampFrictionModel::kMgkf;
  double coulomb_n = 20.0;           ///< (N) constant part of F_c; assumed
  double coulomb_per_load = 0.01;    ///< (1) F_c per newton of F_N; assumed
  double stiction_n = 30.0;          ///< (N) constant part of F_s; assumed
  double stiction_per_load = 0.015;  ///< (1) F_s per newton of F_N; assumed
  /// (1) share s of stiction_per_load that is the gear train's efficiency loss (2.4, 2.10,
  /// 2.13), a load-proportional friction without a Stribeck drop: the kinetic level per load
  /// is s stiction_per_load + (1 - s) coulomb_per_load (docs/touchpoint.md "The friction at
  /// release speed", (T.3)). 0 is (2.32) with the configured levels.
  double efficiency_share = 0.0;
  double viscous_n_s_per_m = 2.0e3;       ///< (N s/m) F_v; assumed
  double stribeck_velocity_mps = 1.0e-3;  ///< (m/s) v_s; assumed
  double stribeck_exponent = 2.0;         ///< (1) delta, typically 1 or 2
  double static_velocity_mps = 5.0e-4;    ///< (m/s) v_0 of (2.33), the text's value
};

struct BallRampFrictionResult {
  double f_f_n = 0.0;  ///< (N) F_f
  BallRampFrictionBranch branch = BallRampFrictionBranch::kNone;
};

class BallRampFriction {
 public:
  using Params = BallRampFrictionParams;
  explicit BallRampFriction(const Params& p)
      : p_(p),
        // (T.3): the efficiency's share of the per-load level keeps its static value at speed.
        kinetic_per_load_(p.efficiency_share * p.stiction_per_load +
                          (1.0 - p.efficiency_share) * p.coulomb_per_load) {}
  const Params& params() const { return p_; }

  /// (N) Coulomb level F_c and stiction level F_s at normal force F_N, each a constant plus a
  /// part proportional to F_N (docs/touchpoint.md "Choices where the text is wrong or silent").
  double coulomb_level(double f_n) const;
  double stiction_level(double f_n) const;
  /// (N) F_g of (2.32)/(2.33): the kinetic friction at ball velocity v.
  double kinetic(double v_mps, double f_n) const;

  /// F_f for ball velocity v, clutch normal force F_N and external force F_e.
  BallRampFrictionResult force(double v_mps, double f_n, double f_e) const;

 private:
  Params p_;
  double kinetic_per_load_;  ///< (1) F_c per newton of F_N, (T.3)
};

}  // namespace tcestd::est
