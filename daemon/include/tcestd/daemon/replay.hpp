// `tcestd replay`: a log (candump, Vector ASC or BLF) through the engine as fast as the machine
// allows, the outputs written as a candump log and/or CSV. Same log and configuration, same bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/log_reader.hpp"

namespace tcestd::daemon {

struct ReplayOptions {
  std::string log_path;
  std::string out_log;          ///< candump log of the output frames ("" = none)
  std::string csv_path;         ///< CSV of the outputs ("" = none)
  bool skip_bad_lines = false;  ///< count and go on instead of stopping at the first
  bool progress = false;        ///< show progress on stderr
  /// Learned-state file ("" = none): loaded at start, saved after each completed engagement
  /// and at the end (docs/friction.md).
  std::string state_path;
  ChannelMap channels;  ///< names of ASC and BLF channels (`--channel-map`)
};

struct ReplayReport {
  LogReadCounts log;
  std::uint64_t output_frames = 0;
  std::uint64_t csv_rows = 0;
  bool outputs_written = false;  ///< the outputs are in place (the replay succeeded)
  EngineCounters engine;
  std::array<RoleCounters, est::kRoleCount> roles{};
  std::vector<MessageStatus> messages;  ///< per entry of the configuration's `integrity`
  std::string error;                    ///< set when the replay stopped (bad line, I/O error)
  LearnedStateStatus learned_status = LearnedStateStatus::kNone;  ///< what the load found
  std::string learned_message;                                    ///< what the load found and did
  std::uint64_t state_saves = 0;
  std::uint64_t state_sequence = 0;  ///< of the last save
  est::AdaptiveTableState table;     ///< the table at the end
};

/// Run a replay. Returns 0 on success, 1 when it stopped on an error (see report.error), 2
/// when an output cannot be written (refused before the replay starts).
int run_replay(const config::Config& c, const ReplayOptions& opt, ReplayReport& report);

/// A summary a person can read: what was read, what was estimated, what was written.
std::string format_summary(const config::Config& c, const ReplayOptions& opt,
                           const ReplayReport& r);

}  // namespace tcestd::daemon
