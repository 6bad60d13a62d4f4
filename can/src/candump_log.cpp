#include "tcestd/can/candump_log.hpp"

#include <cstring>
#include <limits>

#include "tcestd/can/decimal_text.hpp"

namespace tcestd::can {
namespace {

// Hex digit value of each character, 0xFF for anything else: one load per digit.
struct NibbleTable {
  std::uint8_t value[256];
  constexpr NibbleTable() : value{} {
    for (int c = 0; c < 256; ++c)
      value[c] = c >= '0' && c <= '9'   ? static_cast<std::uint8_t>(c - '0')
                 : c >= 'A' && c <= 'F' ? static_cast<std::uint8_t>(c - 'A' + 10)
                 : c >= 'a' && c <= 'f' ? static_cast<std::uint8_t>(c - 'a' + 10)
                                        : 0xFF;
  }
};
constexpr NibbleTable kNibbles;

constexpr std::uint8_t nibble(char c) {
  return kNibbles.value[static_cast<unsigned char>(c)];
}

constexpr bool is_space(char c) {
  return c == ' ' || c == '\t';
}

struct Cursor {
  std::string_view s;
  std::size_t i = 0;
  bool done() const { return i >= s.size(); }
  char peek() const { return i < s.size() ? s[i] : '\0'; }
  int column() const { return static_cast<int>(i) + 1; }
};

LineResult fail(const Cursor& c, const char* reason) {
  return LineResult{LineStatus::kError, reason, c.column()};
}

// The decimal digits at the cursor into `value`; false (the cursor on the first digit too
// many) when there are more than `limit`. `count` is the number read.
bool read_digits(Cursor& c, std::size_t limit, std::int64_t& value, std::size_t& count) {
  const char* s = c.s.data();
  const std::size_t n = c.s.size();
  const std::size_t start = c.i;
  std::size_t i = start;
  std::int64_t v = 0;
  for (; i < n; ++i) {
    const unsigned d = static_cast<unsigned char>(s[i]) - unsigned{'0'};
    if (d > 9) break;
    if (i - start == limit) {
      c.i = i;
      return false;
    }
    v = v * 10 + d;
  }
  c.i = i;
  value = v;
  count = i - start;
  return true;
}

// Hex data bytes up to `max` with optional '.' separators, until the end of the token.
// Returns nullptr on success.
const char* parse_data(Cursor& c, std::size_t end, std::uint8_t max, Frame& f) {
  // The position in a local: stores into f.data (bytes) could alias the cursor otherwise,
  // which would reload it after every byte. Written back before every return.
  const char* s = c.s.data();
  std::size_t i = c.i;
  std::uint8_t n = 0;
  const char* why = nullptr;
  while (i < end) {
    if (s[i] == '.') {
      ++i;
      continue;
    }
    if (s[i] == '_') break;  // raw DLC suffix, handled by the caller
    const std::uint8_t hi = nibble(s[i]);
    if (hi > 0xF) {
      why = "expected a hex data digit";
      break;
    }
    if (i + 1 >= end) {
      why = "expected an even number of hex data digits";
      break;
    }
    const std::uint8_t lo = nibble(s[i + 1]);
    if (lo > 0xF) {
      why = "expected a hex data digit";
      break;
    }
    if (n >= max) {
      why = max == kClassicMaxLen ? "more than 8 data bytes in a classic frame"
                                  : "more than 64 data bytes in a CAN FD frame";
      break;
    }
    f.data[n++] = static_cast<std::uint8_t>(hi << 4 | lo);
    i += 2;
  }
  c.i = i;
  if (why) return why;
  f.len = n;
  return nullptr;
}

// `_X` after 8 data bytes (or after `R8`): the raw DLC 9..F of a classic frame.
const char* parse_raw_dlc(Cursor& c, std::size_t end, Frame& f) {
  if (c.i >= end) return nullptr;
  if (c.s[c.i] != '_') return "unexpected character in frame";
  if (f.len != kClassicMaxLen) return "raw DLC '_X' is allowed only with 8 data bytes";
  if (c.i + 2 != end) return "expected one hex digit 9-F after '_'";
  const std::uint8_t dlc = nibble(c.s[c.i + 1]);
  if (dlc < 9 || dlc > 15) return "expected one hex digit 9-F after '_'";
  f.raw_dlc = dlc;
  c.i = end;
  return nullptr;
}

}  // namespace

LineResult parse_log_line(std::string_view line, LogRecord& rec) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  if (line.empty() || line[0] != '(') return LineResult{};  // skipped, as canplayer does
  Cursor c{line, 1};

