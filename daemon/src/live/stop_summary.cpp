// The figures logged when the loop ends: ticks, jitter, latency, each channel, each integrity
// check, the learned state and the allocations.
#include <sys/resource.h>

#include <cstdio>

#include "live_loop.hpp"

namespace tcestd::daemon::live {

void Live::summary() const {
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  const EngineCounters& e = engine_.counters();
  log_line(kInfo,
           "summary: ticks=%llu overruns=%llu jitter_mean_us=%lld jitter_max_us=%lld "
           "frames_used=%llu frames_unknown=%llu bad_input_frames=%llu cpu_user_ms=%ld "
           "cpu_sys_ms=%ld max_rss_kib=%ld",
           static_cast<unsigned long long>(e.ticks), static_cast<unsigned long long>(overruns_),
           static_cast<long long>(jitter_mean_ns() / 1000),
           static_cast<long long>(jitter_max_ / 1000),
           static_cast<unsigned long long>(e.frames_used),
           static_cast<unsigned long long>(e.frames_unknown),
           static_cast<unsigned long long>(e.bad_input_frames),
           ru.ru_utime.tv_sec * 1000 + ru.ru_utime.tv_usec / 1000,
           ru.ru_stime.tv_sec * 1000 + ru.ru_stime.tv_usec / 1000,
           ru.ru_maxrss);  // peak resident set in KiB (getrusage(2) on Linux)
  {
    // The histogram's bins by their upper edge in µs; the last is open.
    const TickLatency::Figures t = latency_.total();
    const auto bins = latency_.summary_histogram();
    char hist[512];
    std::size_t n = 0;
    for (std::size_t k = 0; k < bins.size() && n < sizeof hist; ++k) {
      const int w = k < TickLatency::kSummaryEdgesUs.size()
                        ? std::snprintf(hist + n, sizeof hist - n, "%s<%u:%llu", k ? "," : "",
                                        TickLatency::kSummaryEdgesUs[k],
                                        static_cast<unsigned long long>(bins[k]))
                        : std::snprintf(hist + n, sizeof hist - n, ",>=%u:%llu",
                                        TickLatency::kSummaryEdgesUs.back(),
                                        static_cast<unsigned long long>(bins[k]));
      if (w < 0) break;
      n += static_cast<std::size_t>(w);
    }
    log_line(kInfo, "summary latency: ticks=%llu max_us=%lld p99_us=%lld histogram_us=%s",
             static_cast<unsigned long long>(t.count), static_cast<long long>(t.max_ns / 1000),
             static_cast<long long>(t.p99_ns / 1000), hist);
  }
  for (const Channel& ch : channels_)
    log_line(kInfo,
             "summary %s: rx_frames=%llu rx_drops=%llu rx_remote=%llu error_frames=%u "
             "bus_off=%u controller_overflows=%u tx_frames=%llu tx_drops=%llu events=%u "
             "reopens=%u bus=%s",
             ch.opts.interface, static_cast<unsigned long long>(ch.rx_frames),
             static_cast<unsigned long long>(ch.rx_lost()),
             static_cast<unsigned long long>(ch.rx_remote), ch.bus.error_frames,
             ch.bus.bus_off_events, ch.bus.controller_rx_overflows,
             static_cast<unsigned long long>(ch.tx_frames),
             static_cast<unsigned long long>(ch.tx_drops), ch.events, ch.reopens,
             can::bus_state_name(ch.bus_state()));
  for (const MessageStatus& m : engine_.inputs().messages()) {
    const MessageCounters& n = m.counters;
    log_line(kInfo,
             "summary integrity %s: checked=%llu failed_checksum=%llu bad_counter=%llu "
             "wrong_length=%llu repeated=%llu jumped=%llu lost=%llu",
             m.name.c_str(), static_cast<unsigned long long>(n.checked),
             static_cast<unsigned long long>(n.failed_checksum),
             static_cast<unsigned long long>(n.bad_counter),
             static_cast<unsigned long long>(n.wrong_length),
             static_cast<unsigned long long>(n.repeated), static_cast<unsigned long long>(n.jumped),
             static_cast<unsigned long long>(n.lost));
  }
  if (store_.enabled()) {
    const LearnedStateStore::Report r = store_.report();
    log_line(kInfo,
             "summary learned state: saves=%llu save_failures=%llu requests=%llu "
             "after_engagements=%llu deferred_ticks=%llu engagements=%llu",
             static_cast<unsigned long long>(r.saves), static_cast<unsigned long long>(r.failures),
             static_cast<unsigned long long>(state_requests_),
             static_cast<unsigned long long>(state_engagement_saves_),
             static_cast<unsigned long long>(state_deferred_),
             static_cast<unsigned long long>(engagements_seen_));
  }
  if (tcestd_allocations) {
    if (alloc_window_)
      log_line(kInfo, "allocations in the loop after warm-up: %llu over %llu ticks",
               alloc_end_ - alloc_start_, static_cast<unsigned long long>(alloc_ticks_));
    else
      log_line(kWarn, "allocations in the loop: not measured (fewer than %llu ticks)",
               static_cast<unsigned long long>(kWarmupTicks));
  }
}

}  // namespace tcestd::daemon::live
