#include "tcestd/can/bus_state.hpp"

namespace tcestd::can {

const char* bus_state_name(BusState s) {
  switch (s) {
    case BusState::kErrorActive:
      return "error-active";
    case BusState::kErrorWarning:
      return "error-warning";
    case BusState::kErrorPassive:
      return "error-passive";
    case BusState::kBusOff:
      return "bus-off";
    case BusState::kStopped:
      return "stopped";
    case BusState::kDown:
      return "down";
    case BusState::kAbsent:
      return "absent";
    case BusState::kUnknown:
      return "unknown";
  }
  return "unknown";
}

bool apply_error_frame(const Frame& f, BusErrorState& s) {
  if (f.kind != FrameKind::kError) return false;
  const BusState before = s.state;
  const std::uint32_t cls = f.id;
  ++s.error_frames;
  // The kernel always sends 8 bytes; a shorter frame (only possible from a log or a fuzzer)
  // reads as zero details rather than past its length.
  auto byte = [&f](std::size_t i) -> std::uint8_t { return i < f.len ? f.data[i] : 0; };

  if (cls & (err::kProt | err::kBusError | err::kAck | err::kTxTimeout)) ++s.protocol_errors;
  if (cls & (err::kCrtl | err::kCnt)) {
    // Drivers fill data[6]/data[7] with the counters whenever they know them.
    s.tx_errors = byte(6);
    s.rx_errors = byte(7);
  }
  if (cls & err::kCrtl) {
    const std::uint8_t d = byte(1);
    if (d & crtl::kRxOverflow) ++s.controller_rx_overflows;
    // The most severe state a frame announces wins; "active" announces recovery.
    if (d & (crtl::kRxPassive | crtl::kTxPassive))
      s.state = BusState::kErrorPassive;
    else if (d & (crtl::kRxWarning | crtl::kTxWarning))
      s.state = BusState::kErrorWarning;
    else if (d & crtl::kActive)
      s.state = BusState::kErrorActive;
  }
  if (cls & err::kRestarted) {
    ++s.restarts;
    s.state = BusState::kErrorActive;
  }
  // Bus-off last: a frame with both bits (driver-dependent) leaves the controller off.
  if (cls & err::kBusOff) s.state = BusState::kBusOff;
  if (s.state == BusState::kBusOff && before != BusState::kBusOff) ++s.bus_off_events;
  return s.state != before;
}

}  // namespace tcestd::can
