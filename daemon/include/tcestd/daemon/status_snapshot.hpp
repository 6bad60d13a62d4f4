// What `tcestd status` shows of a running `tcestd run` (docs/live.md, "Status"): one fixed-size
// record the loop fills from its own figures and publishes once per timer period
// (StatusBoard), read by the status server thread. No pointer, no string object: copying it
// copies everything, and filling it allocates nothing.
#pragma once

#include <cstddef>
#include <cstdint>

#include "tcestd/estimators/outputs.hpp"

namespace tcestd::daemon {

inline constexpr std::size_t kStatusMaxChannels = 8;
inline constexpr std::size_t kStatusPathSize = 512;

/// The link phases by number (StatusChannel::phase, live/live_loop.hpp Phase), as the status
/// replies and the loop's log lines name them.
inline constexpr const char* kLinkPhaseNames[] = {"up", "down", "absent"};
inline const char* link_phase_name(std::uint8_t phase) {
  return phase < 3 ? kLinkPhaseNames[phase] : "?";
}

/// One estimate: its value, its standard deviation (NaN when the estimator gives none) and
/// its validity bit.
struct StatusEstimate {
  double value = est::kNan;
  double sd = est::kNan;
  bool valid = false;
};

/// One CAN interface as the loop counts it (live/live_loop.hpp, Channel).
struct StatusChannel {
  char name[24] = {};          ///< the interface's name
  std::uint8_t phase = 0;      ///< 0 up, 1 down, 2 absent (kLinkPhaseNames)
  std::uint8_t bus_state = 0;  ///< can::BusState from the error frames (and the controller)
  bool inputs = false;         ///< frames from here feed the engine
  std::uint64_t rx_frames = 0, rx_drops = 0, rx_errors = 0, rx_remote = 0;
  std::uint64_t tx_frames = 0, tx_drops = 0;
  std::uint32_t error_frames = 0, events = 0, reopens = 0;
};

struct StatusSnapshot {
  // Set when the loop starts (and again after a reload).
  char version[32] = {};
  char config_path[kStatusPathSize] = {};
  char config_sha256[65] = {};  ///< config_sha256(): the file, its layers, the DBC files
  std::int64_t pid = 0;
  std::int64_t started_ns = 0;  ///< CLOCK_MONOTONIC when `tcestd run` started
  std::uint32_t reloads = 0;    ///< SIGHUP reloads that took effect
  std::int64_t period_ns = 0;
  bool triggered = false;  ///< ticks on the trigger frame (else the timer)
  bool listen_only = false;

  // Each publication.
  std::int64_t now_ns = 0;  ///< CLOCK_MONOTONIC of the wake-up that published it
  std::uint64_t ticks = 0, timer_wakes = 0, overruns = 0;
  std::int64_t jitter_mean_ns = 0, jitter_max_ns = 0;
  std::int64_t latency_p99_ns = 0, latency_max_ns = 0;  ///< over the last window
  std::uint64_t frames_used = 0, frames_unknown = 0, bad_input_frames = 0;

  // The last tick's outputs (est::Outputs).
  std::int64_t last_tick_ns = 0;  ///< CLOCK_MONOTONIC of the last tick; 0: none yet
  StatusEstimate x_ct_m, t_f_nm, mu_c, mu_table;
  std::uint8_t clutch_state = 0;  ///< est::ClutchState
  std::uint16_t valid_bits = 0;
  std::uint16_t health = 0;        ///< est::output_health
  std::uint32_t stale_inputs = 0;  ///< bit per est::Role

  // The bus (HealthCounters and the channels).
  std::uint8_t bus_state = 0;  ///< worst over the interfaces
  std::uint32_t integrity_faults = 0, integrity_failures = 0, lost_frames = 0;
  std::uint32_t channel_count = 0;
  StatusChannel channels[kStatusMaxChannels] = {};

  // The learned state.
  bool learned_enabled = false;     ///< a state directory is kept
  std::uint8_t learned_status = 0;  ///< LearnedStateStatus of the start-up load
  bool learned_save_failed = false;
  std::uint64_t learned_saves = 0, learned_failures = 0;
  std::int64_t learned_saved_ns = 0;  ///< CLOCK_MONOTONIC of the last save seen; 0: none yet
};

}  // namespace tcestd::daemon