  // (SECONDS.FRACTION): both decimal; the fraction keeps its digit count so it is exact.
  std::int64_t sec = 0;
  std::size_t sec_digits = 0;
  if (!read_digits(c, 11, sec, sec_digits)) return fail(c, "timestamp seconds too long");
  if (sec_digits == 0) return fail(c, "expected timestamp seconds after '('");
  // Integer nanoseconds in 64 bits reach year 2262; 11 digits could overflow (found by
  // tests/fuzz/fuzz_log_line).
  if (sec > std::numeric_limits<std::int64_t>::max() / 1'000'000'000 - 1)
    return fail(c, "timestamp seconds out of range");
  if (c.peek() != '.') return fail(c, "expected '.' in timestamp");
  ++c.i;
  std::int64_t frac = 0;
  std::size_t frac_digits = 0;
  if (!read_digits(c, 9, frac, frac_digits))
    return fail(c, "more than 9 fraction digits in timestamp");
  const auto digits = static_cast<int>(frac_digits);
  if (digits == 0) return fail(c, "expected timestamp fraction digits after '.'");
  if (c.peek() != ')') return fail(c, "expected ')' after timestamp");
  ++c.i;
  for (int d = digits; d < 9; ++d) frac *= 10;
  rec.time_ns = sec * 1'000'000'000 + frac;
  rec.frac_digits = static_cast<std::uint8_t>(digits);

  // Interface name, padded by any number of spaces (candump aligns several interfaces).
  if (!is_space(c.peek())) return fail(c, "expected a space after the timestamp");
  while (is_space(c.peek())) ++c.i;
  const std::size_t if_start = c.i;
  while (!c.done() && !is_space(c.peek())) {
    // Printable only: a NUL would cut the stored name short, a control character cannot
    // name a Linux interface (found by tests/fuzz/fuzz_log_line).
    const auto ch = static_cast<unsigned char>(c.peek());
    if (ch <= 0x20 || ch >= 0x7F) return fail(c, "unexpected character in interface name");
    ++c.i;
  }
  const std::size_t if_len = c.i - if_start;
  if (if_len == 0) return fail(c, "expected an interface name");
  if (if_len >= sizeof(rec.iface)) return fail(c, "interface name longer than 15 characters");
  std::memcpy(rec.iface, line.data() + if_start, if_len);
  rec.iface[if_len] = '\0';
  while (is_space(c.peek())) ++c.i;
  if (c.done()) return fail(c, "expected a frame after the interface name");

  // The frame token runs to the next space.
  const std::size_t tok = c.i;
  // Up to the first space or tab (memchr: the token is most of the line).
  std::size_t end = line.size();
  if (const void* sp = std::memchr(line.data() + tok, ' ', end - tok))
    end = static_cast<std::size_t>(static_cast<const char*>(sp) - line.data());
  if (const void* tab = std::memchr(line.data() + tok, '\t', end - tok))
    end = static_cast<std::size_t>(static_cast<const char*>(tab) - line.data());
  std::size_t hash = tok;
  while (hash < end && line[hash] != '#') ++hash;
  if (hash == end) return fail(c, "expected '#' after the CAN identifier");

  Frame& f = rec.frame;
  f = Frame{};
  const std::size_t id_digits = hash - tok;
  std::uint32_t id = 0;
  for (std::size_t k = tok; k < hash; ++k) {
    const std::uint8_t v = nibble(line[k]);
    if (v > 0xF) {
      c.i = k;
      return fail(c, "expected a hex digit in the CAN identifier");
    }
    id = id << 4 | v;
  }
  if (id_digits == 3) {
    if (id > kSffMask) return fail(c, "standard identifier above 0x7FF");
    f.id = id;
  } else if (id_digits == 8) {
    if (id & kErrFlag) {
      f.kind = FrameKind::kError;
      f.id = id & kEffMask;
      f.extended = true;
    } else if (id > kEffMask) {
      return fail(c, "extended identifier above 0x1FFFFFFF");
    } else {
      f.id = id;
      f.extended = true;
    }
  } else if (id_digits == 5) {
    return fail(c, "CAN XL frames are not supported");
  } else {
    return fail(c, "expected 3 (standard) or 8 (extended) hex digits before '#'");
  }
  c.i = hash + 1;

  const char* why = nullptr;
  if (c.i < end && (line[c.i] == 'R' || line[c.i] == 'r')) {
    if (f.kind == FrameKind::kError) return fail(c, "an error frame cannot be a remote frame");
    f.kind = FrameKind::kRemote;
    ++c.i;
    if (c.i < end) {
      const std::uint8_t n = nibble(line[c.i]);
      if (n > kClassicMaxLen) return fail(c, "expected a remote frame length 0-8 after 'R'");
      f.len = n;
      ++c.i;
      why = parse_raw_dlc(c, end, f);
    }
  } else if (c.i < end && line[c.i] == '#') {
    if (f.kind == FrameKind::kError) return fail(c, "an error frame cannot be a CAN FD frame");
    ++c.i;
    const std::uint8_t flags = c.i < end ? nibble(line[c.i]) : 0xFF;
    if (flags > 0xF) return fail(c, "expected a flags digit after '##'");
    f.fd = true;
    f.fd_flags = flags;
    ++c.i;
    why = parse_data(c, end, kFdMaxLen, f);
    if (!why && c.i < end) why = "unexpected character in CAN FD frame";
  } else {
    why = parse_data(c, end, kClassicMaxLen, f);
    if (!why) why = parse_raw_dlc(c, end, f);
  }
  if (why) return fail(c, why);

  // After the frame: optional direction mark of `candump -x` and trailing blanks.
  c.i = end;
  while (is_space(c.peek())) ++c.i;
  if (!c.done() && (c.peek() == 'R' || c.peek() == 'T')) {
    ++c.i;
    while (is_space(c.peek())) ++c.i;
  }
  if (!c.done()) return fail(c, "unexpected text after the frame");
  return LineResult{LineStatus::kFrame, nullptr, 0};
}

namespace {

constexpr char kHex[] = "0123456789ABCDEF";

// Upper-case hex text of each byte value: one copy per data byte instead of two lookups.
struct HexPairs {
  char text[256][2];
  constexpr HexPairs() : text{} {
    for (int b = 0; b < 256; ++b) {
      text[b][0] = kHex[b >> 4];
      text[b][1] = kHex[b & 0xF];
    }
  }
  const char* operator[](std::uint8_t b) const { return text[b]; }
};
constexpr HexPairs kHexPairs;

char* put_hex(char* p, std::uint32_t v, int digits) {
  for (int k = digits - 1; k >= 0; --k) *p++ = kHex[(v >> (4 * k)) & 0xF];
  return p;
}

}  // namespace

std::size_t format_log_line(char* buf, std::int64_t time_ns, std::string_view iface,
                            const Frame& f) {
  const std::size_t n = format_log_prefix(buf, time_ns, iface);
  return n + format_log_frame(buf + n, f);
}

std::size_t format_log_prefix(char* buf, std::int64_t time_ns, std::string_view iface) {
  char* p = buf;
  if (time_ns < 0) time_ns = 0;
  *p++ = '(';
  p = put_uint(p, static_cast<std::uint64_t>(time_ns / 1'000'000'000), 10);
  *p++ = '.';
  p = put_uint(p, static_cast<std::uint64_t>((time_ns % 1'000'000'000) / 1000), 6);
  *p++ = ')';
  *p++ = ' ';
  const std::size_t n = iface.size() < 15 ? iface.size() : 15;
  std::memcpy(p, iface.data(), n);
  p += n;
  *p++ = ' ';
  return static_cast<std::size_t>(p - buf);
}

std::size_t format_log_frame(char* buf, const Frame& f) {
  char* p = buf;
  if (f.kind == FrameKind::kError) {
    p = put_hex(p, (f.id & kEffMask) | kErrFlag, 8);
  } else if (f.extended) {
    p = put_hex(p, f.id & kEffMask, 8);
  } else {
    p = put_hex(p, f.id & kSffMask, 3);
  }
  *p++ = '#';
  if (f.kind == FrameKind::kRemote && !f.fd) {
    *p++ = 'R';
    if (f.len > 0 && f.len <= kClassicMaxLen) {
      *p++ = kHex[f.len];
      if (f.len == kClassicMaxLen && f.raw_dlc > 8 && f.raw_dlc <= 15) {
        *p++ = '_';
        *p++ = kHex[f.raw_dlc];
      }
    }
  } else {
    const std::uint8_t max = f.fd ? kFdMaxLen : kClassicMaxLen;
    const std::uint8_t len = f.len > max ? max : f.len;
    if (f.fd) {
      *p++ = '#';
      *p++ = kHex[f.fd_flags & 0xF];
    }
    for (std::uint8_t k = 0; k < len; ++k, p += 2) std::memcpy(p, kHexPairs[f.data[k]], 2);
    if (!f.fd && len == kClassicMaxLen && f.raw_dlc > 8 && f.raw_dlc <= 15) {
      *p++ = '_';
      *p++ = kHex[f.raw_dlc];
    }
  }
  *p++ = '\n';
  return static_cast<std::size_t>(p - buf);
}

}  // namespace tcestd::can
