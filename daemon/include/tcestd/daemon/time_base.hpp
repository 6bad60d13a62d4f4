// The live daemon's frame stamps (docs/live.md, "Time base"): the kernel's receive time
// (SO_TIMESTAMPNS) is CLOCK_REALTIME; the estimators run on CLOCK_MONOTONIC.
#pragma once

#include <algorithm>
#include <cstdint>

namespace tcestd::daemon {

/// Monotonic stamp of a frame received with realtime stamp `realtime_ns` (if `has_time`),
/// given `offset_ns` = monotonic - realtime read at this wake-up, the previous frame's stamp
/// `last_ns` and the wake-up's monotonic `now_ns`. A realtime clock step between the
/// kernel's stamp and the wake-up would put the frame in the future or before its
/// predecessor: the stamp is clamped into [last_ns, now_ns], so time never runs backwards
/// nor ahead, and a step moves at most the stamps of one wake-up.
constexpr std::int64_t monotonic_stamp(bool has_time, std::int64_t realtime_ns,
                                       std::int64_t offset_ns, std::int64_t last_ns,
                                       std::int64_t now_ns) {
  const std::int64_t t = has_time ? realtime_ns + offset_ns : now_ns;
  return std::clamp(t, std::min(last_ns, now_ns), now_ns);
}

}  // namespace tcestd::daemon
