// The subcommands of `tcestd state` (state_command.hpp) and what they share: the parsed
// command line, the file it names, the checked replacement of that file.
#pragma once

#include <sys/stat.h>

#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/daemon/learned_state_file.hpp"
#include "tcestd/daemon/log.hpp"
#include "tcestd/daemon/state_command.hpp"

namespace tcestd::daemon::state_cli {

constexpr int kOk = 0, kFailed = 1, kUsage = 2;
/// Far above the largest file (kLearnedStateMaxSize) and any export of it.
constexpr std::size_t kMaxStateBytes = std::size_t{1} << 20;

struct Args {
  std::string sub;
  std::vector<std::string> files;  ///< positional
  std::string instance, state_root = kDefaultStateRoot, config, out, part;
  bool json = false, state_root_given = false;
};

/// A usage error: `msg`, then `text`; returns kUsage.
int usage(const char* text, const std::string& msg);
/// The folder of `path` ("." for a bare name).
std::string dir_of(const std::string& path);
/// The file named on the command line or the instance's.
std::string target(const Args& a, std::size_t positional);

struct ReadState {
  bool ok = false;
  std::string why;
  std::vector<std::uint8_t> bytes;
  struct stat st {};
  std::int64_t mtime_ns = 0;  ///< its modification time
  DecodedLearnedState d;
};

/// The file read and decoded; `why` says what failed.
ReadState read_state(const std::string& path);

/// A name for the old file beside it that nothing has: FILE.WHAT-YYYYMMDDTHHMMSSZ[-k]. A hard
/// link, so the file keeps its name until it is replaced (link(2) never overwrites).
std::string keep_aside(const std::string& path, const char* what, std::string& error);
/// What reset and import check before they write: the file a regular one or absent, its
/// folder a folder nobody else may write, and the folder's lock.
int prepare_write(const Args& a, const std::string& path, StateDirLock& lock, bool& exists,
                  FileOwner& owner, bool& chown_needed);
/// The daemon's atomic write of `bytes` over `path` (chowned to `owner` when asked).
int write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes,
                const FileOwner& owner, bool chown_needed);

int cmd_show(const Args& a, const char* text);
int cmd_export(const Args& a, const char* text);
int cmd_import(const Args& a, const char* text);
int cmd_reset(const Args& a, const char* text);

}  // namespace tcestd::daemon::state_cli
