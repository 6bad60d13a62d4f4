// The state of one CAN interface as the daemon tracks it, and the decoding of the kernel's
// error frames (linux/can/error.h) into it. Pure logic: no socket, no kernel headers, so the
// decoder is unit-tested and fuzzed on machines without CAN.
//
// Error frames carry their class in the identifier (CAN_ERR_FLAG | class bits) and details in
// the payload, e.g. as candump writes them:
//   20000040#0000000000000000   bus-off
//   20000100#0000000000000000   controller restarted (back to error-active)
//   20000004#0020000000000000   controller problem, data[1] = TX passive
//   20000004#0040000000000000   controller problem, data[1] = back to error-active
//   20000200#0000000000000A05   error counters in data[6] (TX) and data[7] (RX)
#pragma once

#include <cstdint>

#include "tcestd/can/frame.hpp"

namespace tcestd::can {

/// Published as TcBusState in the BUS frame: the first four follow linux/can/netlink.h's
/// enum can_state; the others are what a socket sees of the interface itself.
enum class BusState : std::uint8_t {
  kErrorActive = 0,   ///< normal
  kErrorWarning = 1,  ///< an error counter reached 96
  kErrorPassive = 2,  ///< an error counter reached 128
  kBusOff = 3,        ///< TX error counter reached 256: the controller no longer sends
  kStopped = 4,       ///< controller stopped (libsocketcan's CAN_STATE_STOPPED/SLEEPING)
  kDown = 5,          ///< interface administratively down (reads failed with ENETDOWN)
  kAbsent = 6,        ///< interface gone (ENODEV): socket closed, re-created when it returns
  kUnknown = 7,       ///< not opened yet
};

const char* bus_state_name(BusState s);

/// Details of data[1] for error class kCrtl (linux/can/error.h CAN_ERR_CRTL_*).
namespace crtl {
inline constexpr std::uint8_t kRxOverflow = 0x01;
inline constexpr std::uint8_t kTxOverflow = 0x02;
inline constexpr std::uint8_t kRxWarning = 0x04;
inline constexpr std::uint8_t kTxWarning = 0x08;
inline constexpr std::uint8_t kRxPassive = 0x10;
inline constexpr std::uint8_t kTxPassive = 0x20;
inline constexpr std::uint8_t kActive = 0x40;
}  // namespace crtl

/// What the error frames of one interface have said so far. Counters only grow.
struct BusErrorState {
  BusState state = BusState::kErrorActive;  ///< controller state from error frames
  std::uint8_t tx_errors = 0;               ///< last reported (class kCnt, or data[6]/[7])
  std::uint8_t rx_errors = 0;
  std::uint32_t error_frames = 0;             ///< every error frame seen
  std::uint32_t bus_off_events = 0;           ///< transitions into bus-off
  std::uint32_t restarts = 0;                 ///< controller restarted frames
  std::uint32_t controller_rx_overflows = 0;  ///< CAN_ERR_CRTL_RX_OVERFLOW: frames lost in hardware
  std::uint32_t protocol_errors = 0;          ///< kProt / kBusError / kAck / kTxTimeout
};

/// Apply one error frame (`f.kind == FrameKind::kError`; other frames are ignored). Returns
/// true when the controller state changed. Allocates nothing.
bool apply_error_frame(const Frame& f, BusErrorState& s);

}  // namespace tcestd::can
