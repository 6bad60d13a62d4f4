// The frames of BLF objects: CAN_MESSAGE, CAN_MESSAGE2, CAN_ERROR_EXT, CAN_FD_MESSAGE and
// CAN_FD_MESSAGE_64 (blf_log.hpp).
#include "blf_object.hpp"

#include <cstring>

namespace tcestd::can::blf {

bool decodes(std::uint32_t type) {
  return type == blf::kCanMessage || type == blf::kCanMessage2 || type == blf::kCanErrorExt ||
         type == blf::kCanFdMessage || type == blf::kCanFdMessage64;
}

// Minimum body (after the object header) of each decoded type.
std::size_t min_body(std::uint32_t type) {
  switch (type) {
    case blf::kCanMessage:
    case blf::kCanMessage2:
      return 16;
    case blf::kCanErrorExt:
      return 32;
    case blf::kCanFdMessage:
      return 84;
    default:
      return 40;  // kCanFdMessage64, without its data
  }
}

namespace {

// A classic frame's length and raw DLC from its DLC 0..15.
void set_classic_dlc(Frame& f, std::uint8_t dlc) {
  f.len = dlc > kClassicMaxLen ? kClassicMaxLen : dlc;
  if (dlc > kClassicMaxLen) f.raw_dlc = dlc;
}

const char* decode_frame(std::uint32_t type, const std::uint8_t* b, std::size_t n, BlfRecord& r) {
  Frame& f = r.frame;
  f = Frame{};
  if (type == blf::kCanFdMessage64) {
    r.channel = b[0];
    const std::uint8_t dlc = b[1], valid = b[2];
    const std::uint32_t id = u32(b + 4), flags = u32(b + 12);
    if (dlc > 15) return "DLC above 15";
    if (valid > kFdMaxLen) return "more than 64 valid data bytes";
    if (40u + valid > n) return "object shorter than its valid data bytes";
    f.extended = (id & 0x80000000u) != 0;
    f.id = id & (f.extended ? kEffMask : kSffMask);
    if (flags & 0x1000) {
      if (flags & 0x10) return "a CAN FD frame cannot be a remote frame";
      f.fd = true;
      f.len = fd_dlc_to_len(dlc);
      f.fd_flags = static_cast<std::uint8_t>(((flags & 0x2000) ? kFdBrs : 0) |
                                             ((flags & 0x4000) ? kFdEsi : 0));
    } else {
      set_classic_dlc(f, dlc);
      if (flags & 0x10) f.kind = FrameKind::kRemote;
    }
    if (f.kind == FrameKind::kData && valid < f.len)
      return "fewer valid data bytes than the DLC gives";
    if (f.kind == FrameKind::kData) std::memcpy(f.data.data(), b + 40, f.len);
    return nullptr;
  }
  r.channel = u16(b);
  if (type == blf::kCanErrorExt) {
    const std::uint8_t dlc = b[10];
    f.kind = FrameKind::kError;
    f.extended = true;
    f.id = u32(b + 16) & kEffMask;
    f.len = dlc > kClassicMaxLen ? kClassicMaxLen : dlc;
    std::memcpy(f.data.data(), b + 24, f.len);
    return nullptr;
  }
  const std::uint8_t flags = b[2], dlc = b[3];
  const std::uint32_t id = u32(b + 4);
  if (dlc > 15) return "DLC above 15";
  f.extended = (id & 0x80000000u) != 0;
  f.id = id & (f.extended ? kEffMask : kSffMask);
  const bool remote = (flags & 0x80) != 0;
  if (type == blf::kCanFdMessage && (b[13] & 0x01)) {
    if (remote) return "a CAN FD frame cannot be a remote frame";
    const std::uint8_t valid = b[14];
    f.fd = true;
    f.len = fd_dlc_to_len(dlc);
    f.fd_flags =
        static_cast<std::uint8_t>(((b[13] & 0x02) ? kFdBrs : 0) | ((b[13] & 0x04) ? kFdEsi : 0));
    if (valid > kFdMaxLen) return "more than 64 valid data bytes";
    if (valid < f.len) return "fewer valid data bytes than the DLC gives";
    std::memcpy(f.data.data(), b + 20, f.len);
    return nullptr;
  }
  set_classic_dlc(f, dlc);
  if (remote) {
    f.kind = FrameKind::kRemote;
    return nullptr;
  }
  std::memcpy(f.data.data(), b + (type == blf::kCanFdMessage ? 20 : 8), f.len);
  return nullptr;
}

}  // namespace

// The frame of a decoded object's body; nullptr, or what is wrong with it.
const char* decode_body(std::uint32_t type, const std::uint8_t* b, std::size_t n, BlfRecord& r) {
  const char* why = decode_frame(type, b, n, r);
  if (!why && r.channel == 0) why = "channel 0 (Vector numbers channels from 1)";
  return why;
}

}  // namespace tcestd::can::blf
