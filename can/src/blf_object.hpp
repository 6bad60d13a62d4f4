// The objects of a BLF file that carry a CAN frame (blf_log.hpp lays them out): which types
// are decoded, how long their bodies are at least, and the frame of a body. The containers
// and the stream of objects around them are blf_log.cpp's.
#pragma once

#include <cstddef>
#include <cstdint>

#include "tcestd/can/blf_log.hpp"

namespace tcestd::can::blf {

// Little-endian fields.
inline std::uint16_t u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | p[1] << 8);
}
inline std::uint32_t u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
inline std::uint64_t u64(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(u32(p)) | static_cast<std::uint64_t>(u32(p + 4)) << 32;
}

// Whether objects of this type carry a frame tcestd decodes.
bool decodes(std::uint32_t type);

// Minimum body (after the object header) of each decoded type.
std::size_t min_body(std::uint32_t type);

// The frame of a decoded object's body; nullptr, or what is wrong with it.
const char* decode_body(std::uint32_t type, const std::uint8_t* b, std::size_t n, BlfRecord& r);

}  // namespace tcestd::can::blf
