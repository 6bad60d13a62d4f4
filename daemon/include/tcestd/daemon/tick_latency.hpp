// Latency of the live tick: from the timer's expiry (fixed period) or the trigger frame's
// kernel timestamp (triggered ticks) to the moment the tick's last output frame has been
// handed to the socket (docs/live.md, "Tick latency"). The live loop measures; this class
// only counts, in fixed storage: nothing is allocated after construction.
//
// Two views of the same samples:
// - a window of `window_ticks` ticks (one second of periods): its maximum and 99th
//   percentile are published in the BUS frame (TcLatencyMax, TcLatencyP99) from the end of
//   the window until the end of the next one;
// - the whole run: maximum, 99th percentile and a coarse histogram for the stop summary.
// Percentiles come from a histogram of kStepNs bins, the BUS frame's resolution, so the p99
// is the upper edge of the bin where 99 % of the samples are reached, capped at the maximum:
// never below the true value, at most one step above it, never above the maximum.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace tcestd::daemon {

class TickLatency {
 public:
  static constexpr std::int64_t kStepNs = 20'000;  ///< histogram bin and BUS-frame step (20 µs)
  static constexpr std::size_t kBins = 256;        ///< a window's bins; the last is open
  /// The run's bins, up to 100 ms (an emulated guest's ticks reach tens of ms); last open.
  static constexpr std::size_t kTotalBins = 5000;
  /// Upper edges (µs, exclusive) of the stop summary's histogram; the last bin is open.
  static constexpr std::array<std::uint32_t, 11> kSummaryEdgesUs = {
      10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, 20000};

  struct Figures {
    std::uint64_t count = 0;  ///< samples
    std::int64_t max_ns = 0;  ///< exact
    std::int64_t p99_ns = 0;  ///< upper edge of the 99th percentile's bin (kStepNs steps)
  };

  /// window_ticks: samples per published window (at least 1).
  explicit TickLatency(std::uint32_t window_ticks);

  /// One tick's latency (ns); a negative value (a stamp after the send) counts as 0.
  void record(std::int64_t latency_ns);

  /// The last completed window (zero counts before the first one ends).
  const Figures& window() const { return published_; }
  /// Every sample since construction.
  Figures total() const;
  /// Samples per summary bin: kSummaryEdgesUs.size() + 1 counts, the last one open.
  std::array<std::uint64_t, kSummaryEdgesUs.size() + 1> summary_histogram() const {
    return summary_;
  }

  /// Upper edge (ns) of the bin holding the q-quantile (0 < q <= 1, nearest rank) of a
  /// histogram of `n` bins of kStepNs, capped at its samples' maximum (which the open last
  /// bin gives).
  static std::int64_t quantile_ns(const std::uint64_t* bins, std::size_t n, std::uint64_t count,
                                  double q, std::int64_t max_ns);

 private:
  std::uint32_t window_ticks_;
  std::array<std::uint64_t, kBins> window_bins_{};
  std::uint64_t window_count_ = 0;
  std::int64_t window_max_ = 0;
  Figures published_{};
  std::array<std::uint64_t, kTotalBins> total_bins_{};
  std::uint64_t total_count_ = 0;
  std::int64_t total_max_ = 0;
  std::array<std::uint64_t, kSummaryEdgesUs.size() + 1> summary_{};
};

}  // namespace tcestd::daemon
