// Vector's ASCII log format (.asc), as CANoe/CANalyzer and python-can's ASCWriter write it:
//
//   date Thu Dec 24 03:56:01.000 pm 2026          measurement start, local time
//   base hex  timestamps absolute                 identifiers and data in hex (or dec);
//                                                 times from the start (or from the last event)
//   internal events logged
//   Begin Triggerblock Thu Dec 24 03:56:01.000 pm 2026    start of this block's times
//      0.000660 1  1A0             Rx   d 8 19 00 4A 24 01 00 00 00  Length = 0 ...
//      0.001762 1  12345678x       Tx   d 2 01 02         extended identifier ('x')
//      0.002000 1  123             Rx   r 4               remote frame, DLC 4
//      0.003000 1  ErrorFrame                             error frame
//      0.004000 CANFD   1 Rx  123  Name  1 0 9 12 00 .. 0B 0 0 3000 0 ...   CAN FD frame:
//               channel, direction, identifier, optional symbolic name, BRS, ESI, DLC (hex),
//               data length (decimal), the data, then duration, length, flags (hex), ...
//   End TriggerBlock
//
// Channels are 1-based as Vector numbers them. Lines that carry no frame (comments, the
// header, `Start of measurement`, statistics, chip states, other buses) are skipped; a line
// that starts with a timestamp and has the shape of a CAN frame but not its contents is an
// error. Timestamps are integer nanoseconds, 1 to 9 fraction digits. Pure text: the measurement
// start is handed back as civil time (no time zone: the file has none), the caller turns it
// into an instant.
#pragma once

#include <cstdint>
#include <string_view>

#include "tcestd/can/frame.hpp"

namespace tcestd::can {

/// A date and time as the file writes it (local time of the machine that wrote it).
struct CivilTime {
  int year = 1970;
  int month = 1;                ///< 1..12
  int day = 1;                  ///< 1..31
  int hour = 0;                 ///< 0..23 (12-hour text with am/pm converted)
  int minute = 0;               ///< 0..59
  int second = 0;               ///< 0..60
  std::int32_t nanosecond = 0;  ///< fraction of the second as written (milliseconds in practice)
};

struct AscRecord {
  std::int64_t time_ns = 0;  ///< since the measurement start (the last `date`/`Begin Triggerblock`)
  std::uint16_t channel = 0;  ///< 1-based
  Frame frame;
  CivilTime start;  ///< kStart: the measurement start the following times count from
};

enum class AscStatus : std::uint8_t {
  kFrame,  ///< `record` holds a frame at `record.time_ns` on `record.channel`
  kStart,  ///< a measurement start (`date` or `Begin Triggerblock` with a date) in `record.start`
  kSkip,   ///< no frame on this line
  kError,  ///< malformed; `reason` says what was expected, `column` where (1-based)
};

struct AscLineResult {
  AscStatus status = AscStatus::kSkip;
  const char* reason = nullptr;  ///< static text, never allocated
  int column = 0;
};

/// Reads an ASC file line by line; keeps what the header says (number base, absolute or
/// relative times, the running time of relative files). Allocates nothing.
class AscParser {
 public:
  /// One line, without or with its "\n" / "\r\n".
  AscLineResult parse_line(std::string_view line, AscRecord& record);

  bool decimal() const { return base_ == 10; }
  bool relative_times() const { return relative_; }

 private:
  AscLineResult parse_event(std::string_view line, AscRecord& record);

  int base_ = 16;          ///< `base hex` (the default, as Vector's) or `base dec`
  bool relative_ = false;  ///< `timestamps relative`: each time counts from the event before
  std::int64_t last_event_ns_ = 0;  ///< time of the last event, for relative times
};

}  // namespace tcestd::can
