// Direct clutch friction coefficient, Chapter 6: T_c = n_c mu_c F_N R_ceff (6.1), the mean
// effective radius R_ceff = (R_ci + R_co)/2 (6.2), and mu_c = T_c / (n_c F_N R_ceff) (6.3),
// evaluated only while the clutch slips and F_N is above a floor; outside that window the last
// value is held and flagged.
#pragma once

#include <cstdint>
#include <limits>

namespace tcestd::est {

/// Clutch geometry of (6.1)-(6.2). tcsim's plant: n_c = 12, R_ci = 54 mm, R_co = 70 mm.
struct ClutchGeometry {
  double surfaces = 12.0;         ///< (1) n_c, engaged friction surfaces
  double inner_radius_m = 0.054;  ///< (m) R_ci
  double outer_radius_m = 0.070;  ///< (m) R_co
  /// (m) R_ceff of (6.2).
  double effective_radius_m() const { return 0.5 * (inner_radius_m + outer_radius_m); }
  /// (m) n_c R_ceff: torque per newton of normal force per unit mu, (6.1).
  double torque_arm_m() const { return surfaces * effective_radius_m(); }
};

struct MuDirectParams {
  ClutchGeometry geometry;
  double min_normal_force_n = 300.0;  ///< (N) below this F_N, (6.3) is not evaluated
  double min_slip_rpm = 1.0;          ///< (rpm) |slip| below this is not slipping
  double min_mu = 0.01;               ///< (1) plausibility: outside [min_mu, max_mu] rejected
  double max_mu = 0.5;                ///< (1)
};

/// Bits of MuDirectOutput::health.
namespace mu_direct_health {
inline constexpr std::uint8_t kFresh = 1u << 0;        ///< computed at this tick from (6.3)
inline constexpr std::uint8_t kHeld = 1u << 1;         ///< value held from an earlier tick
inline constexpr std::uint8_t kNotSlipping = 1u << 2;  ///< outside the slip window
inline constexpr std::uint8_t kLowForce = 1u << 3;     ///< F_N below the floor (or invalid)
inline constexpr std::uint8_t kNoTorque = 1u << 4;     ///< no valid T_c (or it is the table's own)
inline constexpr std::uint8_t kImplausible = 1u << 5;  ///< (6.3) outside [min_mu, max_mu]
}  // namespace mu_direct_health

struct MuDirectInput {
  std::int64_t time_ns = 0;
  double t_c_nm = 0.0;  ///< clutch torque (T_f of Ch. 4-5)
  bool t_c_valid = false;
  double f_n_n = 0.0;  ///< clutch normal force k_c (x_b - x_ct)
  bool f_n_valid = false;
  double slip_rpm = 0.0;  ///< clutch slip speed
  bool slipping = false;  ///< the clutch-state detector says "slip"
};

struct MuDirectOutput {
  double mu = std::numeric_limits<double>::quiet_NaN();  ///< (1) fresh or held mu_c
  bool fresh = false;  ///< (6.3) evaluated at this tick: a sample the table may learn from
  bool valid = false;  ///< a value (fresh or held) is available
  std::uint8_t health = 0;
};

class MuDirect {
 public:
  using Params = MuDirectParams;
  explicit MuDirect(const Params& p) : p_(p) {}
  MuDirectOutput step(const MuDirectInput& in);
  void reset() { held_ = std::numeric_limits<double>::quiet_NaN(); }
  const Params& params() const { return p_; }

 private:
  Params p_;
  double held_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace tcestd::est
