// A CAN frame as the rest of tcestd sees it: classic (up to 8 bytes) or FD (up to 64 bytes).
// Plain data, no kernel headers, so the codec and the log reader build on any machine.
#pragma once

#include <array>
#include <cstdint>

namespace tcestd::can {

inline constexpr std::uint32_t kSffMask = 0x7FFu;       ///< 11-bit identifier
inline constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;  ///< 29-bit identifier
inline constexpr std::uint32_t kErrFlag = 0x20000000u;  ///< CAN_ERR_FLAG of linux/can.h
inline constexpr std::uint8_t kClassicMaxLen = 8;
inline constexpr std::uint8_t kFdMaxLen = 64;

/// FD flags as candump writes them after `##` (linux/can.h CANFD_BRS, CANFD_ESI, CANFD_FDF).
inline constexpr std::uint8_t kFdBrs = 0x01;
inline constexpr std::uint8_t kFdEsi = 0x02;
inline constexpr std::uint8_t kFdFdf = 0x04;

/// Error classes of linux/can/error.h carried in the identifier of an error frame.
namespace err {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArb = 0x002;
inline constexpr std::uint32_t kCrtl = 0x004;  ///< data[1] holds the controller state bits
inline constexpr std::uint32_t kProt = 0x008;
inline constexpr std::uint32_t kTrx = 0x010;
inline constexpr std::uint32_t kAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
inline constexpr std::uint32_t kCnt = 0x200;  ///< data[6] TX, data[7] RX error counter
}  // namespace err

enum class FrameKind : std::uint8_t { kData, kRemote, kError };

struct Frame {
  std::uint32_t id = 0;   ///< identifier without flags (11 or 29 bits; error class bits for kError)
  bool extended = false;  ///< 29-bit identifier
  bool fd = false;        ///< CAN FD frame (`##` in a log)
  FrameKind kind = FrameKind::kData;
  std::uint8_t len = 0;       ///< payload length in bytes (0..8 classic, 0..64 FD)
  std::uint8_t raw_dlc = 0;   ///< classic frames with len 8: raw DLC 9..15 if given (`_X`), else 0
  std::uint8_t fd_flags = 0;  ///< BRS/ESI/FDF nibble of an FD frame
  std::array<std::uint8_t, kFdMaxLen> data{};
};

/// The payload length of a CAN FD frame's DLC 0..15 (ISO 11898-1: 0-8, 12, 16, 20, 24, 32,
/// 48, 64); 0xFF for a DLC above 15.
constexpr std::uint8_t fd_dlc_to_len(std::uint8_t dlc) {
  constexpr std::uint8_t kLen[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  return dlc < 16 ? kLen[dlc] : 0xFF;
}

/// Key that tells frames apart by identifier: the extended bit is part of the identity.
constexpr std::uint32_t frame_key(std::uint32_t id, bool extended) {
  return extended ? (id | 0x80000000u) : id;
}

}  // namespace tcestd::can
