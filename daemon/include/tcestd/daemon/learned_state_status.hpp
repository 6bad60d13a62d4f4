// What the start-up load of the learned-state file found, in the values the BUS frame
// publishes as TcLearnedState (docs/outputs.md): `load_learned_state` returns it, replay and
// the live daemon publish it.
#pragma once

#include <cstdint>

namespace tcestd::daemon {

enum class LearnedStateStatus : std::uint8_t {
  /// No file: no state kept (replay without --state, run without a state directory), or
  /// replay's --state file not there yet.
  kNone = 0,
  kRestored = 1,  ///< loaded and adopted
  /// No usable file, defaults in use: one that cannot be read or is not a regular file (left
  /// in place, never saved over), or a state directory of `tcestd run` without a file yet.
  kDefaulted = 2,
  kMovedAside = 3,  ///< corrupt, incompatible, other vehicle or axis: moved aside, defaults
};

/// The status as the live daemon's log and its systemd STATUS= line say it.
constexpr const char* learned_state_status_name(LearnedStateStatus s) {
  switch (s) {
    case LearnedStateStatus::kNone:
      return "none";
    case LearnedStateStatus::kRestored:
      return "restored";
    case LearnedStateStatus::kDefaulted:
      return "defaulted";
    case LearnedStateStatus::kMovedAside:
      return "corrupt file kept aside";
  }
  return "unknown";
}

/// Whether the load found a file it did not adopt (moved aside, or left in place unread).
constexpr bool learned_file_refused(LearnedStateStatus s) {
  return s == LearnedStateStatus::kDefaulted || s == LearnedStateStatus::kMovedAside;
}

}  // namespace tcestd::daemon
