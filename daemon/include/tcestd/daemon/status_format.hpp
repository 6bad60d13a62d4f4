// The replies of the status socket (docs/live.md, "Status"): the snapshot as aligned
// `name : value` lines for a person (as `chronyc tracking` prints), or as one JSON object for
// a script. Written into a caller's buffer with snprintf: nothing is allocated.
#pragma once

#include <cstddef>
#include <cstdint>

#include "tcestd/daemon/status_snapshot.hpp"

namespace tcestd::daemon {

/// Enough for every field of a snapshot with kStatusMaxChannels interfaces.
inline constexpr std::size_t kStatusReplyMax = 16384;

/// The name of output_health bit `bit` (0-15), as the status replies list it.
const char* status_health_name(unsigned bit);

/// The human screen of `s` at CLOCK_MONOTONIC `now_ns` (ages and uptime are taken from it)
/// into `buf`; returns its length (at most n - 1, NUL-terminated, cut short if it is small).
std::size_t format_status_text(const StatusSnapshot& s, std::int64_t now_ns, char* buf,
                               std::size_t n);
/// The same as one JSON object and a newline (NaN as null).
std::size_t format_status_json(const StatusSnapshot& s, std::int64_t now_ns, char* buf,
                               std::size_t n);

}  // namespace tcestd::daemon
