// One CAN interface per Channel: its socket opened and re-opened, its link and bus states, what it
// receives into the engine and what the ticks send on it.
#include <sys/epoll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "live_loop.hpp"
#include "tcestd/daemon/time_base.hpp"

namespace tcestd::daemon::live {
namespace {

std::uint32_t sat32(std::uint64_t v) {
  return v > 0xFFFFFFFFu ? 0xFFFFFFFFu : std::uint32_t(v);
}

}  // namespace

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
        log_.log(LogKind::kRx, now_, kWarn, ch.opts.interface, "%s: receive: %s", ch.opts.interface,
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
               ch.opts.interface, "%s: bus %s -> %s (error frame class 0x%03X)", ch.opts.interface,
               can::bus_state_name(before), can::bus_state_name(ch.bus.state), frame_.id);
      if (ch.bus.state == can::BusState::kBusOff) {
        ++ch.events;
        // Nothing this controller receives or sends is current any more.
        if (ch.inputs) engine_.invalidate_inputs();
        if (cfg_.live.restart_bus_off && ch.controller && ch.ctrl.restart_ms == 0 &&
            !can::restart_controller(ch.opts.interface))
          log_.log(LogKind::kBus, now_, kWarn, ch.opts.interface, "%s: bus-off restart refused: %s",
                   ch.opts.interface, std::strerror(errno));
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

void Live::set_phase(Channel& ch, Phase p, const char* why) {
  if (ch.phase == p) return;
  const Phase before = ch.phase;
  ch.phase = p;
  log_.log(LogKind::kLink, now_, p == Phase::kUp ? kInfo : kWarn, ch.opts.interface,
           "%s: %s -> %s: %s", ch.opts.interface,
           link_phase_name(static_cast<std::uint8_t>(before)),
           link_phase_name(static_cast<std::uint8_t>(p)), why);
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
    std::uint8_t s = static_cast<std::uint8_t>(ch.bus_state());
    if (ch.phase == Phase::kDown) s = static_cast<std::uint8_t>(can::BusState::kDown);
    if (ch.phase == Phase::kAbsent) s = static_cast<std::uint8_t>(can::BusState::kAbsent);
    worst = std::max(worst, s);
    rx += ch.rx_lost();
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

void Live::check_links() {
  // A socket on a downed interface stays bound but says nothing when it comes back up.
  next_link_check_ = now_ + 100 * kMs;
  for (Channel& ch : channels_)
    if (ch.phase == Phase::kDown && ch.sock.valid() && ch.sock.link_state() == can::LinkState::kUp)
      set_phase(ch, Phase::kUp, "interface up again");
}

void Live::reopen_absent() {
  next_reopen_ = now_ + 500 * kMs;
  for (Channel& ch : channels_) {
    if (ch.phase != Phase::kAbsent) continue;
    if (open_channel(ch, nullptr)) {
      ++ch.reopens;
      log_.log(LogKind::kLink, now_, kInfo, ch.opts.interface,
               "%s: interface back: socket re-created and re-bound%s", ch.opts.interface,
               ch.phase == Phase::kDown ? " (still down)" : "");
    }
  }
}

void Live::poll_controllers() {
  next_ctrl_ = now_ + kSec;
  for (Channel& ch : channels_) {
    if (!ch.controller || !ch.sock.valid()) continue;
    const can::BusState before = ch.ctrl.state;
    can::query_controller(ch.opts.interface, ch.ctrl);
    if (ch.ctrl.state != before)
      log_.log(LogKind::kBus, now_, kWarn, ch.opts.interface,
               "%s: controller %s -> %s (tx/rx errors %u/%u)", ch.opts.interface,
               can::bus_state_name(before), can::bus_state_name(ch.ctrl.state), ch.ctrl.tx_errors,
               ch.ctrl.rx_errors);
    if (ch.ctrl.state == can::BusState::kBusOff && cfg_.live.restart_bus_off &&
        ch.ctrl.restart_ms == 0)
      can::restart_controller(ch.opts.interface);
  }
}

void Live::transmit(const OutputFrameSet& frames) {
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
        log_.log(LogKind::kTx, now_, kWarn, ch->opts.interface,
                 "%s: transmit queue full: output frame dropped", ch->opts.interface);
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
        log_.log(LogKind::kTx, now_, kWarn, ch->opts.interface, "%s: send: %s", ch->opts.interface,
                 std::strerror(ch->sock.last_errno()));
        break;
    }
  }
}

}  // namespace tcestd::daemon::live
