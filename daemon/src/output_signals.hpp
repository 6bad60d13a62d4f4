// The signal table of tcestd's own output frames (output_signals.cpp): each quantity's
// layout, how it is read from a tick's outputs, and what a signal of an integrator's DBC must
// be to carry it. OutputFrames (output_frames.hpp) builds its frames from it.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "tcestd/can/dbc.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/estimators/outputs.hpp"

namespace tcestd::daemon::signal_table {

/// What a signal of the integrator's DBC must carry for a quantity (docs/outputs.md,
/// "Outputs on the integrator's DBC").
enum class NeedKind : std::uint8_t {
  kValue,    ///< a physical value: [lo, hi] representable, a step of at most `step`
  kBits,     ///< a bit field of `bits` bits: an unsigned integer, factor 1, offset 0
  kRolling,  ///< a rolling counter: unsigned, factor 1, offset 0, 1 to 8 bits (taken modulo)
  kCount,    ///< a saturating count: unsigned, factor 1, offset 0, any width (saturates)
};

struct Need {
  NeedKind kind = NeedKind::kValue;
  double lo = 0.0, hi = 0.0, step = 0.0;
  unsigned bits = 0;
};

struct OutputSignal {
  const char* name;
  std::uint8_t frame;  ///< index into the output frames
  can::SignalLayout layout;
  const char* unit;
  double (*get)(const est::Outputs&, const HealthCounters&);
  std::uint16_t valid_mask;  ///< 0: always valid (bit fields, counters)
  bool has_na;               ///< reserves the not-available raw value
  const char* comment;
  Need need;  ///< what an integrator's signal must carry for it
};

/// Every signal in frame order.
extern const std::span<const OutputSignal> kSignals;

/// Identifier offset of each frame from base_id.
inline constexpr std::uint32_t kFrameIdOffset[kOutputFrameCount] = {0, 1, 2, 3, 4, 5};

/// The names of tcestd's own messages, in frame order.
inline constexpr const char* kMessageNames[kOwnOutputFrames] = {
    "TCESTD_TORQUE", "TCESTD_SPEED",    "TCESTD_CLUTCH",  "TCESTD_HEALTH",
    "TCESTD_BUS",    "TCESTD_FRICTION", "TCESTD_COMMAND", "TCESTD_INTEGRITY"};

/// The signal named `name` (its index into kSignals in `index`), nullptr when none is.
const OutputSignal* find_quantity(const std::string& name, std::size_t* index = nullptr);

}  // namespace tcestd::daemon::signal_table
