// The service manager: READY=1, the watchdog ping and the STATUS= line (sd_notify(3)).
#include <systemd/sd-daemon.h>

#include <cstdio>

#include "live_loop.hpp"

namespace tcestd::daemon::live {

void Live::became_ready() {
  if (ready_) return;
  ready_ = true;
  ready_ticks_ = engine_.counters().ticks;
  ::sd_notify(0, "READY=1");
  log_line(kInfo, "ready: %s, tick %s", cfg_.path.c_str(),
           cfg_.tick.triggered ? "on the trigger frame" : "from the timer");
  for (const std::string& line : config::dbc_warning_summary(cfg_))
    log_line(kWarn, "%s", line.c_str());
}

void Live::ping_watchdog() {
  // The ping means "the loop is healthy": ticks advanced and at most half the periods of
  // the interval were missed. Otherwise systemd's watchdog restarts the service.
  const std::int64_t interval = static_cast<std::int64_t>(watchdog_usec_) * 1000 / 2;
  const std::uint64_t ticks = cfg_.tick.triggered ? timer_wakes_ : engine_.counters().ticks;
  const std::uint64_t periods = static_cast<std::uint64_t>(interval / cfg_.tick.period_ns);
  if (ticks > ticks_at_ping_ && overruns_ - overruns_at_ping_ <= periods / 2)
    ::sd_notify(0, "WATCHDOG=1");
  ticks_at_ping_ = ticks;
  overruns_at_ping_ = overruns_;
  next_ping_ = now_ + interval;
}

void Live::notify_status() {
  char buf[256];
  const HealthCounters& h = engine_.health();
  std::snprintf(
      buf, sizeof buf,
      "STATUS=%llu ticks, %llu overruns, jitter mean %lld us max %lld us, latency p99 "
      "%lld us max %lld us, bus %s, drops rx %u tx %u, learned state %s%s",
      static_cast<unsigned long long>(engine_.counters().ticks),
      static_cast<unsigned long long>(overruns_), static_cast<long long>(jitter_mean_ns() / 1000),
      static_cast<long long>(jitter_max_ / 1000),
      static_cast<long long>(latency_.window().p99_ns / 1000),
      static_cast<long long>(latency_.window().max_ns / 1000),
      can::bus_state_name(static_cast<can::BusState>(h.bus_state)), h.rx_drops, h.tx_drops,
      learned_state_status_name(h.learned), h.learned_save_failed ? ", last save FAILED" : "");
  ::sd_notify(0, buf);
}

}  // namespace tcestd::daemon::live
