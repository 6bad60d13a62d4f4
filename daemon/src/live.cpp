// The live loop. Start-up (constructor and start()) may allocate, log freely and fail; once
// run() is entered the loop only reads, decodes, ticks and sends into memory set up before:
// errors become counters and bus states, and log lines are rate-limited and written with
// write(2) from a stack buffer (LoopLog), so nothing in the loop touches the heap.
#include "tcestd/daemon/live.hpp"

#include <sched.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/timerfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <vector>

#include "tcestd/can/bus_state.hpp"
#include "tcestd/can/socketcan.hpp"
#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/output_schedule.hpp"
#include "tcestd/daemon/state_store.hpp"
#include "tcestd/daemon/tick_latency.hpp"
#include "tcestd/daemon/time_base.hpp"

// Defined only in the allocation-counting build (alloc_count.cpp): the number of heap
// allocations so far. Weak, so the normal binary links without it.
extern "C" unsigned long long tcestd_allocations() __attribute__((weak));

namespace tcestd::daemon {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSec = 1'000'000'000;
constexpr int kDrainBudget = 64;  ///< frames per socket per wake-up: the timer is never starved
constexpr std::uint32_t kTagSignal = 0xFFFF0001u;
constexpr std::uint32_t kTagTimer = 0xFFFF0002u;
constexpr std::uint64_t kWarmupTicks = 100;  ///< ticks after READY before allocations count

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  ::clock_gettime(id, &ts);
  return std::int64_t(ts.tv_sec) * kSec + ts.tv_nsec;
}

bool journal_prefix() {
  return std::getenv("JOURNAL_STREAM") != nullptr;
}

// One line to stderr: `<level>tcestd: message`, the syslog prefix only under journald.
// vsnprintf into a stack buffer and one write(2): no heap, no stdio lock, no partial lines.
void vlog_line(int level, const char* fmt, va_list ap) {
  static const bool prefix = journal_prefix();
  char buf[512];
  int n = prefix ? std::snprintf(buf, sizeof buf, "<%d>tcestd: ", level)
                 : std::snprintf(buf, sizeof buf, "tcestd: ");
  const int m = std::vsnprintf(buf + n, sizeof buf - static_cast<std::size_t>(n) - 1, fmt, ap);
  n += m < 0 ? 0 : std::min<int>(m, static_cast<int>(sizeof buf) - n - 2);
  buf[n++] = '\n';
  const ssize_t w = ::write(STDERR_FILENO, buf, static_cast<std::size_t>(n));
  (void)w;  // nowhere left to report a failed log write
}

__attribute__((format(printf, 2, 3))) void log_line(int level, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vlog_line(level, fmt, ap);
  va_end(ap);
}

constexpr int kErr = 3, kWarn = 4, kInfo = 6;

enum class LogKind : std::uint8_t { kLink, kBus, kTx, kRx, kTimer, kState, kCount };
constexpr const char* kLogKindNames[] = {"link",    "bus",     "transmit",
                                         "receive", "overrun", "learned-state"};

// Per-kind budget of lines: a flooding fault (a bus-off storm, a full transmit queue at
// 100 Hz) costs at most kBurst lines per window, and the next window says how many it hid.
class LoopLog {
 public:
  __attribute__((format(printf, 5, 6))) void log(LogKind k, std::int64_t now, int level,
                                                 const char* fmt, ...) {
    Bucket& b = buckets_[static_cast<std::size_t>(k)];
    if (now - b.window_start >= kWindow) {
      if (b.suppressed > 0)
        log_line(kWarn, "(%u more %s lines suppressed)", b.suppressed,
                 kLogKindNames[static_cast<std::size_t>(k)]);
      b = Bucket{now, 0, 0};
    }
    if (b.count >= kBurst) {
      ++b.suppressed;
      return;
    }
    ++b.count;
    va_list ap;
    va_start(ap, fmt);
    vlog_line(level, fmt, ap);
    va_end(ap);
  }

