// The live loop's clock: nanoseconds of a clock_gettime(2) clock.
#pragma once

#include <cstdint>
#include <ctime>

namespace tcestd::daemon::live {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSec = 1'000'000'000;

inline std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  ::clock_gettime(id, &ts);
  return std::int64_t(ts.tv_sec) * kSec + ts.tv_nsec;
}

}  // namespace tcestd::daemon::live
