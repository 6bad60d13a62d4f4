#include "loop_log.hpp"

#include <algorithm>
#include <cstdio>
#include <string_view>

#include "log/logger.hpp"

namespace tcestd::daemon::live {
namespace {

constexpr const char* kLogKindNames[] = {"link",    "bus",     "transmit",
                                         "receive", "overrun", "learned-state"};

// vsnprintf into `buf` (512 bytes): the line, cut at 502 characters.
std::string_view format(char (&buf)[512], const char* fmt, va_list ap) {
  const int m = std::vsnprintf(buf, sizeof buf - 9, fmt, ap);
  return {buf, m < 0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(m), sizeof buf - 10)};
}

}  // namespace

void vlog_line(Level level, const char* fmt, va_list ap) {
  if (!log::enabled(level)) return;
  char buf[512];
  log::write(level, format(buf, fmt, ap));
}

void log_line(Level level, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vlog_line(level, fmt, ap);
  va_end(ap);
}

void LoopLog::write(Level level, const char* interface, const char* fmt, va_list ap) {
  char buf[512];
  const std::string_view text = format(buf, fmt, ap);
  log::Fields f;
  f.interface = interface;
  f.has_ticks = ticks_ != nullptr;
  f.ticks = ticks_ ? *ticks_ : 0;
  log::detail::write_nowait(level, text, &f);
}

void LoopLog::note(Level level, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  write(level, nullptr, fmt, ap);
  va_end(ap);
}

// A line of a kind beyond its budget is counted, not formatted.
void LoopLog::log(LogKind k, std::int64_t now, Level level, const char* interface, const char* fmt,
                  ...) {
  if (!log::enabled(level)) return;
  Bucket& b = buckets_[static_cast<std::size_t>(k)];
  if (now - b.window_start >= kWindow) {
    if (b.suppressed > 0)
      note(kWarn, "(%u more %s lines suppressed)", b.suppressed,
           kLogKindNames[static_cast<std::size_t>(k)]);
    b = Bucket{now, 0, 0};
  }
  if (b.count >= kBurst) {
    ++b.suppressed;
    return;
  }
  ++b.count;
  va_list ap;
  va_start(ap, fmt);
  write(level, interface, fmt, ap);
  va_end(ap);
}

}  // namespace tcestd::daemon::live
