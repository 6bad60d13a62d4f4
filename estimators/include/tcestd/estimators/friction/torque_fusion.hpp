// Fused clutch torque (beyond the dissertation, docs/friction.md "Fused torque"): the tire
// side (T_f from Ch. 4-5, the EKF-UI's with its sigma) and the clutch side (the table's
// n_c mu F_N R_ceff of (6.1)) are two estimates of one torque. The tire-side estimate is the
// prior and the table's torque a second measurement of it, one scalar Kalman update per tick:
//   R_t = sd_table^2 + b^2,  K = sd_f^2 / (sd_f^2 + R_t),
//   T = T_f + K (T_table - T_f),  sd^2 = (1 - K) sd_f^2.                     (F.1)
// The table's own SD (from its information matrix, sigma_e sqrt(phi R^-1 phi)) says how well
// the table fits its samples, not how far it is from the truth: it inherits the bias of the
// T_f and F_N it learned from. b^2 is that bias variance, estimated from the disagreement
// d = T_f - T_table, whose expectation is E[d^2] = sd_f^2 + sd_table^2 + b^2 when the two
// errors are independent:
//   m(k) = m(k-1) + (d^2 - m(k-1)) / tau,  b^2 = max(m - sd_f^2 - sd_table^2, b_min^2). (F.2)
// The update runs only while the clutch slips kinetically (|Delta rpm| >= min_slip_rpm and
// F_N above the (6.3) floor): locked, the clutch transmits less than n_c mu F_N R_ceff.
// Elsewhere the fused value is T_f.
//
// Shared error (F.3): the table learned (6.3) from T_f, so T_f's systematic error (the tire
// law's, Ch. 4: about 20 % RMS with ideal sensors, tools/torque-model-floor) is in both
// estimates. Model: e_f = a + n, e_table = a + u, with n (SD sd_f) and u (SD sqrt(sd_table^2 +
// b^2)) independent and a common, SD s = shared_error_rel |T|. a cancels in d, so (F.2) and the
// weight K of (F.1) are unchanged (K is the optimal weight of the independent parts), and no
// fusion can remove a:  sd^2 = (1 - K) sd_f^2 + s^2, table SD^2 = sd_table^2 + b^2 + s^2.
//
// Loop guard: this class only reads T_f and the table torque and writes the fused value; the
// table learns (6.3) from T_f upstream, never from this output (structural, Pipeline).
#pragma once

#include <cstdint>
#include <limits>

namespace tcestd::est {

struct TorqueFusionParams {
  /// (rpm) the table's torque is a measurement only while |Delta rpm| is at least this
  /// (kinetic friction; the (4.21) detector's "overtaken" includes micro-slip above it).
  double min_slip_rpm = 1.0;
  double min_normal_force_n = 300.0;           ///< (N) and F_N at least this ((6.3)'s floor)
  double initial_bias_sd_nm = 200.0;           ///< (N m) b before any disagreement was seen
  double min_bias_sd_nm = 5.0;                 ///< (N m) b_min of (F.2)
  double bias_time_constant_samples = 2000.0;  ///< (samples) tau of (F.2)
  /// (1) SD of the error both sides share (F.3), relative to |T|; 0: independent errors.
  double shared_error_rel = 0.0;
};

/// Bits of TorqueFusionOutput::health.
namespace torque_fusion_health {
inline constexpr std::uint8_t kFused = 1u << 0;          ///< (F.1) ran this tick
inline constexpr std::uint8_t kNotSlipping = 1u << 1;    ///< outside the kinetic-slip window
inline constexpr std::uint8_t kNoTable = 1u << 2;        ///< no valid table torque / F_N
inline constexpr std::uint8_t kNoTireSide = 1u << 3;     ///< no valid T_f or sigma: table only
inline constexpr std::uint8_t kRejectedInput = 1u << 4;  ///< a non-finite input refused
}  // namespace torque_fusion_health

struct TorqueFusionInput {
  std::int64_t time_ns = 0;
  double t_f_nm = 0.0;     ///< tire side T_f
  double t_f_sd_nm = 0.0;  ///< its SD (the EKF-UI's published sigma)
  bool t_f_valid = false;
  double t_table_nm = 0.0;     ///< clutch side n_c mu_table F_N R_ceff
  double t_table_sd_nm = 0.0;  ///< its SD from the table's information matrix and SD(F_N)
  bool t_table_valid = false;
  double f_n_n = 0.0;     ///< clutch normal force
  double slip_rpm = 0.0;  ///< clutch slip speed
};

struct TorqueFusionOutput {
  double value_nm = std::numeric_limits<double>::quiet_NaN();  ///< (N m) fused torque
  double sd_nm = std::numeric_limits<double>::quiet_NaN();     ///< (N m) its SD
  /// (N m) the table torque's SD including the bias and shared terms, sqrt(sd_table^2 + b^2 + s^2).
  double table_sd_nm = std::numeric_limits<double>::quiet_NaN();
  double bias_sd_nm = std::numeric_limits<double>::quiet_NaN();  ///< (N m) b of (F.2)
  double gain = 0.0;                                             ///< K of (F.1), the table's weight
  double innovation_nm = std::numeric_limits<double>::quiet_NaN();  ///< d = T_table - T_f
  std::uint8_t health = 0;
  bool valid = false;
};

class TorqueFusion {
 public:
  using Params = TorqueFusionParams;
  explicit TorqueFusion(const Params& p) : p_(p) { reset(); }
  /// One tick of (F.1)-(F.2). Allocates nothing.
  TorqueFusionOutput step(const TorqueFusionInput& in);
  void reset();
  const Params& params() const { return p_; }
  /// (N m^2) the running mean square disagreement m of (F.2).
  double mean_square_disagreement() const { return m_; }
  /// Adopt a saved m (learned state); false, nothing changed, when it is not finite and >= 0.
  bool set_mean_square_disagreement(double m);

 private:
  Params p_;
  double m_ = 0.0;
};

}  // namespace tcestd::est
