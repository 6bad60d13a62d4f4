// The live daemon's log lines (docs/live.md "Logs"): printf-style, formatted into a stack
// buffer (no heap), then written through the logger (tcestd/daemon/log.hpp); while the run
// holds a LoopQueue (log/log_queue.hpp) they go through it, so the loop never waits on a
// sink. In the loop, LoopLog rate-limits them per kind of fault and never waits for room.
#pragma once

#include <array>
#include <cstdarg>
#include <cstdint>

#include "clock.hpp"
#include "tcestd/daemon/log.hpp"

namespace tcestd::daemon::live {

using Level = log::Level;
constexpr Level kErr = Level::kError, kWarn = Level::kWarning, kInfo = Level::kInfo;

/// One line, `tcestd: message` on standard error; cut at 502 characters.
void vlog_line(Level level, const char* fmt, va_list ap);
__attribute__((format(printf, 2, 3))) void log_line(Level level, const char* fmt, ...);

enum class LogKind : std::uint8_t { kLink, kBus, kTx, kRx, kTimer, kState, kCount };

// Per-kind budget of lines: a flooding fault (a bus-off storm, a full transmit queue at
// 100 Hz) costs at most kBurst lines per window, and the next window says how many it hid.
// Each line carries the ticks so far (TCESTD_TICKS=) and the interface it is about, if any
// (INTERFACE=).
class LoopLog {
 public:
  /// `ticks`: the engine's tick counter, read at each line (nullptr: none).
  explicit LoopLog(const std::uint64_t* ticks = nullptr) : ticks_(ticks) {}

  /// `interface`: the CAN interface the line is about; nullptr: the daemon's.
  __attribute__((format(printf, 6, 7))) void log(LogKind k, std::int64_t now, Level level,
                                                 const char* interface, const char* fmt, ...);

 private:
  void write(Level level, const char* interface, const char* fmt, va_list ap);
  __attribute__((format(printf, 3, 4))) void note(Level level, const char* fmt, ...);

  static constexpr std::int64_t kWindow = 10 * kSec;
  static constexpr int kBurst = 5;
  struct Bucket {
    std::int64_t window_start = -kWindow;
    int count = 0;
    std::uint32_t suppressed = 0;
  };
  std::array<Bucket, static_cast<std::size_t>(LogKind::kCount)> buckets_{};
  const std::uint64_t* ticks_;
};

}  // namespace tcestd::daemon::live