 private:
  static constexpr std::int64_t kWindow = 10 * kSec;
  static constexpr int kBurst = 5;
  struct Bucket {
    std::int64_t window_start = -kWindow;
    int count = 0;
    std::uint32_t suppressed = 0;
  };
  std::array<Bucket, static_cast<std::size_t>(LogKind::kCount)> buckets_{};
};

enum class Phase : std::uint8_t { kUp, kDown, kAbsent };

// One CAN interface: its socket, what the kernel and the controller said, its counters.
struct Channel {
  can::SocketOptions opts;
  can::CanSocket sock;
  Phase phase = Phase::kAbsent;
  bool inputs = false;      ///< frames from here feed the engine
  bool controller = false;  ///< libsocketcan answers for it (a real controller, not vcan)
  can::BusErrorState bus;
  can::ControllerInfo ctrl;
  std::uint32_t last_ovfl = 0;
  std::uint64_t rx_frames = 0, rx_remote = 0, rx_drops = 0, rx_errors = 0;
  std::uint64_t tx_frames = 0, tx_drops = 0;
  std::uint32_t events = 0;  ///< down, removed, bus-off
  std::uint32_t reopens = 0;
};

std::uint32_t sat32(std::uint64_t v) {
  return v > 0xFFFFFFFFu ? 0xFFFFFFFFu : std::uint32_t(v);
}

class Live final : public TickSink {
 public:
  enum class Outcome { kStop, kReload };

  Live(const config::Config& c, const LiveOptions& o, LearnedStateStore& store)
      : cfg_(c),
        opt_(o),
        engine_(cfg_, *this),
        store_(store),
        latency_(static_cast<std::uint32_t>(std::max<std::int64_t>(1, kSec / c.tick.period_ns))) {}
  ~Live() override { close_all(); }
  Live(const Live&) = delete;
  Live& operator=(const Live&) = delete;

  void load_state();
  void save_state();
  bool start(int sigfd, std::string& why);
  Outcome run(config::Config& next);
  void close_all();
  void summary() const;

  void on_tick(const est::Outputs& out, const OutputFrameSet& frames) override;

 private:
  bool open_channel(Channel& ch, std::string* why, int* err_out = nullptr);
  void drain(Channel& ch);
  void handle_frame(Channel& ch);
  void on_timer();
  void on_signal();
  void housekeeping();
  void state_housekeeping();
  void set_phase(Channel& ch, Phase p, const char* why);
  void lose_socket(Channel& ch);
  void refresh_health();
  void notify_status();
  void became_ready();

  config::Config cfg_;
  LiveOptions opt_;
  Engine engine_;
  LearnedStateStore& store_;
  std::vector<Channel> channels_;  ///< sized at start(), never resized in the loop
  Channel* out_ = nullptr;         ///< where the output frames go
  int epoll_ = -1;
  int timer_ = -1;
  int sigfd_ = -1;
  LoopLog log_;

  // Loop state.
  std::int64_t now_ = 0;          ///< CLOCK_MONOTONIC of this wake-up
  std::int64_t real_offset_ = 0;  ///< monotonic - realtime at this wake-up
  std::int64_t last_stamp_ = 0;
  std::int64_t next_deadline_ = 0;
  bool stop_ = false, reload_ = false, ready_ = false;
  can::Frame frame_{};
  can::RxMeta meta_{};

