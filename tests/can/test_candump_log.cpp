#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <string>

#include "tcestd/can/candump_log.hpp"

using namespace tcestd::can;

namespace {

LogRecord parse_ok(std::string_view line) {
  LogRecord r;
  const LineResult res = parse_log_line(line, r);
  INFO(line << " -> " << (res.reason ? res.reason : ""));
  REQUIRE(res.status == LineStatus::kFrame);
  return r;
}

LineResult parse_bad(std::string_view line) {
  LogRecord r;
  const LineResult res = parse_log_line(line, r);
  INFO(line);
  REQUIRE(res.status == LineStatus::kError);
  REQUIRE(res.reason != nullptr);
  REQUIRE(res.column >= 1);
  return res;
}

std::string format(const LogRecord& r) {
  char buf[kMaxLogLine];
  const std::size_t n = format_log_line(buf, r.time_ns, r.iface, r.frame);
  return std::string(buf, n);
}

}  // namespace

TEST_CASE("standard frame with data", "[candump]") {
  const LogRecord r = parse_ok("(1700000000.123456) can0 123#DEADBEEF\n");
  REQUIRE(r.time_ns == 1700000000123456000);
  REQUIRE(std::string(r.iface) == "can0");
  REQUIRE(r.frame.id == 0x123);
  REQUIRE_FALSE(r.frame.extended);
  REQUIRE(r.frame.kind == FrameKind::kData);
  REQUIRE(r.frame.len == 4);
  REQUIRE(r.frame.data[0] == 0xDE);
  REQUIRE(r.frame.data[3] == 0xEF);
}

TEST_CASE("extended, separators, lower case, CRLF and padded interface", "[candump]") {
  const LogRecord r = parse_ok("(0000000001.000001)   vcan10 1abcdef0#de.ad.be.ef\r\n");
  REQUIRE(r.time_ns == 1000001000);
  REQUIRE(std::string(r.iface) == "vcan10");
  REQUIRE(r.frame.extended);
  REQUIRE(r.frame.id == 0x1ABCDEF0);
  REQUIRE(r.frame.len == 4);
}

TEST_CASE("timestamps keep their digits as integers", "[candump]") {
  REQUIRE(parse_ok("(5.1) can0 123#").time_ns == 5100000000);
  REQUIRE(parse_ok("(1234.123456789) can0 123#").time_ns == 1234123456789);
  // Not zero-padded, as the RAV4 log writes it.
  REQUIRE(parse_ok("(88.250000) can1 0AA#00").time_ns == 88250000000);
  parse_bad("(1.1234567890) can0 123#");
  parse_bad("(1) can0 123#");
  parse_bad("(.5) can0 123#");
}

TEST_CASE("remote frames with and without length, raw DLC", "[candump]") {
  LogRecord r = parse_ok("(1.000000) can0 123#R");
  REQUIRE(r.frame.kind == FrameKind::kRemote);
  REQUIRE(r.frame.len == 0);
  r = parse_ok("(1.000000) can0 123#R7");
  REQUIRE(r.frame.len == 7);
  r = parse_ok("(1.000000) can0 123#R8_C");
  REQUIRE(r.frame.len == 8);
  REQUIRE(r.frame.raw_dlc == 0xC);
  parse_bad("(1.000000) can0 123#R9");
  parse_bad("(1.000000) can0 123#R7_C");
  r = parse_ok("(1.000000) can0 123#1122334455667788_E");
  REQUIRE(r.frame.len == 8);
  REQUIRE(r.frame.raw_dlc == 0xE);
  parse_bad("(1.000000) can0 123#11223344556677_E");
  parse_bad("(1.000000) can0 123#1122334455667788_3");
}

