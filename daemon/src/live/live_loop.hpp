// The live loop's state: the CAN channels, the engine, the timer and the signals, and what the
// loop counts. Start-up (constructor and start()) may allocate, log freely and fail; once
// run() is entered the loop only reads, decodes, ticks and sends into memory set up before:
// errors become counters and bus states, and log lines are rate-limited and formatted into a
// stack buffer, then copied into the run's log queue (LoopLog), so nothing in the loop
// touches the heap or waits on a log sink.
//
// Its member functions are defined by job: loop.cpp (start, the loop, the timer and the
// signals, shut-down), channels.cpp (the per-interface state machine, receive and send),
// save_schedule.cpp (the learned state), systemd_notify.cpp (sd_notify), stop_summary.cpp,
// status_publish.cpp (the snapshot `tcestd status` reads).
#pragma once

#include <sys/epoll.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "clock.hpp"
#include "loop_log.hpp"
#include "tcestd/can/bus_state.hpp"
#include "tcestd/can/socketcan.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/live.hpp"
#include "tcestd/daemon/state_store.hpp"
#include "tcestd/daemon/status_board.hpp"
#include "tcestd/daemon/tick_latency.hpp"

// Defined only in the allocation-counting build (alloc_count.cpp): the number of heap
// allocations so far. Weak, so the normal binary links without it.
extern "C" unsigned long long tcestd_allocations() __attribute__((weak));

namespace tcestd::daemon::live {

constexpr int kDrainBudget = 64;  ///< frames per socket per wake-up: the timer is never starved
constexpr std::uint32_t kTagSignal = 0xFFFF0001u;
constexpr std::uint32_t kTagTimer = 0xFFFF0002u;
constexpr std::uint64_t kWarmupTicks = 100;  ///< ticks after READY before allocations count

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

  /// Frames lost on receive: those the socket's queue dropped (rx_drops, SO_RXQ_OVFL) and
  /// those the controller's receive buffer lost (its overflow error frames). The status's and
  /// the summary's rx_drops, and HealthCounters::rx_drops summed over the channels.
  std::uint64_t rx_lost() const { return rx_drops + bus.controller_rx_overflows; }
  /// The bus state from the error frames, or the controller's when it reports a worse one.
  can::BusState bus_state() const {
    return controller ? std::max(bus.state, ctrl.state) : bus.state;
  }
};

class Live final : public TickSink {
 public:
  enum class Outcome { kStop, kReload };

  Live(const config::Config& c, const LiveOptions& o, LearnedStateStore& store)
      : cfg_(c),
        opt_(o),
        engine_(cfg_, *this),
        store_(store),
        log_(&engine_.counters().ticks),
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
  /// Publish a status snapshot to `board` once per timer period (status_publish.cpp), with
  /// the process's start (CLOCK_MONOTONIC) and the reloads so far.
  void report_status(StatusBoard* board, std::int64_t started_ns, std::uint32_t reloads);

  void on_tick(const est::Outputs& out, const OutputFrameSet& frames) override;

 private:
  // Start-up, the loop, the timer and the signals (loop.cpp).
  std::vector<std::uint32_t> filter_keys() const;
  bool open_channels(std::string& why);
  bool start_timer(std::int64_t& now, std::string& why);
  bool watch(int fd, std::uint32_t tag, const char* what, std::string& why);
  void apply_realtime();
  void start_schedules(std::int64_t now);
  void wake_up();
  bool dispatch(const epoll_event* events, int n);
  bool reload(config::Config& next);
  void count_allocations();
  void end_allocation_window();
  void on_signal();
  void on_timer();
  void housekeeping();
  // The per-interface state machine, receive and send (channels.cpp).
  bool open_channel(Channel& ch, std::string* why, int* err_out = nullptr);
  void drain(Channel& ch);
  void handle_frame(Channel& ch);
  void set_phase(Channel& ch, Phase p, const char* why);
  void lose_socket(Channel& ch);
  void refresh_health();
  void check_links();
  void reopen_absent();
  void poll_controllers();
  void transmit(const OutputFrameSet& frames);
  // The learned state's save schedule (save_schedule.cpp).
  void state_housekeeping();
  // The service manager (systemd_notify.cpp).
  void became_ready();
  void ping_watchdog();
  void notify_status();
  // The status snapshot (status_publish.cpp).
  void status_start();
  void status_tick(const est::Outputs& out);
  void publish_status();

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
  /// The timer's mean lateness over its wake-ups so far; 0 before the first.
  std::int64_t jitter_mean_ns() const {
    return timer_wakes_ ? jitter_sum_ / static_cast<std::int64_t>(timer_wakes_) : 0;
  }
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
  // `tcestd status`: where the snapshot goes (none without a status socket), and the loop's own.
  StatusBoard* status_ = nullptr;
  StatusSnapshot snap_{};
};

}  // namespace tcestd::daemon::live