  // Figures.
  std::uint64_t timer_wakes_ = 0, overruns_ = 0, ticks_sent_ = 0;
  std::int64_t jitter_max_ = 0, jitter_sum_ = 0;
  // Tick latency: from tick_start_ns_ (the timer's expiry, or the trigger frame's stamp) to
  // the tick's last frame handed to the socket.
  TickLatency latency_;
  std::int64_t tick_start_ns_ = 0;
  std::uint64_t watchdog_usec_ = 0;
  std::int64_t next_ping_ = 0, next_status_ = 0, next_link_check_ = 0, next_reopen_ = 0,
               next_ctrl_ = 0;
  std::uint64_t ticks_at_ping_ = 0, overruns_at_ping_ = 0;
  std::uint64_t ready_ticks_ = 0;
  // Learned state: a save is due periodically and after each completed engagement.
  std::int64_t state_period_ns_ = 0, next_state_save_ = 0;
  bool state_save_due_ = false;
  std::uint64_t engagements_seen_ = 0, state_requests_ = 0, state_deferred_ = 0;
  std::uint64_t state_engagement_saves_ = 0;
  std::uint64_t state_failures_seen_ = 0;
  bool alloc_window_ = false;
  unsigned long long alloc_start_ = 0, alloc_end_ = 0;
  std::uint64_t alloc_ticks_ = 0;
};

bool Live::open_channel(Channel& ch, std::string* why, int* err_out) {
  int err = 0;
  const char* step = "";
  ch.sock = can::CanSocket::open(ch.opts, err, step);
  if (err_out) *err_out = err;
  if (!ch.sock.valid()) {
    if (why) *why = std::string(ch.opts.interface) + ": " + step + ": " + std::strerror(err);
    return false;
  }
  ch.last_ovfl = 0;
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u32 = static_cast<std::uint32_t>(&ch - channels_.data());
  if (::epoll_ctl(epoll_, EPOLL_CTL_ADD, ch.sock.fd(), &ev) < 0) {
    if (why) *why = std::string("epoll_ctl: ") + std::strerror(errno);
    ch.sock.close();
    return false;
  }
  // A socket that opened on an interface set down reads nothing and reports no error:
  // ask the link itself.
  ch.phase = ch.sock.link_state() == can::LinkState::kDown ? Phase::kDown : Phase::kUp;
  can::query_controller(ch.opts.interface, ch.ctrl);
  ch.controller = ch.ctrl.supported;
  return true;
}

void Live::load_state() {
  std::string message;
  const LearnedStateStatus st = store_.load(engine_.pipeline(), message);
  engine_.health().learned = st;
  static constexpr const char* kNames[] = {"none", "restored", "defaulted",
                                           "corrupt file kept aside"};
  log_line(st == LearnedStateStatus::kMovedAside ? kWarn : kInfo, "learned state: %s (%s)",
           kNames[static_cast<int>(st)], message.c_str());
  engagements_seen_ = engine_.pipeline().engagements();
}

void Live::save_state() {
  std::string message;
  const bool ok = store_.save_now(engine_.pipeline(), message);
  log_line(ok ? kInfo : kErr, "learned state: %s", message.c_str());
}

