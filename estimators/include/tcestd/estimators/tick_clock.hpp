// The clock of an estimator discretized for a fixed period: it classifies the time of each
// step against the last one (the gap rule of docs/touchpoint.md "Ticks and gaps").
#pragma once

#include <cmath>
#include <cstdint>

namespace tcestd::est {

/// How a step's time stands to the estimator's last step.
enum class TickSpacing : std::uint8_t {
  kFirst,   ///< no last step: the first since construction or reset()
  kPeriod,  ///< one period after the last, within half a period: |gap - T| <= T/2
  kGap,     ///< a gap that differs from the period by more than half a period
};

class TickClock {
 public:
  explicit TickClock(double period_s)
      : period_ns_(static_cast<std::int64_t>(std::llround(period_s * 1e9))) {}

  /// Classify time_ns against the last step and remember it.
  TickSpacing step(std::int64_t time_ns) {
    const bool had = have_;
    const std::int64_t gap = time_ns - last_ns_;
    last_ns_ = time_ns;
    have_ = true;
    if (!had) return TickSpacing::kFirst;
    return within_period(gap, period_ns_) ? TickSpacing::kPeriod : TickSpacing::kGap;
  }
  /// Forget the last step: the next one is kFirst.
  void reset() { have_ = false; }

  /// |gap - period| <= period / 2, in integer nanoseconds.
  static bool within_period(std::int64_t gap_ns, std::int64_t period_ns) {
    const std::int64_t off = gap_ns - period_ns;
    return 2 * (off < 0 ? -off : off) <= period_ns && gap_ns > 0;
  }

 private:
  std::int64_t period_ns_;
  std::int64_t last_ns_ = 0;
  bool have_ = false;
};

}  // namespace tcestd::est
