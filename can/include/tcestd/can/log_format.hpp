// Which log format a file holds, told from its first bytes rather than its name: a BLF file
// starts with "LOGG"; an ASC file's first line that is neither blank nor a `//` comment is
// its header, `date ...` or `base hex|dec ...`; anything else is read as a candump log.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace tcestd::can {

enum class LogFormat : std::uint8_t { kCandump, kAsc, kBlf };

/// Bytes of the file's start that detect_log_format needs at most (fewer at a short file).
inline constexpr std::size_t kLogFormatProbe = 4096;

LogFormat detect_log_format(std::string_view head);

/// "candump", "ASC", "BLF".
const char* log_format_name(LogFormat f);

}  // namespace tcestd::can