bool Live::start(int sigfd, std::string& why) {
  sigfd_ = sigfd;
  epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
  if (epoll_ < 0) {
    why = std::string("epoll_create1: ") + std::strerror(errno);
    return false;
  }

  // Filters: every identifier an input uses, every message checked for integrity, and the
  // trigger.
  std::vector<std::uint32_t> keys;
  for (const config::InputRole& r : cfg_.inputs)
    if (r.configured) keys.push_back(can::frame_key(r.source.id, r.source.extended));
  for (const config::MessageIntegrity& m : cfg_.integrity)
    keys.push_back(can::frame_key(m.id, m.extended));
  if (cfg_.tick.triggered)
    keys.push_back(can::frame_key(cfg_.tick.trigger_id, cfg_.tick.trigger_extended));
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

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

  timer_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (timer_ < 0) {
    why = std::string("timerfd_create: ") + std::strerror(errno);
    return false;
  }
  const std::int64_t p = cfg_.tick.period_ns;
  const std::int64_t now = clock_ns(CLOCK_MONOTONIC);
  next_deadline_ = (now / p + 1) * p;  // absolute, on whole periods
  itimerspec its{};
  its.it_value = {static_cast<time_t>(next_deadline_ / kSec),
                  static_cast<long>(next_deadline_ % kSec)};
  its.it_interval = {static_cast<time_t>(p / kSec), static_cast<long>(p % kSec)};
  if (::timerfd_settime(timer_, TFD_TIMER_ABSTIME, &its, nullptr) < 0) {
    why = std::string("timerfd_settime: ") + std::strerror(errno);
    return false;
  }
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u32 = kTagTimer;
  if (::epoll_ctl(epoll_, EPOLL_CTL_ADD, timer_, &ev) < 0) {
    why = std::string("epoll_ctl(timerfd): ") + std::strerror(errno);
    return false;
  }
  ev.data.u32 = kTagSignal;
  if (::epoll_ctl(epoll_, EPOLL_CTL_ADD, sigfd_, &ev) < 0) {
    why = std::string("epoll_ctl(signalfd): ") + std::strerror(errno);
    return false;
  }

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
  return true;
}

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
    now_ = clock_ns(CLOCK_MONOTONIC);
    // SO_TIMESTAMPNS is CLOCK_REALTIME: map it to monotonic with the offset of this
    // wake-up, so a clock step moves at most this batch's stamps (clamped below).
    real_offset_ = now_ - clock_ns(CLOCK_REALTIME);
    bool timer = false;
    for (int i = 0; i < n; ++i) {
      const std::uint32_t tag = events[static_cast<std::size_t>(i)].data.u32;
      if (tag == kTagSignal)
        on_signal();
      else if (tag == kTagTimer)
        timer = true;
      else if (tag < channels_.size())
        drain(channels_[tag]);
    }
    // The timer last: a tick at T sees every frame received up to this wake-up.
    if (timer) on_timer();
    if (stop_) {
      if (alloc_window_ && tcestd_allocations) alloc_end_ = tcestd_allocations();
      return Outcome::kStop;
    }
    if (reload_) {
      reload_ = false;
      // A reload builds a new configuration: this allocates, by design outside the
      // steady state (docs/live.md). The old one keeps running if the new one is invalid.
      log_line(kInfo, "SIGHUP: reloading %s", opt_.config_path.c_str());
      config::LoadResult r = config::load_config(opt_.config_path, {opt_.strict_dbc});
      if (r.ok()) {
        if (opt_.listen_only) r.config.outputs.listen_only = true;
        for (config::ConfigError& e : check_outputs(r.config.outputs))
          r.errors.push_back(std::move(e));
      }
      if (!r.ok()) {
        log_line(kErr, "reload refused, keeping the running configuration: %zu error(s)",
                 r.errors.size());
        for (const auto& e : r.errors) log_line(kErr, "  %s", e.to_string().c_str());
        continue;
      }
      next = std::move(r.config);
      if (alloc_window_ && tcestd_allocations) alloc_end_ = tcestd_allocations();
      return Outcome::kReload;
    }
  }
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

void Live::drain(Channel& ch) {
  if (!ch.sock.valid()) return;
  for (int k = 0; k < kDrainBudget; ++k) {
    const can::IoStatus st = ch.sock.receive(frame_, meta_);
    switch (st) {
      case can::IoStatus::kOk:
        handle_frame(ch);
        continue;
      case can::IoStatus::kWouldBlock:
        return;
      case can::IoStatus::kDown:
        set_phase(ch, Phase::kDown, "interface down (ENETDOWN)");
        return;
      case can::IoStatus::kNoDevice:
        lose_socket(ch);
        return;
      case can::IoStatus::kNoBuffer:
      case can::IoStatus::kError:
        ++ch.rx_errors;
        log_.log(LogKind::kRx, now_, kWarn, "%s: receive: %s", ch.opts.interface,
                 std::strerror(ch.sock.last_errno()));
        return;
    }
  }
}