TEST_CASE("CAN FD frames with flags, old and new candump", "[candump]") {
  LogRecord r = parse_ok("(1.000000) can0 123##5AABB");
  REQUIRE(r.frame.fd);
  REQUIRE(r.frame.fd_flags == 5);
  REQUIRE(r.frame.len == 2);
  REQUIRE(r.frame.data[0] == 0xAA);
  r = parse_ok("(1.000000) can0 123##1");
  REQUIRE(r.frame.len == 0);
  std::string line = "(1.000000) can0 12345678##4";
  for (int i = 0; i < 64; ++i) line += "5A";
  r = parse_ok(line);
  REQUIRE(r.frame.len == 64);
  REQUIRE(r.frame.extended);
  parse_bad(line + "00");
  parse_bad("(1.000000) can0 123##");
}

TEST_CASE("error frames are recognised by CAN_ERR_FLAG", "[candump]") {
  const LogRecord r = parse_ok("(1.000000) can0 20000040#0000000000000000");
  REQUIRE(r.frame.kind == FrameKind::kError);
  REQUIRE((r.frame.id & err::kBusOff) != 0);
  REQUIRE(r.frame.len == 8);
}

TEST_CASE("direction marks of candump -x are accepted", "[candump]") {
  REQUIRE(parse_ok("(1.000000) can0 123#00 R").frame.len == 1);
  REQUIRE(parse_ok("(1.000000) can0 123#00 T  ").frame.len == 1);
  parse_bad("(1.000000) can0 123#00 X");
}

TEST_CASE("lines that do not start with '(' are skipped", "[candump]") {
  LogRecord r;
  REQUIRE(parse_log_line("DROPCOUNT: 3", r).status == LineStatus::kSkip);
  REQUIRE(parse_log_line("", r).status == LineStatus::kSkip);
  REQUIRE(parse_log_line("\n", r).status == LineStatus::kSkip);
  REQUIRE(parse_log_line(" (1.0) can0 123#", r).status == LineStatus::kSkip);
}

TEST_CASE("malformed frames say what was expected and where", "[candump]") {
  auto res = parse_bad("(1.000000) can0 12#00");
  REQUIRE(std::string(res.reason).find("3 (standard) or 8 (extended)") != std::string::npos);
  res = parse_bad("(1.000000) can0 800#00");
  REQUIRE(std::string(res.reason).find("0x7FF") != std::string::npos);
  res = parse_bad("(1.000000) can0 123#0");
  REQUIRE(std::string(res.reason).find("even number") != std::string::npos);
  res = parse_bad("(1.000000) can0 123#001122334455667788");
  REQUIRE(std::string(res.reason).find("more than 8") != std::string::npos);
  res = parse_bad("(1.000000) can0 12G#00");
  REQUIRE(res.column == 19);
  parse_bad("(1.000000) can0 123");
  parse_bad("(1.000000) can0");
  parse_bad("(1.000000)can0 123#");
  parse_bad("(1.000000 can0 123#");
  parse_bad("(1.000000) can0 40000000#00");  // bit 30 is not an identifier bit
  parse_bad("(1.000000) can0 12345#00");     // CAN XL
  parse_bad("(1.000000) averyveryverylongname 123#00");
}

TEST_CASE("format writes exactly what candump -l writes", "[candump]") {
  Frame f;
  f.id = 0x123;
  f.len = 4;
  f.data[0] = 0xDE;
  f.data[1] = 0xAD;
  f.data[2] = 0xBE;
  f.data[3] = 0xEF;
  char buf[kMaxLogLine];
  std::size_t n = format_log_line(buf, 1700000000123456000, "can0", f);
  REQUIRE(std::string(buf, n) == "(1700000000.123456) can0 123#DEADBEEF\n");
  n = format_log_line(buf, 1000, "vcan0", f);
  REQUIRE(std::string(buf, n) == "(0000000000.000001) vcan0 123#DEADBEEF\n");
  f.kind = FrameKind::kRemote;
  f.len = 0;
  n = format_log_line(buf, 0, "can0", f);
  REQUIRE(std::string(buf, n) == "(0000000000.000000) can0 123#R\n");
  f.kind = FrameKind::kError;
  f.id = err::kBusOff;
  f.len = 8;
  std::memset(f.data.data(), 0, 8);
  n = format_log_line(buf, 0, "can0", f);
  REQUIRE(std::string(buf, n) == "(0000000000.000000) can0 20000040#0000000000000000\n");
}

