// The frames tcestd publishes: their layout (also printed as a DBC by `tcestd dbc`) and the
// encoding of one tick's outputs into them. An invalid estimate is sent as its signal's
// not-available raw value (all ones unsigned, most negative signed), as J1939 does, and its
// validity bit is clear in the health frame.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "tcestd/can/dbc.hpp"
#include "tcestd/can/frame.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/estimators/outputs.hpp"

namespace tcestd::daemon {

/// Torque, speed, clutch, health at base_id + 0..3; friction at base_id + 5.
inline constexpr std::size_t kOutputFrameCount = 5;

/// Extra counters published in the health frame, beside the estimator's own bits.
struct HealthCounters {
  std::uint8_t tick_counter = 0;       ///< rolling, +1 per tick
  std::uint32_t bad_input_frames = 0;  ///< wrong length or out of range, saturating in the frame
  std::uint8_t learned_state = 0;      ///< daemon::LearnedStateStatus of the start-up load
};

class OutputFrames {
 public:
  explicit OutputFrames(const config::OutputConfig& c);

  /// Encode one tick; allocates nothing.
  void encode(const est::Outputs& out, const HealthCounters& health,
              std::array<can::Frame, kOutputFrameCount>& frames) const;

  /// The layout as a DBC database (messages in frame order).
  const can::DbcDatabase& dbc() const { return db_; }

  /// Physical value of a signal decoded back from encoded frames (tests, tools), NaN when
  /// it carries the not-available value.
  double decode(const std::array<can::Frame, kOutputFrameCount>& frames,
                const std::string& signal) const;

 private:
  can::DbcDatabase db_;
};

}  // namespace tcestd::daemon