void Live::handle_frame(Channel& ch) {
  if (meta_.has_dropped) {
    ch.rx_drops += static_cast<std::uint32_t>(meta_.dropped - ch.last_ovfl);  // wraps correctly
    ch.last_ovfl = meta_.dropped;
  }
  if (ch.phase != Phase::kUp) set_phase(ch, Phase::kUp, "frames again");
  // Monotonic and never in the future, whatever the realtime clock did meanwhile.
  const std::int64_t t =
      monotonic_stamp(meta_.has_time, meta_.realtime_ns, real_offset_, last_stamp_, now_);
  last_stamp_ = t;

  if (frame_.kind == can::FrameKind::kError) {
    const can::BusState before = ch.bus.state;
    if (can::apply_error_frame(frame_, ch.bus)) {
      log_.log(LogKind::kBus, now_, ch.bus.state == can::BusState::kErrorActive ? kInfo : kWarn,
               "%s: bus %s -> %s (error frame class 0x%03X)", ch.opts.interface,
               can::bus_state_name(before), can::bus_state_name(ch.bus.state), frame_.id);
      if (ch.bus.state == can::BusState::kBusOff) {
        ++ch.events;
        // Nothing this controller receives or sends is current any more.
        if (ch.inputs) engine_.invalidate_inputs();
        if (cfg_.live.restart_bus_off && ch.controller && ch.ctrl.restart_ms == 0 &&
            !can::restart_controller(ch.opts.interface))
          log_.log(LogKind::kBus, now_, kWarn, "%s: bus-off restart refused: %s", ch.opts.interface,
                   std::strerror(errno));
      }
    }
    return;
  }
  if (frame_.kind == can::FrameKind::kRemote) {
    ++ch.rx_remote;
    return;
  }
  if (!ch.inputs) return;
  ++ch.rx_frames;
  refresh_health();
  tick_start_ns_ = t;  // the trigger frame's kernel timestamp, if this frame ticks
  if (cfg_.tick.triggered)
    engine_.on_frame(frame_, t);
  else
    engine_.apply_frame(frame_, t);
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
    log_.log(LogKind::kTimer, now_, kWarn, "overrun: %llu tick period(s) missed",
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
  if (now_ >= next_link_check_) {
    // A socket on a downed interface stays bound but says nothing when it comes back up.
    next_link_check_ = now_ + 100 * kMs;
    for (Channel& ch : channels_)
      if (ch.phase == Phase::kDown && ch.sock.valid() &&
          ch.sock.link_state() == can::LinkState::kUp)
        set_phase(ch, Phase::kUp, "interface up again");
  }
  if (now_ >= next_reopen_) {
    next_reopen_ = now_ + 500 * kMs;
    for (Channel& ch : channels_) {
      if (ch.phase != Phase::kAbsent) continue;
      if (open_channel(ch, nullptr)) {
        ++ch.reopens;
        log_.log(LogKind::kLink, now_, kInfo,
                 "%s: interface back: socket re-created and re-bound%s", ch.opts.interface,
                 ch.phase == Phase::kDown ? " (still down)" : "");
      }
    }
  }
  if (now_ >= next_ctrl_) {
    next_ctrl_ = now_ + kSec;
    for (Channel& ch : channels_) {
      if (!ch.controller || !ch.sock.valid()) continue;
      const can::BusState before = ch.ctrl.state;
      can::query_controller(ch.opts.interface, ch.ctrl);
      if (ch.ctrl.state != before)
        log_.log(LogKind::kBus, now_, kWarn, "%s: controller %s -> %s (tx/rx errors %u/%u)",
                 ch.opts.interface, can::bus_state_name(before), can::bus_state_name(ch.ctrl.state),
                 ch.ctrl.tx_errors, ch.ctrl.rx_errors);
      if (ch.ctrl.state == can::BusState::kBusOff && cfg_.live.restart_bus_off &&
          ch.ctrl.restart_ms == 0)
        can::restart_controller(ch.opts.interface);
    }
  }
  if (watchdog_usec_ > 0 && now_ >= next_ping_) {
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
  state_housekeeping();
  if (now_ >= next_status_) {
    next_status_ = now_ + 5 * kSec;
    notify_status();
  }
}

void Live::state_housekeeping() {
  if (!store_.enabled()) return;
  // An engagement is complete when a slip phase that taught the friction table ends
  // (Pipeline::engagements(), from the clutch-state detector): the state learned over it
  // is worth a save at once rather than at the next period.
  const std::uint64_t eng = engine_.pipeline().engagements();
  if (eng != engagements_seen_) {
    engagements_seen_ = eng;
    state_save_due_ = true;
    ++state_engagement_saves_;
  }
  if (now_ >= next_state_save_) {
    next_state_save_ = now_ + state_period_ns_;
    state_save_due_ = true;
  }
  if (state_save_due_) {
    // The writer may still be on the previous file (a slow medium): try at the next tick.
    if (store_.request(engine_.pipeline())) {
      state_save_due_ = false;
      ++state_requests_;
    } else {
      ++state_deferred_;
    }
  }
  const LearnedStateStore::Report r = store_.report();
  engine_.health().learned_save_failed = r.last_failed;
  if (r.failures != state_failures_seen_) {
    state_failures_seen_ = r.failures;
    log_.log(LogKind::kState, now_, kErr,
             "learned state: save failed at %s: %s (%llu failed so far); the previous file is kept",
             r.last_error.step ? r.last_error.step : "?", std::strerror(r.last_error.err),
             static_cast<unsigned long long>(r.failures));
  }
}

void Live::notify_status() {
  static constexpr const char* kLearnedNames[] = {"none", "restored", "defaulted",
                                                  "corrupt file kept aside"};
  char buf[256];
  const HealthCounters& h = engine_.health();
  const std::uint64_t wakes = timer_wakes_ ? timer_wakes_ : 1;
  std::snprintf(buf, sizeof buf,
                "STATUS=%llu ticks, %llu overruns, jitter mean %lld us max %lld us, latency p99 "
                "%lld us max %lld us, bus %s, drops rx %u tx %u, learned state %s%s",
                static_cast<unsigned long long>(engine_.counters().ticks),
                static_cast<unsigned long long>(overruns_),
                static_cast<long long>(jitter_sum_ / static_cast<std::int64_t>(wakes) / 1000),
                static_cast<long long>(jitter_max_ / 1000),
                static_cast<long long>(latency_.window().p99_ns / 1000),
                static_cast<long long>(latency_.window().max_ns / 1000),
                can::bus_state_name(static_cast<can::BusState>(h.bus_state)), h.rx_drops,
                h.tx_drops, kLearnedNames[static_cast<int>(h.learned)],
                h.learned_save_failed ? ", last save FAILED" : "");
  ::sd_notify(0, buf);
}

void Live::set_phase(Channel& ch, Phase p, const char* why) {
  if (ch.phase == p) return;
  const Phase before = ch.phase;
  ch.phase = p;
  static constexpr const char* kNames[] = {"up", "down", "absent"};
  log_.log(LogKind::kLink, now_, p == Phase::kUp ? kInfo : kWarn, "%s: %s -> %s: %s",
           ch.opts.interface, kNames[static_cast<int>(before)], kNames[static_cast<int>(p)], why);
  if (p != Phase::kUp) {
    ++ch.events;
    // Outputs computed from a bus that went away must not look current: every input is
    // invalid until a fresh frame arrives.
    if (ch.inputs) engine_.invalidate_inputs();
  }
}

void Live::lose_socket(Channel& ch) {
  // The kernel unbound the socket and dropped its filters (ENODEV): only a new socket,
  // bound to the interface's new index, receives again.
  if (ch.sock.valid()) ::epoll_ctl(epoll_, EPOLL_CTL_DEL, ch.sock.fd(), nullptr);
  ch.sock.close();
  ch.bus.state = can::BusState::kErrorActive;
  set_phase(ch, Phase::kAbsent, "interface removed (ENODEV)");
  next_reopen_ = now_ + 100 * kMs;
}

void Live::refresh_health() {
  HealthCounters& h = engine_.health();
  std::uint8_t worst = 0;
  std::uint64_t rx = 0, tx = 0, ev = 0;
  for (const Channel& ch : channels_) {
    std::uint8_t s = static_cast<std::uint8_t>(ch.bus.state);
    if (ch.controller) s = std::max(s, static_cast<std::uint8_t>(ch.ctrl.state));
    if (ch.phase == Phase::kDown) s = static_cast<std::uint8_t>(can::BusState::kDown);
    if (ch.phase == Phase::kAbsent) s = static_cast<std::uint8_t>(can::BusState::kAbsent);
    worst = std::max(worst, s);
    rx += ch.rx_drops + ch.bus.controller_rx_overflows;
    tx += ch.tx_drops;
    ev += ch.events;
  }
  h.bus_state = worst;
  h.rx_drops = sat32(rx);
  h.tx_drops = sat32(tx);
  h.bus_events = sat32(ev);
  h.overruns = sat32(overruns_);
  h.latency_max_ns = latency_.window().max_ns;
  h.latency_p99_ns = latency_.window().p99_ns;
}

void Live::on_tick(const est::Outputs&, const OutputFrameSet& frames) {
  ++ticks_sent_;
  if (ready_ && tcestd_allocations) {
    const std::uint64_t since = engine_.counters().ticks - ready_ticks_;
    if (since == kWarmupTicks) {
      alloc_start_ = tcestd_allocations();
      alloc_window_ = true;
    }
    if (alloc_window_) ++alloc_ticks_;
  }
  Channel* ch = out_;
  for (const can::Frame& f : frames) {
    // Nothing is held for later: a frame that cannot go now is dropped and counted, so
    // no stale estimate reaches the bus after an outage.
    if (!ch || ch->phase != Phase::kUp || !ch->sock.valid()) {
      if (ch) ++ch->tx_drops;
      continue;
    }
    switch (ch->sock.send(f)) {
      case can::IoStatus::kOk:
        ++ch->tx_frames;
        break;
      case can::IoStatus::kNoBuffer:
      case can::IoStatus::kWouldBlock:
        ++ch->tx_drops;
        log_.log(LogKind::kTx, now_, kWarn, "%s: transmit queue full: output frame dropped",
                 ch->opts.interface);
        break;
      case can::IoStatus::kDown:
        ++ch->tx_drops;
        set_phase(*ch, Phase::kDown, "send: interface down (ENETDOWN)");
        break;
      case can::IoStatus::kNoDevice:
        ++ch->tx_drops;
        lose_socket(*ch);
        break;
      case can::IoStatus::kError:
        ++ch->tx_drops;
        log_.log(LogKind::kTx, now_, kWarn, "%s: send: %s", ch->opts.interface,
                 std::strerror(ch->sock.last_errno()));
        break;
    }
  }
  latency_.record(clock_ns(CLOCK_MONOTONIC) - tick_start_ns_);
}

void Live::summary() const {
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  const std::uint64_t wakes = timer_wakes_ ? timer_wakes_ : 1;
  const EngineCounters& e = engine_.counters();
  log_line(kInfo,
           "summary: ticks=%llu overruns=%llu jitter_mean_us=%lld jitter_max_us=%lld "
           "frames_used=%llu frames_unknown=%llu bad_input_frames=%llu cpu_user_ms=%ld "
           "cpu_sys_ms=%ld max_rss_kib=%ld",
           static_cast<unsigned long long>(e.ticks), static_cast<unsigned long long>(overruns_),
           static_cast<long long>(jitter_sum_ / static_cast<std::int64_t>(wakes) / 1000),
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
    log_line(
        kInfo,
        "summary %s: rx_frames=%llu rx_drops=%llu rx_remote=%llu error_frames=%u "
        "bus_off=%u controller_overflows=%u tx_frames=%llu tx_drops=%llu events=%u "
        "reopens=%u bus=%s",
        ch.opts.interface, static_cast<unsigned long long>(ch.rx_frames),
        static_cast<unsigned long long>(ch.rx_drops), static_cast<unsigned long long>(ch.rx_remote),
        ch.bus.error_frames, ch.bus.bus_off_events, ch.bus.controller_rx_overflows,
        static_cast<unsigned long long>(ch.tx_frames), static_cast<unsigned long long>(ch.tx_drops),
        ch.events, ch.reopens, can::bus_state_name(ch.bus.state));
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

}  // namespace

int run_live(config::Config c, const LiveOptions& opt) {
  // Refused before anything opens, with the usage errors' exit code 2: a folder others may
  // write lets them plant links at the learned state's names (check_state_dir()).
  // The folder's lock, held until the daemon exits: one writer of the file at a time, and
  // `tcestd state reset` refuses while it is held.
  StateDirLock state_lock;
  if (!opt.state_dir.empty()) {
    std::string bad = check_state_dir(opt.state_dir);
    if (bad.empty()) bad = state_lock.acquire(opt.state_dir);
    if (bad == kStateDirLockHeld)
      bad = opt.state_dir +
            ": locked by another process (a tcestd run on the same folder, or "
            "a tcestd state reset or import writing it)";
    if (!bad.empty()) {
      log_line(kErr, "state directory %s", bad.c_str());
      return 2;
    }
  }
  // Signals arrive through a signalfd read by the loop: no handler runs asynchronously, the
  // loop sees them between two frames. Blocked before anything else so none is lost.
  sigset_t mask;
  sigemptyset(&mask);
  sigaddset(&mask, SIGTERM);
  sigaddset(&mask, SIGINT);
  sigaddset(&mask, SIGHUP);
  if (::sigprocmask(SIG_BLOCK, &mask, nullptr) != 0) {
    log_line(kErr, "sigprocmask: %s", std::strerror(errno));
    return 1;
  }
  const int sigfd = ::signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
  if (sigfd < 0) {
    log_line(kErr, "signalfd: %s", std::strerror(errno));
    return 1;
  }
  if (opt.state_dir.empty())
    log_line(kWarn,
             "no state directory (--state-dir, or StateDirectory= in the unit): learned "
             "state is not kept across restarts");
  if (opt.listen_only) c.outputs.listen_only = true;
  int rc = 0;
  for (;;) {
    if (c.outputs.listen_only)
      log_line(kInfo, "listen-only: estimating without transmitting (no socket sends on %s)",
               c.outputs.interface.c_str());
    // Ordered start: learned state, then the sockets and the loop; reverse on the way out.
    // The store (and its writer thread) lives as long as one configuration: a reload may
    // change the vehicle or the table's axis, hence the file's identity.
    auto store = std::make_unique<LearnedStateStore>(opt.state_dir, c);
    auto live = std::make_unique<Live>(c, opt, *store);
    live->load_state();
    std::string why;
    if (!live->start(sigfd, why)) {
      log_line(kErr, "start-up failed: %s", why.c_str());
      rc = 1;
      break;
    }
    config::Config next;
    const Live::Outcome out = live->run(next);
    ::sd_notify(0, out == Live::Outcome::kStop ? "STOPPING=1" : "RELOADING=1");
    log_line(kInfo, out == Live::Outcome::kStop ? "stopping" : "reloading: restarting the loop");
    live->close_all();
    // Synchronous: the writer thread finishes its file, then the final state is written.
    live->save_state();
    live->summary();
    live.reset();
    store.reset();
    if (out == Live::Outcome::kStop) break;
    c = std::move(next);
  }
  ::close(sigfd);
  return rc;
}

}  // namespace tcestd::daemon
