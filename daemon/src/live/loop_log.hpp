// The live daemon's log: one line to stderr per call, written with write(2) from a stack buffer
// (no heap, no stdio lock, no partial lines), and in the loop rate-limited per kind of fault.
#pragma once

#include <array>
#include <cstdarg>
#include <cstdint>

#include "clock.hpp"

namespace tcestd::daemon::live {

constexpr int kErr = 3, kWarn = 4, kInfo = 6;

/// One line to stderr: `<level>tcestd: message`, the syslog prefix only under journald.
void vlog_line(int level, const char* fmt, va_list ap);
__attribute__((format(printf, 2, 3))) void log_line(int level, const char* fmt, ...);

enum class LogKind : std::uint8_t { kLink, kBus, kTx, kRx, kTimer, kState, kCount };

// Per-kind budget of lines: a flooding fault (a bus-off storm, a full transmit queue at
// 100 Hz) costs at most kBurst lines per window, and the next window says how many it hid.
class LoopLog {
 public:
  __attribute__((format(printf, 5, 6))) void log(LogKind k, std::int64_t now, int level,
                                                 const char* fmt, ...);

 private:
  static constexpr std::int64_t kWindow = 10 * kSec;
  static constexpr int kBurst = 5;
  struct Bucket {
    std::int64_t window_start = -kWindow;
    int count = 0;
    std::uint32_t suppressed = 0;
  };
  std::array<Bucket, static_cast<std::size_t>(LogKind::kCount)> buckets_{};
};

}  // namespace tcestd::daemon::live
