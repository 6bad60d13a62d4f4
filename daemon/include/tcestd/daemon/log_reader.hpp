// Reading a log as replay, calibrate and the tools need it: a candump log, a Vector ASC or
// BLF file, told apart by content (can/log_format.hpp). Lines cut in place from large chunks,
// BLF read a chunk at a time (no per-record allocation, memory flat in the log's length);
// malformed lines or objects stopping the read or counted, frames of other interfaces, error
// and remote frames counted, data frames handed on in file order. ASC and BLF channels are
// named as interfaces through a ChannelMap; their measurement start, local time as written,
// is turned into an instant with the local time zone (TZ).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tcestd/can/frame.hpp"
#include "tcestd/can/log_format.hpp"

namespace tcestd::daemon {

/// The interface names of ASC and BLF channels (1-based, as Vector numbers them). A channel
/// the map does not name is `can<N-1>`: channel 1 is can0, as python-can reads and writes
/// it, so a candump log of can0 converted to ASC or BLF reads back as can0.
struct ChannelMap {
  std::vector<std::pair<std::uint16_t, std::string>> names;
  std::string interface_of(std::uint16_t channel) const;
};

/// `N=IFACE[,N=IFACE...]` (`--channel-map 1=can0,2=vcan1`). Returns "" or what is wrong.
std::string parse_channel_map(std::string_view text, ChannelMap& map);

struct LogReadOptions {
  std::string path;
  std::vector<std::string> interfaces;  ///< frames on other interfaces are counted, not used
  bool skip_bad_lines = false;  ///< count and go on instead of stopping at the first bad record
  bool progress = false;        ///< progress line on stderr
  ChannelMap channels;          ///< ASC and BLF channel names
};

/// Records are lines of a candump or ASC log, objects of a BLF file (inside its log
/// containers; the containers themselves are not counted).
struct LogReadCounts {
  can::LogFormat format = can::LogFormat::kCandump;
  std::uint64_t lines = 0;          ///< records read
  std::uint64_t frames = 0;         ///< records that held a frame
  std::uint64_t skipped_lines = 0;  ///< records without a frame (comments, other events)
  std::uint64_t bad_lines = 0;      ///< malformed records
  /// `file:line:col: reason` (BLF: `file:offset: reason`) of the first few
  std::vector<std::string> first_bad;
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
