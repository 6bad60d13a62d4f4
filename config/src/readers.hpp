// The typed readers of the configuration's values (docs/configuration.md "Value ranges"):
// numbers within a range, integers in decimal or hex, booleans, strings, one of several words,
// byte orders and interface names. Each reads one key of a MapView and reports a bad value at
// its position. The readers of the sections (sections.hpp) are built of them.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "tcestd/can/signal_codec.hpp"
#include "tcestd/config/yaml_map.hpp"

namespace tcestd::config::detail {

using yaml::MapView;
using Ctx = yaml::ErrorSink;

// The values a number may take: from `lo` to `hi`, each end open or closed. A value below a
// lower end of 0 is described in words ("a positive number", "a number >= 0"); otherwise the
// message states the whole range, e.g. "a number in [0.5, 1000]".
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_open = true;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = true;
  const char* below = nullptr;  ///< words for a value below `lo`; nullptr: the range itself

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  bool above(double v) const { return hi_open ? v >= hi : v > hi; }
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// (0, hi]
constexpr Range positive(double hi = kInf) {
  return {0.0, true, hi, !(hi < kInf), "a positive number"};
}
/// [0, hi]
constexpr Range non_negative(double hi = kInf) {
  return {0.0, false, hi, !(hi < kInf), "a number >= 0"};
}
/// [lo, hi]
constexpr Range closed(double lo, double hi) {
  return {lo, false, hi, false, nullptr};
}

constexpr Range kAny{};                                         // any finite number
constexpr Range kUnitInterval{0.0, true, 1.0, false, nullptr};  // (0, 1]

// Families of bounds (docs/configuration.md "Value ranges"): loose enough for any road vehicle
// and actuator, tight enough that a slip of the keyboard (1e12 for 10) is refused at start-up
// instead of turning into 0 ticks or a filter that trusts nothing.
constexpr Range kTickPeriodMs = closed(0.5, 1000.0);   // a fixed-period CAN loop: 2 kHz to 1 Hz
constexpr Range kFramePeriodMs = positive(600'000.0);  // periods and timeouts: up to 10 min
constexpr Range kTimeConstantS = non_negative(3600.0);
constexpr Range kPositiveTimeS = positive(3600.0);
constexpr Range kLongTimeS = positive(86'400.0);  // a day: log gaps, state saving
constexpr Range kMassKg = positive(100'000.0);
constexpr Range kInertiaKgm2 = positive(1000.0);
constexpr Range kRadiusM = positive(5.0);
constexpr Range kVehicleLengthM = positive(20.0);
constexpr Range kTravelM = positive(0.1);  // actuator travel: touchpoint, windows, its SD
constexpr Range kSpeedMps = positive(100.0);
// Standard deviations: a floor far below any sensor's noise, so that a denormal (1e-320)
// is refused instead of making a filter trust a measurement without limit.
constexpr Range standard_deviation(double hi) {
  return {1e-6, false, hi, false, "a standard deviation of at least 1e-06"};
}
constexpr Range kSpeedSdMps = standard_deviation(100.0);
constexpr Range kWheelSpeedRadps = positive(1000.0);
constexpr Range kTorqueSdNm = standard_deviation(100'000.0);
constexpr Range kWheelSpeedSdRadps = standard_deviation(1000.0);
constexpr Range kSlipRpm = non_negative(100'000.0);
constexpr Range kRatio = positive(100.0);
constexpr Range kRelative = non_negative(10.0);
constexpr Range kVoltageV = closed(-1000.0, 1000.0);
constexpr Range kSamples = positive(1e9);

/// `m`'s path with `key`, as messages name a key ("vehicle.mass_kg").
std::string key_path(const MapView& m, const std::string& key);

// A bound as a person writes it: 1000 and 100000 in full, 1e-06 and 2.5e+12 in short.
std::string format_bound(double v);

// A number under `key` within `range`; false (and an error where appropriate) when absent or
// bad. NaN and infinities are refused whatever the range.
bool number(MapView& m, const std::string& key, double& out, const Range& range,
            bool required = false);

// Integers accept decimal and 0x-prefixed hexadecimal (CAN identifiers are written in hex).
bool integer(MapView& m, const std::string& key, std::uint64_t& out, std::uint64_t max,
             bool required = false);

bool boolean(MapView& m, const std::string& key, bool& out);

bool string(MapView& m, const std::string& key, std::string& out, bool required = false);

// `byte_order` of a hand layout: intel (default) or motorola; false with an error if neither.
bool byte_order(MapView& m, can::ByteOrder& out);

// An interface name under `n`, checked as the kernel checks one (readers.cpp); `where` names
// it in messages.
bool interface_name(const Ctx& ctx, const YAML::Node& n, const std::string& where,
                    std::string& out);

/// Milliseconds as whole nanoseconds, rounded to the nearest.
std::int64_t ms_to_ns(double ms);

// One of several words for `key`; false when absent or not one of them (with an error).
template <typename E, std::size_t N>
bool choice(MapView& m, const std::string& key,
            const std::array<std::pair<const char*, E>, N>& words, E& out) {
  std::string w;
  if (!string(m, key, w)) return false;
  std::string list;
  for (const auto& [name, value] : words) {
    if (w == name) {
      out = value;
      return true;
    }
    list += (list.empty() ? "" : " | ") + std::string(name);
  }
  m.ctx().error(m.node()[key].Mark(),
                "expected one of " + list + " for '" + key_path(m, key) + "', got '" + w + "'");
  return false;
}

}  // namespace tcestd::config::detail
