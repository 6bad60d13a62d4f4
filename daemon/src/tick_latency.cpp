#include "tcestd/daemon/tick_latency.hpp"

#include <algorithm>
#include <cmath>

namespace tcestd::daemon {

TickLatency::TickLatency(std::uint32_t window_ticks)
    : window_ticks_(window_ticks > 0 ? window_ticks : 1) {}

void TickLatency::record(std::int64_t latency_ns) {
  const std::int64_t ns = latency_ns < 0 ? 0 : latency_ns;
  const std::int64_t step = ns / kStepNs;
  ++window_bins_[static_cast<std::size_t>(std::min<std::int64_t>(step, kBins - 1))];
  ++total_bins_[static_cast<std::size_t>(std::min<std::int64_t>(step, kTotalBins - 1))];
  window_max_ = std::max(window_max_, ns);
  total_max_ = std::max(total_max_, ns);
  ++total_count_;
  std::size_t s = 0;
  while (s < kSummaryEdgesUs.size() && ns >= std::int64_t{kSummaryEdgesUs[s]} * 1000) ++s;
  ++summary_[s];
  if (++window_count_ < window_ticks_) return;
  // Window complete: published until the next one completes.
  published_.count = window_count_;
  published_.max_ns = window_max_;
  published_.p99_ns = quantile_ns(window_bins_.data(), kBins, window_count_, 0.99, window_max_);
  window_bins_.fill(0);
  window_count_ = 0;
  window_max_ = 0;
}

TickLatency::Figures TickLatency::total() const {
  Figures f;
  f.count = total_count_;
  f.max_ns = total_max_;
  f.p99_ns = quantile_ns(total_bins_.data(), kTotalBins, total_count_, 0.99, total_max_);
  return f;
}

std::int64_t TickLatency::quantile_ns(const std::uint64_t* bins, std::size_t n, std::uint64_t count,
                                      double q, std::int64_t max_ns) {
  if (count == 0) return 0;
  // The sample of rank ceil(q n) (1-based), as the nearest-rank percentile defines it.
  auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count)));
  rank = std::clamp<std::uint64_t>(rank, 1, count);
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < n; ++b) {
    seen += bins[b];
    // The open last bin has no upper edge but the maximum; no edge is above the maximum.
    if (seen >= rank)
      return b + 1 == n ? max_ns : std::min(static_cast<std::int64_t>(b + 1) * kStepNs, max_ns);
  }
  return max_ns;
}

}  // namespace tcestd::daemon
