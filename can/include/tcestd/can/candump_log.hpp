// can-utils' log format, exactly as `candump -l` writes it and `canplayer` reads it:
//
//   (1700000000.123456) can0 123#DEADBEEF         standard ID, 3 hex digits
//   (1700000000.123456) can0 12345678#0102        extended ID, 8 hex digits
//   (1700000000.123456) can0 123#R                remote frame (`R<len>` gives its length)
//   (1700000000.123456) can0 123#1122334455667788_E   classic frame, raw DLC 9..F
//   (1700000000.123456) can0 123##5AABB           CAN FD, flags nibble then data
//   (1700000000.123456) can0 20000040#0000000000000000  error frame (CAN_ERR_FLAG set)
//
// Data bytes may be separated by '.'; interface names may be padded by extra spaces; a
// trailing ` R`/` T` direction mark (candump -x) is accepted and ignored. Lines that do not
// start with '(' carry no frame (candump's `DROPCOUNT:` lines, comments) and are skipped as
// canplayer skips them. Timestamps stay integer nanoseconds; 1 to 9 fraction digits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tcestd/can/frame.hpp"

namespace tcestd::can {

struct LogRecord {
  std::int64_t time_ns = 0;  ///< seconds * 1e9 + fraction, exactly as written
  std::uint8_t frac_digits = 6;
  char iface[16] = {};  ///< NUL-terminated (IFNAMSIZ)
  Frame frame;
};

enum class LineStatus : std::uint8_t {
  kFrame,  ///< `record` holds the frame
  kSkip,   ///< no frame on this line (does not start with '(' or is blank)
  kError,  ///< malformed; `reason` says what was expected, `column` where (1-based)
};

struct LineResult {
  LineStatus status = LineStatus::kSkip;
  const char* reason = nullptr;  ///< static text, never allocated
  int column = 0;
};

/// Parse one line (without or with its trailing '\n' / "\r\n"). Allocates nothing.
LineResult parse_log_line(std::string_view line, LogRecord& record);

/// Longest line format_log_line can write, including the newline.
inline constexpr std::size_t kMaxLogLine = 200;

/// Write one line as `candump -l` does, ending in '\n'; returns its length. `buf` must hold
/// kMaxLogLine bytes. Seconds zero-padded to 10 digits, 6 fraction digits, upper-case hex.
std::size_t format_log_line(char* buf, std::int64_t time_ns, std::string_view iface,
                            const Frame& frame);

/// The two halves of format_log_line, for writers that put several frames at one time:
/// `(SSSSSSSSSS.ffffff) iface ` (with the trailing space) and `frame\n`.
std::size_t format_log_prefix(char* buf, std::int64_t time_ns, std::string_view iface);
std::size_t format_log_frame(char* buf, const Frame& frame);

}  // namespace tcestd::can
