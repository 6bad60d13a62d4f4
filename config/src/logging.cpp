// The log levels' names, and `logging` (docs/configuration.md): the level of the log of
// every command that loads the file.
#include <array>
#include <string>
#include <utility>

#include "sections.hpp"

namespace tcestd::config {
namespace {

constexpr std::array<std::pair<const char*, LogLevel>, 6> kLevelNames{{
    {"trace", LogLevel::kTrace},
    {"debug", LogLevel::kDebug},
    {"info", LogLevel::kInfo},
    {"warning", LogLevel::kWarning},
    {"error", LogLevel::kError},
    {"off", LogLevel::kOff},
}};

}  // namespace

const char* log_level_name(LogLevel level) {
  for (const auto& [name, value] : kLevelNames)
    if (value == level) return name;
  return "info";
}

bool parse_log_level(std::string_view word, LogLevel& out) {
  for (const auto& [name, value] : kLevelNames) {
    if (word == name) {
      out = value;
      return true;
    }
  }
  return false;
}

const std::string& log_level_list() {
  static const std::string list = [] {
    std::string l;
    for (const auto& [name, value] : kLevelNames) l += (l.empty() ? "" : " | ") + std::string(name);
    return l;
  }();
  return list;
}

namespace detail {

void parse_logging(MapView& l, LoggingConfig& logging) {
  if (choice(l, "level", kLevelNames, logging.level)) logging.level_given = true;
  l.finish();
}

}  // namespace detail
}  // namespace tcestd::config