TEST_CASE("property: format then parse returns the same frame", "[candump][property]") {
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 20000; ++trial) {
    LogRecord in;
    in.time_ns = static_cast<std::int64_t>(rng() % 4'000'000'000'000'000'000ull) / 1000 * 1000;
    std::strcpy(in.iface, trial % 2 ? "can0" : "vcan12");
    Frame& f = in.frame;
    const auto kind = static_cast<unsigned>(rng() % 5);
    f.extended = rng() % 2;
    f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? kEffMask : kSffMask);
    if (kind == 0) {
      f.kind = FrameKind::kRemote;
      f.len = static_cast<std::uint8_t>(rng() % 9);
    } else if (kind == 1) {
      f.fd = true;
      f.fd_flags = static_cast<std::uint8_t>(rng() % 16);
      f.len = static_cast<std::uint8_t>(rng() % 65);
    } else if (kind == 2) {
      f.kind = FrameKind::kError;
      f.extended = true;
      f.id = static_cast<std::uint32_t>(rng()) & 0x3FF;
      f.len = 8;
    } else {
      f.len = static_cast<std::uint8_t>(rng() % 9);
      if (f.len == 8 && rng() % 3 == 0) f.raw_dlc = static_cast<std::uint8_t>(9 + rng() % 7);
    }
    if (f.kind != FrameKind::kRemote)
      for (int k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(rng());
    if (f.kind == FrameKind::kRemote && f.len == 8 && rng() % 2)
      f.raw_dlc = static_cast<std::uint8_t>(9 + rng() % 7);
    const std::string line = format(in);
    LogRecord out;
    const LineResult res = parse_log_line(line, out);
    INFO(line);
    REQUIRE(res.status == LineStatus::kFrame);
    REQUIRE(out.time_ns == in.time_ns);
    REQUIRE(std::string(out.iface) == in.iface);
    REQUIRE(out.frame.id == f.id);
    REQUIRE(out.frame.extended == f.extended);
    REQUIRE(out.frame.fd == f.fd);
    REQUIRE(out.frame.kind == f.kind);
    REQUIRE(out.frame.len == f.len);
    REQUIRE(out.frame.raw_dlc == f.raw_dlc);
    REQUIRE(out.frame.fd_flags == f.fd_flags);
    REQUIRE(std::memcmp(out.frame.data.data(), f.data.data(), f.len) == 0);
    REQUIRE(format(out) == line);
  }
}

TEST_CASE("inputs found by the fuzzer are errors, not overflows or truncated names", "[candump]") {
  LogRecord r;
  // 11 digits of seconds would overflow integer nanoseconds.
  LineResult res = parse_log_line("(17650000011.001306) can0 1A0#00", r);
  CHECK(res.status == LineStatus::kError);
  CHECK(std::string(res.reason) == "timestamp seconds out of range");
  // The largest accepted second still converts exactly.
  res = parse_log_line("(9223372035.000001) can0 1A0#00", r);
  REQUIRE(res.status == LineStatus::kFrame);
  CHECK(r.time_ns == 9223372035000001000);
  // A NUL or control character inside the interface name.
  const char with_nul[] = "(1.000000) c\0n0 123#00";
  res = parse_log_line(std::string_view(with_nul, sizeof with_nul - 1), r);
  CHECK(res.status == LineStatus::kError);
  CHECK(std::string(res.reason) == "unexpected character in interface name");
  CHECK(parse_log_line("(1.000000) can\x01 123#00", r).status == LineStatus::kError);
}
