// The frames tcestd publishes: their layout (also printed as a DBC by `tcestd dbc`) and the
// encoding of one tick's outputs into them. An invalid estimate is sent as its signal's
// not-available raw value (all ones unsigned, most negative signed), as J1939 does, and its
// validity bit is clear in the health frame.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/can/dbc.hpp"
#include "tcestd/can/frame.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/learned_state_status.hpp"
#include "tcestd/estimators/outputs.hpp"

namespace tcestd::daemon {

inline constexpr std::size_t kOutputFrameCount = config::kOutputFrameCount;
/// tcestd's own layout: the estimate frames plus TCESTD_COMMAND, which only control mode
/// sends, and TCESTD_INTEGRITY, which only a configuration with message integrity sends.
inline constexpr std::size_t kOwnOutputFrames = kOutputFrameCount + 2;
/// Messages of the integrator's DBC one configuration may send (`outputs.messages`).
inline constexpr std::size_t kMaxOutputFrames = 32;

/// One tick's frames. From OutputFrames::encode: one per message, in the order of dbc()
/// (tcestd's own layout: the kOutputFrameCount estimate frames, then TCESTD_COMMAND in control
/// mode, then TCESTD_INTEGRITY with message integrity). From OutputSchedule: the frames due
/// at the tick. Iterates over the frames held (count), so sinks need not know the mode.
struct OutputFrameSet {
  std::array<can::Frame, kMaxOutputFrames> frames{};
  std::size_t count = kOutputFrameCount;
  const can::Frame* begin() const { return frames.data(); }
  const can::Frame* end() const { return frames.data() + count; }
  std::size_t size() const { return count; }
  const can::Frame& operator[](std::size_t k) const { return frames[k]; }
  can::Frame& operator[](std::size_t k) { return frames[k]; }
};

/// Extra counters published in the HEALTH and BUS frames, beside the estimator's own bits.
/// Replay leaves the live fields zero; the live loop fills them before each tick.
struct HealthCounters {
  std::uint8_t tick_counter = 0;       ///< rolling, +1 per tick
  std::uint32_t bad_input_frames = 0;  ///< wrong length or out of range, saturating in the frame
  // Live only (BUS frame).
  std::uint8_t bus_state = 0;  ///< can::BusState, worst over the interfaces
  LearnedStateStatus learned = LearnedStateStatus::kNone;
  bool learned_save_failed = false;  ///< the last save failed (previous file kept): +4
  std::uint32_t bus_events = 0;      ///< bus-off, down, removed: each counts once
  std::uint32_t rx_drops = 0;        ///< socket queue (SO_RXQ_OVFL) + controller overflows
  std::uint32_t tx_drops = 0;        ///< output frames dropped: queue full or bus away
  std::uint32_t overruns = 0;        ///< timer periods missed (skipped, never burst)
  // Message integrity (TCESTD_INTEGRITY), summed over the configuration's `integrity`.
  std::uint32_t integrity_faults = 0;    ///< bit per role whose message refused its last frame
  std::uint32_t integrity_failures = 0;  ///< frames refused: checksum, counter value, length
  std::uint32_t counter_repeats = 0;     ///< frames refused for a repeated counter
  std::uint32_t counter_jumps = 0;       ///< counter jumps (accepted frames after lost ones)
  std::uint32_t lost_frames = 0;         ///< frames missing by the counters
  std::int64_t latency_max_ns = 0;       ///< tick latency over the last window (TickLatency)
  std::int64_t latency_p99_ns = 0;
};

class OutputFrames {
 public:
  /// Precondition: check(c) found nothing (else std::invalid_argument).
  explicit OutputFrames(const config::OutputConfig& c);

  /// What the configuration's output mapping asks that the frames cannot do, each at the
  /// `file:line:col` of its entry: an unknown quantity, a signal that cannot carry its
  /// quantity's range or resolution (docs/outputs.md), a float signal, too many messages.
  static std::vector<config::ConfigError> check(const config::OutputConfig& c);

  /// Encode one tick; allocates nothing.
  void encode(const est::Outputs& out, const HealthCounters& health, OutputFrameSet& frames) const;

  /// Frames per tick before scheduling: one per message of dbc() (tcestd's own layout:
  /// kOutputFrameCount, plus TCESTD_COMMAND in control mode, plus TCESTD_INTEGRITY with
  /// message integrity).
  std::size_t count() const { return db_.messages.size(); }

  /// The layout as a DBC database (messages in frame order).
  const can::DbcDatabase& dbc() const { return db_; }

  /// Physical value of a signal decoded back from the frame of its message in `frames`
  /// (tests, tools), NaN when it carries the not-available value or the set lacks the frame.
  double decode(const OutputFrameSet& frames, const std::string& signal) const;

  /// One signal's encoding, precomputed from its layout (Intel, integer, at most 32 bits,
  /// inside 8 bytes): raw() is the raw value can::encode writes for a finite value.
  struct Encoder {
    std::uint8_t start = 0;
    bool is_signed = false;
    std::uint64_t mask = 0;  ///< low `length` bits
    double factor = 1.0, offset = 0.0;
    double inverse = 1.0;                   ///< 1 / factor, rounded
    bool exact_inverse = true;              ///< factor a power of two: inverse is exact
    double raw_lo = 0.0, raw_hi = 0.0;      ///< raw range as doubles
    std::uint64_t lowest = 0, highest = 0;  ///< raw bits at the ends of the range
    std::uint64_t na = 0;                   ///< the not-available raw value
    std::uint64_t raw(double v) const;
  };
  /// Throws std::logic_error for a layout the encoder does not cover.
  static Encoder encoder_of(const can::SignalLayout& l);

 private:
  /// A quantity in a signal of the integrator's DBC.
  struct MappedSignal {
    std::uint16_t quantity = 0;  ///< index into output_signals.cpp's table
    std::uint8_t frame = 0;      ///< index into dbc().messages
    bool validity = false;       ///< 1 when valid, else 0
    bool has_na = false;         ///< a not-available raw value is reserved
    std::uint64_t na = 0;
    can::SignalLayout layout;
  };
  void encode_mapped(const est::Outputs& out, const HealthCounters& health,
                     OutputFrameSet& frames) const;

  can::DbcDatabase db_;
  /// Position in the frame set of each frame of the signal table (-1: not sent).
  std::array<int, kOwnOutputFrames> slot_{};
  std::vector<Encoder> encoders_;     ///< one per signal of output_signals.cpp's table, in order
  std::vector<MappedSignal> mapped_;  ///< the integrator's signals; empty: tcestd's own layout
  bool brs_ = false;                  ///< CAN FD messages switch to `outputs.data_bitrate` (BRS)
};

}  // namespace tcestd::daemon
