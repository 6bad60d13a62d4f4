// The log of every tcestd command (docs/live.md "Logs"): one spdlog logger, created once at
// program start (init), writing to standard error, or to the journal with structured fields
// when standard error is the journal's stream (a systemd service). Lines below the level
// (--log-level, else the configuration's `logging.level`, else info) are not written.
//
// Standard error shows a line as `tcestd: message`, or as the message alone when it names
// its own place (`file:line:col: message`, written with located()). Results a command prints
// on standard output, the usage text and the replay's progress are not log lines.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tcestd/config/config.hpp"

namespace tcestd::daemon::log {

using Level = config::LogLevel;

/// The structured fields of one line, besides the message and its priority (the journal's
/// INTERFACE= and TCESTD_TICKS=; standard error shows none of them).
struct Fields {
  const char* interface = nullptr;  ///< the CAN interface it is about; nullptr: the daemon's
  bool has_ticks = false;           ///< TCESTD_TICKS= is given
  std::uint64_t ticks = 0;          ///< ticks so far
};

/// Creates the logger and chooses its sink (standard error or the journal). Called once at
/// program start; a line written ahead of it creates the logger with the same choice.
void init();

/// Where a level comes from: the command line's wins over the configuration's.
enum class LevelSource : std::uint8_t { kCommandLine, kConfiguration };
/// Sets the level, unless `source` is the configuration and the command line has set one.
void set_level(Level level, LevelSource source);
/// The configuration's level (`logging.level`, info when absent), unless the command line
/// has set one.
void set_level_from(const config::LoggingConfig& logging);
Level level();
bool enabled(Level level);

/// What `tcestd run` runs on, for the journal: TCESTD_CONFIG_FILE= the configuration file and
/// INTERFACE= each interface, on every line that names no interface of its own.
void set_context(const std::string& config_file, const std::vector<std::string>& interfaces);

/// One line, `tcestd: text` on standard error. Under a LoopQueue (log/log_queue.hpp) on the
/// thread that owns it, the line goes through the queue, in order with the loop's.
void write(Level level, std::string_view text, const Fields* fields = nullptr);
/// A line that names its own place (`file:line:col: message`): the text alone on standard
/// error.
void located(Level level, std::string_view text);

template <typename... A>
void error(fmt::format_string<A...> f, A&&... a) {
  if (enabled(Level::kError)) write(Level::kError, fmt::format(f, std::forward<A>(a)...));
}
template <typename... A>
void warning(fmt::format_string<A...> f, A&&... a) {
  if (enabled(Level::kWarning)) write(Level::kWarning, fmt::format(f, std::forward<A>(a)...));
}
template <typename... A>
void info(fmt::format_string<A...> f, A&&... a) {
  if (enabled(Level::kInfo)) write(Level::kInfo, fmt::format(f, std::forward<A>(a)...));
}

}  // namespace tcestd::daemon::log
