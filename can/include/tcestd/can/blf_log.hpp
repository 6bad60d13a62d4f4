// Vector's Binary Logging Format (.blf), as CANoe/CANalyzer and python-can's BLFWriter write
// it. No specification is published; the layout here is the one python-can's reader and
// Toby Lorenz's vector_blf library read (all fields little-endian):
//
//   file header    "LOGG", header size (144), application and format versions, file size,
//                  uncompressed size, object count, start and stop time (Windows SYSTEMTIME:
//                  8 x u16 year, month, weekday, day, hour, minute, second, milliseconds)
//   objects        "LOBJ", header size u16, header version u16, object size u32 (header
//                  included), object type u32; each followed by (object size % 4) padding
//     LOG_CONTAINER (10): compression u16 (0 none, 2 zlib), 6 reserved, uncompressed size
//                  u32, 4 reserved, then the data: more objects, which may run on into the
//                  next container
//     inside       header version 1: flags u32 (1: time in 10 us, 2: in ns), client u16,
//                  object version u16, time u64; version 2: flags u32, time status u8,
//                  reserved u8, object version u16, time u64, original time u64
//       CAN_MESSAGE (1), CAN_MESSAGE2 (86): channel u16, flags u8 (0x80 remote), DLC u8,
//                  id u32 (bit 31 extended), data[8]
//       CAN_ERROR_EXT (73): channel u16, length u16, flags u32, ECC u8, position u8, DLC u8,
//                  reserved u8, frame length u32, id u32, extended flags u16, reserved u16,
//                  data[8]
//       CAN_FD_MESSAGE (100): channel u16, flags u8, DLC u8, id u32, frame length u32, bit
//                  count u8, FD flags u8 (1 EDL, 2 BRS, 4 ESI), valid bytes u8, 5 reserved,
//                  data[64]
//       CAN_FD_MESSAGE_64 (101): channel u8, DLC u8, valid bytes u8, TX count u8, id u32,
//                  frame length u32, flags u32 (0x10 remote, 0x1000 EDL, 0x2000 BRS, 0x4000
//                  ESI), 5 x u32 bit timing and offsets, bit count u16, direction u8,
//                  extended data offset u8, CRC u32, then the data
//
// BlfReader is pure code: it is handed the file's bytes in pieces of any size, inflates the
// containers with zlib into a fixed buffer and hands back one object at a time. Nothing is
// allocated after construction. A malformed object is reported with the file offset of the
// object (of its container, and the byte within the container's data, for a compressed one)
// and the reader goes on after it: a bad signature is searched past, a bad container skipped.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "tcestd/can/frame.hpp"

namespace tcestd::can {

/// Object types tcestd reads; every other type is skipped and counted.
namespace blf {
inline constexpr std::uint32_t kCanMessage = 1;
inline constexpr std::uint32_t kLogContainer = 10;
inline constexpr std::uint32_t kCanErrorExt = 73;
inline constexpr std::uint32_t kCanMessage2 = 86;
inline constexpr std::uint32_t kCanFdMessage = 100;
inline constexpr std::uint32_t kCanFdMessage64 = 101;
inline constexpr std::size_t kFileHeaderSize = 144;
}  // namespace blf

/// The file header's start time (Windows SYSTEMTIME), local time of the machine that wrote it.
struct BlfSystemTime {
  std::uint16_t year = 0;  ///< 0 when the writer had no start time
  std::uint16_t month = 0;
  std::uint16_t day_of_week = 0;
  std::uint16_t day = 0;
  std::uint16_t hour = 0;
  std::uint16_t minute = 0;
  std::uint16_t second = 0;
  std::uint16_t milliseconds = 0;
};

struct BlfRecord {
  std::int64_t time_ns = 0;       ///< since the file's start time
  std::uint16_t channel = 0;      ///< 1-based, as Vector numbers channels
  std::uint32_t object_type = 0;  ///< kFrame and kSkipped: the object's type
  Frame frame;
};

enum class BlfStatus : std::uint8_t {
  kFrame,      ///< `record` holds a frame
  kSkipped,    ///< an object of a type without a CAN frame; `record.object_type` says which
  kNeedInput,  ///< everything handed over is read: feed() more, or finish()
  kError,      ///< a malformed object or header: error_reason(), error_offset()
  kEnd,        ///< finish() was called and everything is read
};

class BlfReader {
 public:
  BlfReader();
  ~BlfReader();
  BlfReader(const BlfReader&) = delete;
  BlfReader& operator=(const BlfReader&) = delete;

  /// The next bytes of the file. They are read in place: keep them unchanged until next()
  /// returns kNeedInput.
  void feed(const std::uint8_t* data, std::size_t size);
  /// No more bytes: the file ends here.
  void finish();

  BlfStatus next(BlfRecord& record);

  /// After the first kFrame or kSkipped: the file header's start time.
  const BlfSystemTime& start_time() const;
  /// The last kError: what was expected (static text), the file offset it refers to, and for
  /// an object inside a container the byte of the container's data where it starts (else -1).
  const char* error_reason() const;
  std::uint64_t error_offset() const;
  std::int64_t error_inner_offset() const;
  /// Containers and objects read so far (containers are not counted as objects).
  std::uint64_t containers() const;
  std::uint64_t objects() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace tcestd::can
