// A SocketCAN CAN_RAW socket owned by a move-only RAII type, and the controller queries of
// libsocketcan. This is the only I/O in can/: the codec, DBC and log headers stay pure.
//
// A socket is opened once per interface at start-up (and again when a removed interface
// comes back); receive() and send() never block, never allocate and never throw: every
// outcome is an IoStatus the loop turns into counters and bus state.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tcestd/can/bus_state.hpp"
#include "tcestd/can/frame.hpp"

namespace tcestd::can {

/// CAN_RAW accepts at most this many filters per socket (CAN_RAW_FILTER_MAX).
inline constexpr std::size_t kMaxFilters = 512;

struct SocketOptions {
  char interface[16] = {};  ///< NUL-terminated (IFNAMSIZ)
  /// Identifiers to receive, as can::frame_key values; the kernel drops every other data
  /// frame before it reaches the socket. Empty: receive no data frames (a transmit socket).
  std::vector<std::uint32_t> filter_keys;
  bool fd = false;           ///< CAN_RAW_FD_FRAMES: receive and send CAN FD frames
  bool error_frames = true;  ///< CAN_RAW_ERR_FILTER for the state-changing error classes
  int receive_buffer = 0;    ///< SO_RCVBUF in bytes, 0 = kernel default
};

enum class IoStatus : std::uint8_t {
  kOk,
  kWouldBlock,  ///< nothing to read / transmit queue full (EAGAIN)
  kNoBuffer,    ///< transmit queue full (ENOBUFS): the frame is dropped
  kDown,        ///< ENETDOWN: interface set down; the socket stays bound
  kNoDevice,    ///< ENODEV/ENXIO: interface removed; the socket must be re-created
  kError,       ///< anything else; errno in last_errno()
};

/// What the control messages of one received frame said.
struct RxMeta {
  std::int64_t realtime_ns = 0;  ///< SO_TIMESTAMPNS (CLOCK_REALTIME!)
  bool has_time = false;
  std::uint32_t dropped = 0;  ///< SO_RXQ_OVFL: frames the socket's queue dropped, cumulative
  bool has_dropped = false;
};

/// Link flags of an interface (SIOCGIFFLAGS).
enum class LinkState : std::uint8_t { kUp, kDown, kAbsent, kError };

class CanSocket {
 public:
  CanSocket() = default;
  ~CanSocket();
  CanSocket(CanSocket&& o) noexcept;
  CanSocket& operator=(CanSocket&& o) noexcept;
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;

  /// Create, configure and bind. On failure the socket is invalid, `err` holds errno and
  /// `step` names the call that failed (static text).
  static CanSocket open(const SocketOptions& o, int& err, const char*& step);

  bool valid() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  int ifindex() const { return ifindex_; }
  void close();

  /// Read one frame without blocking. Allocates nothing.
  IoStatus receive(Frame& f, RxMeta& meta);
  /// Send one frame without blocking; a full queue answers kNoBuffer or kWouldBlock.
  IoStatus send(const Frame& f);
  /// Link state of this socket's interface.
  LinkState link_state() const;
  int last_errno() const { return errno_; }

 private:
  int fd_ = -1;
  int ifindex_ = 0;
  bool fd_frames_ = false;
  char ifname_[16] = {};
  int errno_ = 0;
};

/// Link state of an interface by name, using any socket `fd` for the ioctl.
LinkState query_link(int fd, const char* ifname);

/// What libsocketcan reports of a real controller. On vcan (no CAN netlink attributes)
/// every call fails: `supported` false is the normal answer there, not an error.
struct ControllerInfo {
  bool supported = false;
  BusState state = BusState::kUnknown;
  std::uint16_t tx_errors = 0;
  std::uint16_t rx_errors = 0;
  std::uint32_t bus_off = 0;  ///< can_device_stats
  std::uint32_t restarts = 0;
  std::uint32_t error_passive = 0;
  std::uint64_t rx_dropped = 0;  ///< link statistics: frames the driver dropped
  std::uint64_t rx_over_errors = 0;
  std::uint32_t restart_ms = 0;  ///< automatic bus-off restart delay (0 = off)
};

/// Query controller state, error counters and statistics.
void query_controller(const char* ifname, ControllerInfo& info);
/// Restart a controller after bus-off (refused by the kernel unless BUS_OFF and restart_ms 0).
bool restart_controller(const char* ifname);

}  // namespace tcestd::can
