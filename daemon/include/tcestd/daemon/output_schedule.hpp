// Which output frames go out at a tick: each message at its own period, or on change with a
// minimum interval and a period as its heartbeat, and with the rolling counter and checksum
// that `outputs.messages` gives it written in as it goes (docs/outputs.md "Periods and
// modes"). The schedule counts ticks, not time, so that a replay sends what the live daemon
// sends.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tcestd/can/dbc.hpp"
#include "tcestd/can/integrity.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/output_frames.hpp"

namespace tcestd::daemon {

class OutputSchedule {
 public:
  /// `layout`: the messages OutputFrames encodes, in its order.
  OutputSchedule(const config::OutputConfig& c, const can::DbcDatabase& layout);

  /// The frames of `all` (one per message of the layout, in its order) that are due at this
  /// tick, with their counter and checksum, into `due`. Allocates nothing.
  void select(const OutputFrameSet& all, OutputFrameSet& due);

 private:
  struct Slot {
    std::int64_t period = 1;        ///< ticks
    std::int64_t min_interval = 1;  ///< ticks, on change only
    bool on_change = false;
    can::IntegritySpec seal;    ///< counter and checksum written into each frame sent
    bool sent = false;          ///< sent at least once
    std::int64_t age = 0;       ///< ticks since it was last sent
    std::uint16_t counter = 0;  ///< the counter of the next frame
    std::uint8_t last_len = 0;
    std::array<std::uint8_t, can::kFdMaxLen> last{};  ///< payload last sent, before sealing
  };
  std::vector<Slot> slots_;
};

/// Bits of one frame on the bus at the worst case of bit stuffing: classic CAN as ISO 11898-1
/// counts them (the stuffed part 34 + 8n bits standard, 54 + 8n extended); CAN FD with the
/// arbitration and the end at the nominal rate and the data phase at the data rate, returned
/// as nominal bit times.
double frame_bit_times(bool extended, std::uint8_t len, bool fd, double nominal_bps,
                       double data_bps);

/// The load of the configured outputs on their bus, in percent of the nominal bit rate:
/// each message's frame bits over its period (an on-change message at its minimum interval,
/// the most it can send), `layout` as OutputFrames gives it.
double output_bus_load_percent(const config::OutputConfig& c, const can::DbcDatabase& layout);

/// Everything about the outputs that the configuration loader cannot judge alone, as errors
/// at `file:line:col`: OutputFrames::check, then the bus load against
/// `outputs.bus_load_limit_percent` (not with `listen_only`, which sends nothing).
std::vector<config::ConfigError> check_outputs(const config::OutputConfig& c);

}  // namespace tcestd::daemon
