// The tire's transient slip (R.1)-(R.2) of docs/equations.md: the slip force of a rolling tire
// builds up over a rolling distance, the relaxation length sigma, instead of following the
// slip at once as the text's quasi-static law (4.3)-(4.4) assumes:
//   sigma dk/dt + |V| k = |V| k_ss,   i.e. a first-order lag of the steady slip k_ss (4.3)
// with the time constant sigma / |V|. sigma = 0 is the text's law exactly (k = k_ss).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace tcestd::est {

struct TransientSlipParams {
  /// (m) sigma, the rolling distance over which the slip force builds up (docs/tcsim.md draws
  /// 0.20-0.50 m for the family's tires); 0 is the quasi-static (4.4).
  double relaxation_length_m = 0.0;
  /// (m/s) |V| is held at least this in the time constant sigma / |V|: near standstill the
  /// lag would grow without bound and the slip ratio itself is singular there.
  double min_speed_mps = 0.5;
  /// (s) a longer gap between steps restarts the lag at the steady slip
  double max_dt_s = 0.1;
};

/// The gain of (R.2) over `dt_s` at the speed `speed_mps` (|v| kept at least `min_speed_mps`)
/// for relaxation length `sigma_m`: 1 - exp(-dt |v| / sigma); 1 for sigma 0 (no lag). The one
/// definition the torque equation, the speed (R.3) and the calibration's regressors share.
inline double relaxation_gain(double dt_s, double speed_mps, double sigma_m,
                              double min_speed_mps = TransientSlipParams{}.min_speed_mps) {
  if (!(sigma_m > 0.0)) return 1.0;
  return -std::expm1(-dt_s * std::max(std::fabs(speed_mps), min_speed_mps) / sigma_m);
}

class TransientSlip {
 public:
  using Params = TransientSlipParams;
  explicit TransientSlip(const Params& p = {}) : p_(p) {}
  /// The transient slip at `time_ns` for the steady slip `steady` (1) at the speed `speed_mps`.
  /// (R.2): the exact step of (R.1) for an input held over the step,
  ///   k+ = k + (1 - exp(-dt |V| / sigma)) (k_ss - k).
  /// The first step after a reset, a gap or time going backwards starts relaxed (k = k_ss).
  double step(std::int64_t time_ns, double steady, double speed_mps);
  void reset() { have_ = false; }
  double value() const { return k_; }
  const Params& params() const { return p_; }

 private:
  Params p_;
  bool have_ = false;
  std::int64_t last_ns_ = 0;
  double k_ = 0.0;
};

}  // namespace tcestd::est
