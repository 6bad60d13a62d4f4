// Reading a candump log as replay, calibrate and the tools need it: lines cut in place from
// large chunks (no per-line allocation, memory flat in the log's length), malformed lines
// stopping the read or counted, frames of other interfaces, error and remote frames counted,
// data frames handed on in file order.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tcestd/can/frame.hpp"

namespace tcestd::daemon {

struct LogReadOptions {
  std::string path;
  std::vector<std::string> interfaces;  ///< frames on other interfaces are counted, not used
  bool skip_bad_lines = false;          ///< count and go on instead of stopping at the first
  bool progress = false;                ///< progress line on stderr
};

struct LogReadCounts {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;         ///< lines that held a frame
  std::uint64_t skipped_lines = 0;  ///< lines without a frame (not starting with '(')
  std::uint64_t bad_lines = 0;
  std::vector<std::string> first_bad;  ///< `file:line:col: reason` of the first few
  std::uint64_t other_interface = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t remote_frames = 0;
  std::int64_t first_ns = 0;
  std::int64_t last_ns = 0;
};

using DataFrameHandler = std::function<void(const can::Frame&, std::int64_t time_ns)>;

/// Read a whole log. Returns 0, or 1 with `error` set (unreadable file, read error, a bad
/// line without skip_bad_lines, a line longer than the read chunk).
int read_log(const LogReadOptions& opt, LogReadCounts& counts, std::string& error,
             const DataFrameHandler& on_data_frame);

}  // namespace tcestd::daemon
