// The loop: one epoll over the CAN sockets, a timerfd and a signalfd (docs/live.md).
#include <sched.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/mman.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/timerfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include "live_loop.hpp"

namespace tcestd::daemon::live {

bool Live::start(int sigfd, std::string& why) {
  sigfd_ = sigfd;
  epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
  if (epoll_ < 0) {
    why = std::string("epoll_create1: ") + std::strerror(errno);
    return false;
  }
  if (!open_channels(why)) return false;
  std::int64_t now = 0;
  if (!start_timer(now, why) || !watch(sigfd_, kTagSignal, "epoll_ctl(signalfd)", why))
    return false;
  apply_realtime();
  start_schedules(now);
  status_start();
  return true;
}

// Filters: every identifier an input uses, every message checked for integrity, and the
// trigger.
std::vector<std::uint32_t> Live::filter_keys() const {
  std::vector<std::uint32_t> keys;
  for (const config::InputRole& r : cfg_.inputs)
    if (r.configured) keys.push_back(can::frame_key(r.source.id, r.source.extended));
  for (const config::MessageIntegrity& m : cfg_.integrity)
    keys.push_back(can::frame_key(m.id, m.extended));
  if (cfg_.tick.triggered)
    keys.push_back(can::frame_key(cfg_.tick.trigger_id, cfg_.tick.trigger_extended));
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

bool Live::open_channels(std::string& why) {
  const std::vector<std::uint32_t> keys = filter_keys();
  for (const config::InputRole& r : cfg_.inputs)
    if (r.configured && r.source.frame_len > can::kClassicMaxLen && !cfg_.can_fd)
      log_line(kWarn, "an input frame has %u bytes but can.fd is false: it cannot be received",
               r.source.frame_len);

  std::vector<std::string> names = cfg_.interfaces;
  // Listen-only opens no channel for the outputs and sends nothing on any (out_ stays null).
  const bool out_separate =
      !cfg_.outputs.listen_only &&
      std::find(names.begin(), names.end(), cfg_.outputs.interface) == names.end();
  if (out_separate) names.push_back(cfg_.outputs.interface);
  channels_.resize(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    Channel& ch = channels_[i];
    std::strncpy(ch.opts.interface, names[i].c_str(), sizeof ch.opts.interface - 1);
    ch.inputs = !(out_separate && i + 1 == names.size());
    if (ch.inputs) ch.opts.filter_keys = keys;
    ch.opts.fd = cfg_.can_fd;
    if (ch.inputs) ch.opts.receive_buffer = static_cast<int>(cfg_.live.rx_buffer_bytes);
    if (!cfg_.outputs.listen_only && names[i] == cfg_.outputs.interface) out_ = &ch;
    std::string err;
    int code = 0;
    if (!open_channel(ch, &err, &code)) {
      // An adapter not plugged in yet is a state the loop recovers from; anything else
      // (no CAN in the kernel, no permission) is a start-up failure.
      if (code == ENODEV) {
        log_line(kWarn, "%s: interface absent at start; waiting for it", ch.opts.interface);
        ch.phase = Phase::kAbsent;
        ++ch.events;
        continue;
      }
      why = err;
      return false;
    }
    if (ch.controller)
      log_line(kInfo, "%s: controller %s, tx/rx errors %u/%u, restart-ms %u", ch.opts.interface,
               can::bus_state_name(ch.ctrl.state), ch.ctrl.tx_errors, ch.ctrl.rx_errors,
               ch.ctrl.restart_ms);
    else
      log_line(kInfo,
               "%s: no controller state from libsocketcan (vcan or a driver without CAN "
               "netlink attributes): bus state from error frames only",
               ch.opts.interface);
    int rcvbuf = 0;
    socklen_t len = sizeof rcvbuf;
    if (::getsockopt(ch.sock.fd(), SOL_SOCKET, SO_RCVBUF, &rcvbuf, &len) != 0) rcvbuf = -1;
    // The kernel caps the request at net.core.rmem_max and doubles it for its bookkeeping
    // (65536 asked reads back as 131072): the log says what the socket really got.
    log_line(kInfo, "%s: bound, %zu filters%s%s, receive buffer %d bytes (asked %u, 0 = default)",
             ch.opts.interface, ch.opts.filter_keys.size(), ch.opts.fd ? ", CAN FD" : "",
             ch.phase == Phase::kDown ? ", interface is DOWN" : "", rcvbuf,
             ch.inputs ? cfg_.live.rx_buffer_bytes : 0u);
  }
  return true;
}

bool Live::start_timer(std::int64_t& now, std::string& why) {
  timer_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (timer_ < 0) {
    why = std::string("timerfd_create: ") + std::strerror(errno);
    return false;
  }
  const std::int64_t p = cfg_.tick.period_ns;
  now = clock_ns(CLOCK_MONOTONIC);
  next_deadline_ = (now / p + 1) * p;  // absolute, on whole periods
  itimerspec its{};
  its.it_value = {static_cast<time_t>(next_deadline_ / kSec),
                  static_cast<long>(next_deadline_ % kSec)};
  its.it_interval = {static_cast<time_t>(p / kSec), static_cast<long>(p % kSec)};
  if (::timerfd_settime(timer_, TFD_TIMER_ABSTIME, &its, nullptr) < 0) {
    why = std::string("timerfd_settime: ") + std::strerror(errno);
    return false;
  }
  return watch(timer_, kTagTimer, "epoll_ctl(timerfd)", why);
}

// `fd` in the epoll set, its events tagged `tag`; `what` names the call in `why`.
bool Live::watch(int fd, std::uint32_t tag, const char* what, std::string& why) {
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u32 = tag;
  if (::epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &ev) < 0) {
    why = std::string(what) + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

void Live::apply_realtime() {
  // Real time after init, from configuration (chrony's order): a failure is reported and
  // the daemon runs on without it rather than not at all.
  if (cfg_.live.lock_memory && ::mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    log_line(kWarn, "mlockall: %s (the unit's LimitMEMLOCK= must cover the process)",
             std::strerror(errno));
  if (cfg_.live.realtime_priority > 0) {
    sched_param sp{};
    sp.sched_priority = cfg_.live.realtime_priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
      log_line(kWarn, "SCHED_FIFO %d: %s (LimitRTPRIO= in the unit allows it)",
               cfg_.live.realtime_priority, std::strerror(errno));
    else
      log_line(kInfo, "SCHED_FIFO priority %d", cfg_.live.realtime_priority);
  }
  {
    // Prefault the stack the loop will use, so its first deep call does not page-fault.
    volatile char stack[64 * 1024];
    std::memset(const_cast<char*>(stack), 0, sizeof stack);
  }
}

void Live::start_schedules(std::int64_t now) {
  std::uint64_t usec = 0;
  if (::sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
  next_ping_ = now;
  next_status_ = now + kSec;
  next_link_check_ = now;
  next_reopen_ = now;
  next_ctrl_ = now + kSec;
  state_period_ns_ = static_cast<std::int64_t>(cfg_.live.state_save_period_s * 1e9);
  next_state_save_ = now + state_period_ns_;
  if (cfg_.tick.triggered) became_ready();  // a quiet bus must not fail the start
}

void Live::close_all() {
  // Reverse of start(): timer, sockets, epoll.
  if (timer_ >= 0) ::close(timer_);
  timer_ = -1;
  for (auto it = channels_.rbegin(); it != channels_.rend(); ++it) it->sock.close();
  if (epoll_ >= 0) ::close(epoll_);
  epoll_ = -1;
}

Live::Outcome Live::run(config::Config& next) {
  std::array<epoll_event, 16> events{};
  for (;;) {
    const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), -1);
    if (n < 0) {
      if (errno == EINTR) continue;
      log_line(kErr, "epoll_wait: %s; stopping", std::strerror(errno));
      return Outcome::kStop;
    }
    wake_up();
    const bool timer = dispatch(events.data(), n);
    // The timer last: a tick at T sees every frame received up to this wake-up.
    if (timer) on_timer();
    if (stop_) {
      end_allocation_window();
      return Outcome::kStop;
    }
    if (reload_ && reload(next)) {
      end_allocation_window();
      return Outcome::kReload;
    }
  }
}

void Live::wake_up() {
  now_ = clock_ns(CLOCK_MONOTONIC);
  // SO_TIMESTAMPNS is CLOCK_REALTIME: map it to monotonic with the offset of this
  // wake-up, so a clock step moves at most this batch's stamps (clamped below).
  real_offset_ = now_ - clock_ns(CLOCK_REALTIME);
}

// Signals and sockets as they come; true when the timer expired.
bool Live::dispatch(const epoll_event* events, int n) {
  bool timer = false;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t tag = events[i].data.u32;
    if (tag == kTagSignal)
      on_signal();
    else if (tag == kTagTimer)
      timer = true;
    else if (tag < channels_.size())
      drain(channels_[tag]);
  }
  return timer;
}

// True with `next` set when the configuration reloads; false when it is refused.
bool Live::reload(config::Config& next) {
  reload_ = false;
  // A reload builds a new configuration: this allocates, by design outside the
  // steady state (docs/live.md). The old one keeps running if the new one is invalid.
  log_line(kInfo, "SIGHUP: reloading %s", opt_.config_path.c_str());
  config::LoadResult r = config::load_config(opt_.config_path, {opt_.strict_dbc});
  if (r.ok()) {
    if (opt_.listen_only) r.config.outputs.listen_only = true;
    for (config::ConfigError& e : check_outputs(r.config.outputs)) r.errors.push_back(std::move(e));
  }
  if (!r.ok()) {
    log_line(kErr, "reload refused, keeping the running configuration: %zu error(s)",
             r.errors.size());
    for (const auto& e : r.errors) log_line(kErr, "  %s", e.to_string().c_str());
    return false;
  }
  next = std::move(r.config);
  return true;
}

void Live::on_signal() {
  signalfd_siginfo si{};
  while (::read(sigfd_, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
    if (si.ssi_signo == SIGTERM || si.ssi_signo == SIGINT)
      stop_ = true;
    else if (si.ssi_signo == SIGHUP)
      reload_ = true;
  }
}

void Live::on_timer() {
  std::uint64_t expirations = 0;
  if (::read(timer_, &expirations, sizeof expirations) !=
          static_cast<ssize_t>(sizeof expirations) ||
      expirations == 0)
    return;
  const std::int64_t p = cfg_.tick.period_ns;
  // Skip ahead over missed periods (counted, never burst to catch up: ros2_control's rule).
  const std::int64_t deadline = next_deadline_ + static_cast<std::int64_t>(expirations - 1) * p;
  if (expirations > 1) {
    overruns_ += expirations - 1;
    log_.log(LogKind::kTimer, now_, kWarn, nullptr, "overrun: %llu tick period(s) missed",
             static_cast<unsigned long long>(expirations - 1));
  }
  next_deadline_ = deadline + p;
  ++timer_wakes_;
  const std::int64_t late = now_ - deadline;
  jitter_sum_ += late;
  jitter_max_ = std::max(jitter_max_, late);

  tick_start_ns_ = deadline;  // the timer's expiry
  if (!cfg_.tick.triggered) {
    refresh_health();
    engine_.tick_at(deadline);
    became_ready();
  } else if (engine_.trigger_silent(now_)) {
    refresh_health();
    engine_.tick_fallback(now_);
  }
  housekeeping();
}

void Live::housekeeping() {
  if (now_ >= next_link_check_) check_links();
  if (now_ >= next_reopen_) reopen_absent();
  if (now_ >= next_ctrl_) poll_controllers();
  if (watchdog_usec_ > 0 && now_ >= next_ping_) ping_watchdog();
  state_housekeeping();
  if (now_ >= next_status_) {
    next_status_ = now_ + 5 * kSec;
    notify_status();
  }
  publish_status();
}

void Live::on_tick(const est::Outputs& out, const OutputFrameSet& frames) {
  ++ticks_sent_;
  count_allocations();
  transmit(frames);
  latency_.record(clock_ns(CLOCK_MONOTONIC) - tick_start_ns_);
  status_tick(out);
}

// The allocation-counting build's window: from kWarmupTicks after READY to the loop's end.
void Live::count_allocations() {
  if (ready_ && tcestd_allocations) {
    const std::uint64_t since = engine_.counters().ticks - ready_ticks_;
    if (since == kWarmupTicks) {
      alloc_start_ = tcestd_allocations();
      alloc_window_ = true;
    }
    if (alloc_window_) ++alloc_ticks_;
  }
}

void Live::end_allocation_window() {
  if (alloc_window_ && tcestd_allocations) alloc_end_ = tcestd_allocations();
}

}  // namespace tcestd::daemon::live
