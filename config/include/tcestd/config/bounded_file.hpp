// Reading a file that a user names (the configuration, the DBC files it lists) at start-up.
// A path may name anything: a directory, /dev/zero, a fifo nobody writes to, a log that grows.
// Only regular files are read, and only up to a stated size, checked on the opened descriptor
// and again while reading, because the file may grow between the two.
#pragma once

#include <cstddef>
#include <string>

namespace tcestd::config {

inline constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;  ///< 1 MiB
/// 32 MiB: forty times the largest DBC file of opendbc (ford_lincoln_base_pt.dbc, 0.8 MB).
inline constexpr std::size_t kMaxDbcBytes = std::size_t{32} << 20;

struct FileText {
  enum class Outcome {
    kRead,        ///< `text` holds the whole file
    kCannotOpen,  ///< `why` is the system's reason (strerror)
    kNotRegular,  ///< `why` names the kind of file, e.g. "is a directory, expected a regular file"
    kTooLarge,    ///< `why` states the limit
    kCannotRead,  ///< `why` is the system's reason (strerror) or "out of memory"
  };
  Outcome outcome = Outcome::kCannotOpen;
  std::string text;
  std::string why;
  bool ok() const { return outcome == Outcome::kRead; }
  /// Why a file a configuration names was not read, for a message about `what` (e.g.
  /// "DBC file 'x.dbc'"): "cannot read WHAT: REASON" for the system's reasons, else
  /// "WHAT REASON" ("... is a directory, expected a regular file").
  std::string failure(const std::string& what) const {
    const bool system = outcome == Outcome::kCannotOpen || outcome == Outcome::kCannotRead;
    return system ? "cannot read " + what + ": " + why : what + " " + why;
  }
};

/// The whole of `path` when it is a regular file of at most `max_bytes` bytes. Never blocks on
/// a fifo and never throws.
FileText read_regular_file(const std::string& path, std::size_t max_bytes);

/// A byte count as the limits are written in messages: "1 MiB", "32 MiB", "100 bytes".
std::string format_byte_limit(std::size_t bytes);

}  // namespace tcestd::config
