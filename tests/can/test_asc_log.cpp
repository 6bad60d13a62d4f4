#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "tcestd/can/asc_log.hpp"
#include "tcestd/can/log_format.hpp"

using namespace tcestd::can;

namespace {

AscRecord parse_ok(AscParser& p, std::string_view line) {
  AscRecord r;
  const AscLineResult res = p.parse_line(line, r);
  INFO(line << " -> " << (res.reason ? res.reason : ""));
  REQUIRE(res.status == AscStatus::kFrame);
  return r;
}

AscRecord parse_ok(std::string_view line) {
  AscParser p;
  return parse_ok(p, line);
}

AscLineResult parse_bad(AscParser& p, std::string_view line) {
  AscRecord r;
  const AscLineResult res = p.parse_line(line, r);
  INFO(line);
  REQUIRE(res.status == AscStatus::kError);
  REQUIRE(res.reason != nullptr);
  REQUIRE(res.column >= 1);
  return res;
}

AscLineResult parse_bad(std::string_view line) {
  AscParser p;
  return parse_bad(p, line);
}

AscStatus status(AscParser& p, std::string_view line) {
  AscRecord r;
  return p.parse_line(line, r).status;
}

}  // namespace

TEST_CASE("classic frames as CANoe and python-can write them", "[asc]") {
  const AscRecord a = parse_ok("   0.000660 1  1A0             Rx   d 8 19 00 4A 24 01 00 00 00\n");
  REQUIRE(a.time_ns == 660'000);
  REQUIRE(a.channel == 1);
  REQUIRE(a.frame.id == 0x1A0);
  REQUIRE_FALSE(a.frame.extended);
  REQUIRE(a.frame.kind == FrameKind::kData);
  REQUIRE(a.frame.len == 8);
  REQUIRE(a.frame.data[0] == 0x19);
  REQUIRE(a.frame.data[3] == 0x24);

  // Extended identifier, a trailer after the data (CANoe's Length/BitCount), CRLF, Tx.
  const AscRecord b = parse_ok(
      "12.345678901 2  1ABCDEF0x       Tx   d 2 DE AD  Length = 228000 BitCount = 118 ID = 1\r\n");
  REQUIRE(b.time_ns == 12'345'678'901);
  REQUIRE(b.channel == 2);
  REQUIRE(b.frame.extended);
  REQUIRE(b.frame.id == 0x1ABCDEF0);
  REQUIRE(b.frame.len == 2);
  REQUIRE(b.frame.data[1] == 0xAD);

  const AscRecord empty = parse_ok("1.0 1 7FF Rx d 0");
  REQUIRE(empty.frame.len == 0);
  REQUIRE(empty.frame.id == 0x7FF);
}

TEST_CASE("remote, error and raw-DLC frames", "[asc]") {
  const AscRecord r = parse_ok("0.5 1 123 Rx r");
  REQUIRE(r.frame.kind == FrameKind::kRemote);
  REQUIRE(r.frame.len == 0);
  const AscRecord r4 = parse_ok("0.5 1 123 Rx r 4");
  REQUIRE(r4.frame.kind == FrameKind::kRemote);
  REQUIRE(r4.frame.len == 4);

  const AscRecord e = parse_ok("0.25 3  ErrorFrame ECC: 10100010");
  REQUIRE(e.frame.kind == FrameKind::kError);
  REQUIRE(e.channel == 3);

  const AscRecord raw = parse_ok("0.5 1 123 Rx d F 01 02 03 04 05 06 07 08");
  REQUIRE(raw.frame.len == 8);
  REQUIRE(raw.frame.raw_dlc == 15);
}

TEST_CASE("CAN FD lines, with and without a symbolic name", "[asc]") {
  const AscRecord a = parse_ok(
      "   1.000000 CANFD   1 Rx 123                                   1 0 9 12 00 01 02 03 04 05 "
      "06 07 08 09 0A 0B        0    0     3000        0        0        0        0        0");
  REQUIRE(a.channel == 1);
  REQUIRE(a.frame.fd);
  REQUIRE(a.frame.len == 12);
  REQUIRE(a.frame.data[11] == 0x0B);
  REQUIRE(a.frame.fd_flags == kFdBrs);

  const AscRecord b = parse_ok("2.0 CANFD 2 Tx 1234x EngineData 0 1 2 2 AA BB 0 0 1000 0");
  REQUIRE(b.channel == 2);
  REQUIRE(b.frame.extended);
  REQUIRE(b.frame.id == 0x1234);
  REQUIRE(b.frame.fd_flags == kFdEsi);
  REQUIRE(b.frame.len == 2);

  // EDL clear in the flags: a classic frame logged on a CAN FD channel.
  const AscRecord c = parse_ok("3.0 CANFD 1 Rx 100 0 0 3 3 01 02 03 0 0 0 0");
  REQUIRE_FALSE(c.frame.fd);
  REQUIRE(c.frame.len == 3);

  const AscRecord e = parse_ok("4.0 CANFD 1 Rx ErrorFrame 0 0 0");
  REQUIRE(e.frame.kind == FrameKind::kError);
}

TEST_CASE("the header: dates, base, relative times", "[asc]") {
  AscParser p;
  AscRecord r;
  REQUIRE(p.parse_line("date Thu Dec 24 03:56:01.123 pm 2026", r).status == AscStatus::kStart);
  REQUIRE(r.start.year == 2026);
  REQUIRE(r.start.month == 12);
  REQUIRE(r.start.day == 24);
  REQUIRE(r.start.hour == 15);
  REQUIRE(r.start.minute == 56);
  REQUIRE(r.start.second == 1);
  REQUIRE(r.start.nanosecond == 123'000'000);
  REQUIRE(p.parse_line("date Mon Jan 5 12:00:00 am 2026", r).status == AscStatus::kStart);
  REQUIRE(r.start.hour == 0);
  REQUIRE(p.parse_line("date Di Okt 7 17:05:09 2025", r).status == AscStatus::kStart);
  REQUIRE(r.start.month == 10);
  REQUIRE(r.start.hour == 17);
  REQUIRE(r.start.nanosecond == 0);
  REQUIRE(p.parse_line("Begin Triggerblock Thu Dec 24 03:56:01.5 PM 2026", r).status ==
          AscStatus::kStart);
  REQUIRE(r.start.nanosecond == 500'000'000);
  REQUIRE(status(p, "Begin Triggerblock") == AscStatus::kSkip);
  // python-can 4.1's ASCWriter writes `01.143143` as `01.` (its str.replace cuts both halves).
  REQUIRE(p.parse_line("date Fri Dec 25 03:16:01. AM 2026", r).status == AscStatus::kStart);
  REQUIRE(r.start.second == 1);
  REQUIRE(r.start.nanosecond == 0);

  REQUIRE(status(p, "base dec  timestamps relative") == AscStatus::kSkip);
  REQUIRE(p.decimal());
  REQUIRE(p.relative_times());
  // Decimal identifiers and data; each time counts from the event before, frame or not.
  const AscRecord a = parse_ok(p, "1.000000 1 291 Rx d 2 255 16");
  REQUIRE(a.frame.id == 291);
  REQUIRE(a.frame.data[0] == 255);
  REQUIRE(a.time_ns == 1'000'000'000);
  REQUIRE(status(p, "0.500000 1 Statistic: D 0 R 0 XD 0 XR 0 E 0 O 0 B 0.00%") == AscStatus::kSkip);
  const AscRecord b = parse_ok(p, "0.250000 1 100x Rx d 0");
  REQUIRE(b.time_ns == 1'750'000'000);
  REQUIRE(b.frame.extended);
  REQUIRE(b.frame.id == 100);

  REQUIRE(status(p, "base hex  timestamps absolute") == AscStatus::kSkip);
  REQUIRE_FALSE(p.decimal());
  REQUIRE_FALSE(p.relative_times());
  REQUIRE(parse_ok(p, "0.250000 1 100 Rx d 0").time_ns == 250'000'000);
}

TEST_CASE("lines without a frame are skipped", "[asc]") {
  AscParser p;
  for (const char* line :
       {"", "   ", "// version 9.0.0", "internal events logged", "no internal events logged",
        "End TriggerBlock", "   0.000000 Start of measurement",
        "1.0 CAN 1 Status:chip status error active", "1.5 1 Statistic: D 0 R 0",
        "2.0 J1939TP FEEBp 6 0 0 - Rx d 23", "2.5 Li 1 Rx 12"})
    REQUIRE(status(p, line) == AscStatus::kSkip);
}

TEST_CASE("each malformed ASC line names what was expected and where", "[asc]") {
  struct Case {
    const char* line;
    const char* reason_part;
    int column;
  };
  const Case cases[] = {
      {"1.2a 1 123 Rx d 0", "timestamp", 1},
      {"1.1234567890 1 123 Rx d 0", "fraction digits", 1},
      {"1. 1 123 Rx d 0", "fraction digits", 1},
      {"   1.0", "after the timestamp", 7},
      {"1.0 1", "after the channel", 6},
      {"1.0 1 123 Xx d 0", "direction", 11},
      {"1.0 1 123 Rx q 0", "'d' (data) or 'r'", 14},
      {"1.0 1 123 Rx d G", "DLC", 16},
      {"1.0 1 123 Rx d 10", "DLC", 16},
      {"1.0 1 123 Rx d 4 01 02 03", "fewer data bytes", 26},
      {"1.0 1 123 Rx d 2 01 1FF", "data byte", 21},
      {"1.0 1 123 Rx d 2 01 0G", "data byte", 21},
      {"1.0 1 800 Rx d 0", "standard identifier above 0x7FF", 7},
      {"1.0 1 20000000x Rx d 0", "extended identifier above 0x1FFFFFFF", 7},
      {"1.0 0 123 Rx d 0", "channel number from 1", 7},
      {"1.0 1 123 Rx r Z", "after 'r'", 16},
      {"1.0 CANFD 0 Rx 123 0 0 0 0", "channel number", 11},
      {"1.0 CANFD 1 Qx 123 0 0 0 0", "direction", 13},
      {"1.0 CANFD 1 Rx 123 Name 2 0 0 0", "BRS", 25},
      {"99999999999.0 1 123 Rx d 0", "at most 9223372035 s", 1},
      {"1.0 CANFD 1 Rx 123 1 2 0 0", "ESI", 22},
      {"1.0 CANFD 1 Rx 123 1 0 G 0", "DLC", 24},
      {"1.0 CANFD 1 Rx 123 1 0 9 65", "data length", 26},
      {"1.0 CANFD 1 Rx 123 1 0 9 11 00 01 02 03 04 05 06 07 08 09 0A 0 0 3000", "length of the DLC",
       0},
      {"1.0 CANFD 1 Rx 123 1 0 2 2 00 01 0 0 zz", "flags", 0},
      {"1.0 CANFD 1 Rx 123 1 0 2 3 00 01", "fewer data bytes", 0},
      {"base oct", "'hex' or 'dec'", 6},
      {"base hex timestamp absolute", "'timestamps'", 10},
      {"base hex timestamps sideways", "'absolute' or 'relative'", 21},
      {"date Thu Foo 24 03:56:01.000 pm 2026", "month", 10},
      {"date Thu Dec 32 03:56:01.000 pm 2026", "day of the month", 14},
      {"date Thu Dec 24 3:56:01 2026", "time of day", 17},
      {"date Thu Dec 24 03:56:01,000 2026", "fraction of a second", 17},
      {"date Thu Dec 24 03:56:01.1x3 2026", "fraction of a second", 17},
      {"date Thu Dec 24 13:56:01 pm 2026", "1-12 with am/pm", 26},
      {"date Thu Dec 24 13:56:01 26", "four-digit year", 26},
      {"date Thu Dec 24 13:56:01 2026 extra", "after the date", 31},
      {"date", "expected a date", 5},
      {"Begin Triggerblock Thu Dec 24 25:00:00 2026", "time of day", 31},
  };
  for (const Case& c : cases) {
    const AscLineResult res = parse_bad(c.line);
    INFO(c.line << " -> " << res.reason << " at column " << res.column);
    REQUIRE(std::string(res.reason).find(c.reason_part) != std::string::npos);
    if (c.column > 0) REQUIRE(res.column == c.column);
  }
}

TEST_CASE("relative times that add up beyond 64 bits are an error", "[asc]") {
  AscParser p;
  REQUIRE(status(p, "base hex timestamps relative") == AscStatus::kSkip);
  REQUIRE(status(p, "9000000000.0 Start of measurement") == AscStatus::kSkip);
  const AscLineResult res = parse_bad(p, "9000000000.0 1 123 Rx d 0");
  REQUIRE(std::string(res.reason).find("292 years") != std::string::npos);
}

TEST_CASE("the format is told from the content", "[asc][log-format]") {
  REQUIRE(detect_log_format("LOGG\x90\0\0\0") == LogFormat::kBlf);
  REQUIRE(
      detect_log_format("date Thu Dec 24 03:56:01.000 pm 2026\nbase hex  timestamps absolute\n") ==
      LogFormat::kAsc);
  REQUIRE(detect_log_format("\xEF\xBB\xBF// a comment\r\n\r\n  BASE hex timestamps relative\r\n") ==
          LogFormat::kAsc);
  REQUIRE(detect_log_format("(1700000000.000000) can0 123#11\n") == LogFormat::kCandump);
  REQUIRE(detect_log_format("// date is not a header when commented\n(1.0) can0 1#\n") ==
          LogFormat::kCandump);
  REQUIRE(detect_log_format("dated 2026\n") == LogFormat::kCandump);
  REQUIRE(detect_log_format("") == LogFormat::kCandump);
  REQUIRE(std::string(log_format_name(LogFormat::kBlf)) == "BLF");
}
