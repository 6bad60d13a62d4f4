#include "loop_log.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace tcestd::daemon::live {
namespace {

bool journal_prefix() {
  return std::getenv("JOURNAL_STREAM") != nullptr;
}

constexpr const char* kLogKindNames[] = {"link",    "bus",     "transmit",
                                         "receive", "overrun", "learned-state"};

}  // namespace

// vsnprintf into a stack buffer and one write(2).
void vlog_line(int level, const char* fmt, va_list ap) {
  static const bool prefix = journal_prefix();
  char buf[512];
  int n = prefix ? std::snprintf(buf, sizeof buf, "<%d>tcestd: ", level)
                 : std::snprintf(buf, sizeof buf, "tcestd: ");
  const int m = std::vsnprintf(buf + n, sizeof buf - static_cast<std::size_t>(n) - 1, fmt, ap);
  n += m < 0 ? 0 : std::min<int>(m, static_cast<int>(sizeof buf) - n - 2);
  buf[n++] = '\n';
  const ssize_t w = ::write(STDERR_FILENO, buf, static_cast<std::size_t>(n));
  (void)w;  // nowhere left to report a failed log write
}

void log_line(int level, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vlog_line(level, fmt, ap);
  va_end(ap);
}

void LoopLog::log(LogKind k, std::int64_t now, int level, const char* fmt, ...) {
  Bucket& b = buckets_[static_cast<std::size_t>(k)];
  if (now - b.window_start >= kWindow) {
    if (b.suppressed > 0)
      log_line(kWarn, "(%u more %s lines suppressed)", b.suppressed,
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
  vlog_line(level, fmt, ap);
  va_end(ap);
}

}  // namespace tcestd::daemon::live
