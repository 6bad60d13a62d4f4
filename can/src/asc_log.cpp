#include "tcestd/can/asc_log.hpp"

#include <limits>

namespace tcestd::can {
namespace {

constexpr bool is_space(char c) {
  return c == ' ' || c == '\t';
}

char lower(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (lower(a[k]) != lower(b[k])) return false;
  return true;
}

// Whitespace-separated words of a line, with their 1-based columns for error messages.
class Words {
 public:
  explicit Words(std::string_view line) : s_(line) {}
  /// The next word, empty at the end of the line.
  std::string_view next() {
    while (i_ < s_.size() && is_space(s_[i_])) ++i_;
    start_ = i_;
    while (i_ < s_.size() && !is_space(s_[i_])) ++i_;
    return s_.substr(start_, i_ - start_);
  }
  std::string_view peek() {
    const std::size_t i = i_, start = start_;
    const std::string_view w = next();
    i_ = i;
    start_ = start;
    return w;
  }
  /// Column of the word last returned by next() (of the end of the line after the last one).
  int column() const { return static_cast<int>(start_) + 1; }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
  std::size_t start_ = 0;
};

AscLineResult fail(const Words& w, const char* reason) {
  return AscLineResult{AscStatus::kError, reason, w.column()};
}

int digit_value(char c, int base) {
  int v = 99;
  if (c >= '0' && c <= '9')
    v = c - '0';
  else if (c >= 'a' && c <= 'f')
    v = c - 'a' + 10;
  else if (c >= 'A' && c <= 'F')
    v = c - 'A' + 10;
  return v < base ? v : -1;
}

// An unsigned number in `base`, at most `max`; false for an empty word, another character or
// a value above max.
bool parse_uint(std::string_view w, int base, std::uint64_t max, std::uint64_t& out) {
  if (w.empty() || w.size() > 20) return false;
  std::uint64_t v = 0;
  for (char c : w) {
    const int d = digit_value(c, base);
    if (d < 0) return false;
    v = v * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(d);
    if (v > max) return false;
  }
  out = v;
  return true;
}

// SECONDS.FRACTION with 1 to 9 fraction digits into nanoseconds.
const char* parse_seconds(std::string_view w, std::int64_t& ns) {
  const std::size_t dot = w.find('.');
  if (dot == std::string_view::npos) return "expected a timestamp SECONDS.FRACTION";
  // Seconds that keep nanoseconds within 64 bits (292 years).
  std::uint64_t sec = 0;
  if (dot == 0 || !parse_uint(w.substr(0, dot), 10, 9'223'372'035, sec))
    return "expected a timestamp SECONDS.FRACTION (at most 9223372035 s)";
  const std::string_view frac = w.substr(dot + 1);
  if (frac.empty() || frac.size() > 9) return "expected 1 to 9 fraction digits in the timestamp";
  std::uint64_t f = 0;
  if (!parse_uint(frac, 10, 999'999'999, f)) return "expected a timestamp SECONDS.FRACTION";
  for (std::size_t d = frac.size(); d < 9; ++d) f *= 10;
  ns = static_cast<std::int64_t>(sec) * 1'000'000'000 + static_cast<std::int64_t>(f);
  return nullptr;
}

// Month names as CANoe writes them, in English and in German.
int month_number(std::string_view w) {
  static constexpr std::string_view kNames[] = {"jan", "feb", "mar", "apr", "may", "jun",
                                                "jul", "aug", "sep", "oct", "nov", "dec"};
  static constexpr std::string_view kGerman[] = {"jan", "feb", "mär", "apr", "mai", "jun",
                                                 "jul", "aug", "sep", "okt", "nov", "dez"};
  for (int m = 0; m < 12; ++m)
    if (iequals(w, kNames[m]) || iequals(w, kGerman[m])) return m + 1;
  return 0;
}

// `WEEKDAY MONTH DAY HH:MM:SS[.fff] [am|pm] YEAR`, the words after `date` or after
// `Begin Triggerblock`.
const char* parse_date(Words& w, CivilTime& t) {
  if (w.next().empty()) return "expected a date: weekday, month, day, time, year";
  t.month = month_number(w.next());
  if (t.month == 0) return "expected a month name (Jan..Dec)";
  std::uint64_t v = 0;
  if (!parse_uint(w.next(), 10, 31, v) || v == 0) return "expected a day of the month 1-31";
  t.day = static_cast<int>(v);
  const std::string_view clock = w.next();
  // HH:MM:SS then an optional fraction.
  if (clock.size() < 8 || clock[2] != ':' || clock[5] != ':')
    return "expected a time of day HH:MM:SS";
  std::uint64_t h = 0, m = 0, s = 0;
  if (!parse_uint(clock.substr(0, 2), 10, 23, h) || !parse_uint(clock.substr(3, 2), 10, 59, m) ||
      !parse_uint(clock.substr(6, 2), 10, 60, s))
    return "expected a time of day HH:MM:SS";
  t.nanosecond = 0;
  if (clock.size() > 8) {
    const std::string_view frac = clock.substr(9);
    std::uint64_t f = 0;
    // A dot with no digits is a whole second: python-can 4.1's ASCWriter cuts its `date`
    // line's microseconds to three digits with str.replace, which also removes the three it
    // keeps when they repeat the three it cuts (12:00:01.143143 becomes 12:00:01.).
    if (clock[8] != '.' || frac.size() > 9 ||
        (!frac.empty() && !parse_uint(frac, 10, 999'999'999, f)))
      return "expected the fraction of a second after '.' in the time of day";
    for (std::size_t d = frac.size(); d < 9; ++d) f *= 10;
    t.nanosecond = static_cast<std::int32_t>(f);
  }
  std::string_view word = w.next();
  if (iequals(word, "am") || iequals(word, "pm")) {
    if (h < 1 || h > 12) return "expected an hour 1-12 with am/pm";
    h %= 12;
    if (iequals(word, "pm")) h += 12;
    word = w.next();
  }
  t.hour = static_cast<int>(h);
  t.minute = static_cast<int>(m);
  t.second = static_cast<int>(s);
  if (!parse_uint(word, 10, 9999, v) || word.size() != 4) return "expected a four-digit year";
  t.year = static_cast<int>(v);
  if (!w.next().empty()) return "unexpected text after the date";
  return nullptr;
}

bool is_direction(std::string_view w) {
  return iequals(w, "Rx") || iequals(w, "Tx") || iequals(w, "TxRq");
}

// An identifier in `base`, extended when it ends in 'x'.
const char* parse_id(std::string_view w, int base, Frame& f) {
  f.extended = !w.empty() && (w.back() == 'x' || w.back() == 'X');
  if (f.extended) w.remove_suffix(1);
  std::uint64_t id = 0;
  if (!parse_uint(w, base, 0xFFFFFFFFu, id)) return "expected a CAN identifier";
  if (f.extended && id > kEffMask) return "extended identifier above 0x1FFFFFFF";
  if (!f.extended && id > kSffMask)
    return "standard identifier above 0x7FF (an extended one ends in 'x')";
  f.id = static_cast<std::uint32_t>(id);
  return nullptr;
}

const char* parse_data(Words& w, int base, std::uint8_t n, Frame& f) {
  for (std::uint8_t k = 0; k < n; ++k) {
    std::uint64_t b = 0;
    const std::string_view word = w.next();
    if (word.empty()) return "fewer data bytes than the DLC gives";
    if (!parse_uint(word, base, 0xFF, b) || word.size() > (base == 16 ? 2u : 3u))
      return "expected a data byte";
    f.data[k] = static_cast<std::uint8_t>(b);
  }
  f.len = n;
  return nullptr;
}

// After `CHANNEL`: `ID DIR d DLC DATA... [trailer]`, `ID DIR r [DLC]` or `ErrorFrame ...`.
AscLineResult parse_classic(Words& w, int base, std::string_view first, AscRecord& rec) {
  Frame& f = rec.frame;
  if (iequals(first, "ErrorFrame")) {
    f.kind = FrameKind::kError;
    f.extended = true;
    return AscLineResult{AscStatus::kFrame, nullptr, 0};
  }
  if (const char* why = parse_id(first, base, f)) return fail(w, why);
  w.next();
  const std::string_view type = w.next();
  std::uint64_t dlc = 0;
  if (iequals(type, "r")) {
    f.kind = FrameKind::kRemote;
    const std::string_view d = w.next();
    if (d.empty()) return AscLineResult{AscStatus::kFrame, nullptr, 0};
    if (!parse_uint(d, base, 15, dlc)) return fail(w, "expected a DLC 0-F after 'r'");
  } else if (iequals(type, "d")) {
    if (!parse_uint(w.next(), base, 15, dlc)) return fail(w, "expected a DLC 0-F after 'd'");
  } else {
    return fail(w, "expected 'd' (data) or 'r' (remote) after the direction");
  }
  const auto n = static_cast<std::uint8_t>(dlc > kClassicMaxLen ? kClassicMaxLen : dlc);
  if (dlc > kClassicMaxLen) f.raw_dlc = static_cast<std::uint8_t>(dlc);
  if (f.kind == FrameKind::kRemote) {
    f.len = n;
    return AscLineResult{AscStatus::kFrame, nullptr, 0};
  }
  if (const char* why = parse_data(w, base, n, f)) return fail(w, why);
  return AscLineResult{AscStatus::kFrame, nullptr, 0};
}

// After `CANFD`: `CHANNEL DIR ID [NAME] BRS ESI DLC LENGTH DATA... DURATION BITS FLAGS ...` or
// `CHANNEL DIR ErrorFrame ...`.
AscLineResult parse_fd(Words& w, int base, AscRecord& rec) {
  Frame& f = rec.frame;
  std::uint64_t ch = 0;
  if (!parse_uint(w.next(), 10, 0xFFFF, ch) || ch == 0)
    return fail(w, "expected a channel number 1-65535 after 'CANFD'");
  rec.channel = static_cast<std::uint16_t>(ch);
  if (!is_direction(w.next())) return fail(w, "expected the direction Rx or Tx");
  const std::string_view id = w.next();
  if (iequals(id, "ErrorFrame")) {
    f.kind = FrameKind::kError;
    f.extended = true;
    return AscLineResult{AscStatus::kFrame, nullptr, 0};
  }
  if (const char* why = parse_id(id, base, f)) return fail(w, why);
  std::string_view brs = w.next();
  if (brs != "0" && brs != "1") brs = w.next();  // a symbolic name came first
  if (brs != "0" && brs != "1") return fail(w, "expected the BRS bit 0 or 1");
  const std::string_view esi = w.next();
  if (esi != "0" && esi != "1") return fail(w, "expected the ESI bit 0 or 1");
  std::uint64_t dlc = 0, length = 0;
  if (!parse_uint(w.next(), 16, 15, dlc)) return fail(w, "expected a DLC 0-F");
  if (!parse_uint(w.next(), 10, kFdMaxLen, length))
    return fail(w, "expected a data length 0-64 (decimal)");
  if (const char* why = parse_data(w, base, static_cast<std::uint8_t>(length), f))
    return fail(w, why);
  // Flags after the duration and the bit count: EDL (0x1000) clear is a classic frame logged
  // as CAN FD, 0x10 its remote request.
  w.next();
  w.next();
  const std::string_view flags_word = w.next();
  std::uint64_t flags = 0x1000;
  if (!flags_word.empty() && !parse_uint(flags_word, 16, 0xFFFFFFFFu, flags))
    return fail(w, "expected the flags in hex after the duration and the bit count");
  if (flags & 0x1000) {
    if (fd_dlc_to_len(static_cast<std::uint8_t>(dlc)) != length)
      return fail(w, "the data length is not the length of the DLC");
    f.fd = true;
    f.fd_flags = static_cast<std::uint8_t>((brs == "1" ? kFdBrs : 0) | (esi == "1" ? kFdEsi : 0));
  } else {
    if ((flags & 0x10) != 0) {
      f.kind = FrameKind::kRemote;
      f.len = static_cast<std::uint8_t>(dlc > kClassicMaxLen ? kClassicMaxLen : dlc);
    } else if (length != (dlc > kClassicMaxLen ? kClassicMaxLen : dlc)) {
      return fail(w, "the data length is not the length of the DLC");
    }
    if (dlc > kClassicMaxLen) f.raw_dlc = static_cast<std::uint8_t>(dlc);
  }
  return AscLineResult{AscStatus::kFrame, nullptr, 0};
}

}  // namespace

AscLineResult AscParser::parse_line(std::string_view line, AscRecord& rec) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  Words w(line);
  const std::string_view first = w.peek();
  if (first.empty() || first.substr(0, 2) == "//") return AscLineResult{};
  if (first[0] >= '0' && first[0] <= '9') return parse_event(line, rec);

  w.next();
  if (iequals(first, "date")) {
    if (const char* why = parse_date(w, rec.start)) return fail(w, why);
    last_event_ns_ = 0;
    return AscLineResult{AscStatus::kStart, nullptr, 0};
  }
  if (iequals(first, "base")) {
    const std::string_view b = w.next();
    if (iequals(b, "hex")) {
      base_ = 16;
    } else if (iequals(b, "dec")) {
      base_ = 10;
    } else {
      return fail(w, "expected 'hex' or 'dec' after 'base'");
    }
    const std::string_view ts = w.next();
    if (ts.empty()) return AscLineResult{};
    if (!iequals(ts, "timestamps")) return fail(w, "expected 'timestamps' after the base");
    const std::string_view mode = w.next();
    if (iequals(mode, "absolute")) {
      relative_ = false;
    } else if (iequals(mode, "relative")) {
      relative_ = true;
    } else {
      return fail(w, "expected 'absolute' or 'relative' after 'timestamps'");
    }
    return AscLineResult{};
  }
  if (iequals(first, "begin") && iequals(w.next(), "triggerblock")) {
    if (w.peek().empty()) return AscLineResult{};  // a block without a date of its own
    if (const char* why = parse_date(w, rec.start)) return fail(w, why);
    last_event_ns_ = 0;
    return AscLineResult{AscStatus::kStart, nullptr, 0};
  }
  return AscLineResult{};  // `internal events logged`, `End TriggerBlock`, anything else
}

AscLineResult AscParser::parse_event(std::string_view line, AscRecord& rec) {
  Words w(line);
  std::int64_t t = 0;
  if (const char* why = parse_seconds(w.next(), t)) return fail(w, why);
  if (relative_) {
    if (t > std::numeric_limits<std::int64_t>::max() - last_event_ns_)
      return fail(w, "relative timestamps add up beyond 292 years");
    t += last_event_ns_;
  }
  const std::string_view second = w.next();
  if (second.empty()) return fail(w, "expected a channel or an event after the timestamp");
  // Every event with a time moves the clock of relative times, frames or not.
  last_event_ns_ = t;
  rec.time_ns = t;
  rec.frame = Frame{};
  if (iequals(second, "CANFD")) return parse_fd(w, base_, rec);
  std::uint64_t ch = 0;
  if (!parse_uint(second, 10, 0xFFFF, ch)) return AscLineResult{};  // another kind of event
  const std::string_view third = w.next();
  if (third.empty()) return fail(w, "expected an identifier or an event after the channel");
  // `CHANNEL ID DIR ...` is a frame, `CHANNEL ErrorFrame` an error frame; `CHANNEL
  // Statistic: ...` and the like are other events.
  if (!iequals(third, "ErrorFrame") && !is_direction(w.peek())) {
    Frame probe;
    if (parse_id(third, base_, probe) != nullptr) return AscLineResult{};
    w.next();
    return fail(w, "expected the direction Rx or Tx after the identifier");
  }
  if (ch == 0) return fail(w, "expected a channel number from 1");
  rec.channel = static_cast<std::uint16_t>(ch);
  return parse_classic(w, base_, third, rec);
}

}  // namespace tcestd::can
