// The learned-state file on disk (its format: learned_state.hpp). Saved by temp file + fsync +
// rename + fsync(directory): a crash at any point leaves either the old file or the new one.
// A file that fails any check is moved aside with a timestamped name (never overwritten) and
// the estimators start from the configuration's defaults.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/daemon/learned_state.hpp"
#include "tcestd/daemon/learned_state_status.hpp"
#include "tcestd/estimators/pipeline.hpp"

namespace tcestd::daemon {

/// Where a save failed: the system call and its errno, or one of the two refusals below.
struct SaveError {
  const char* step = nullptr;
  int err = 0;
};
/// The steps of a save refused because something other than a regular file holds the
/// temporary file's name (`err` EEXIST): never followed, never removed, the old file kept.
inline constexpr char kSaveStepTmpLink[] =
    "open (a symbolic link holds the temporary file's name, never followed: remove it)";
inline constexpr char kSaveStepTmpNotFile[] =
    "open (a folder, device, fifo or socket holds the temporary file's name: remove it)";
/// The atomic write of encoded bytes: `tmp`, write, fsync, rename over `path`, fsync `dir`.
/// `tmp` is created exclusively (O_CREAT|O_EXCL|O_NOFOLLOW, mode 0600): a regular file left
/// there by a crash is unlinked first; a symbolic link or anything else that is not a
/// regular file fails the save with kSaveStepTmpLink or kSaveStepTmpNotFile. Allocates
/// nothing (the live daemon's writer thread runs it). On failure the old file at `path` is
/// unchanged and a `tmp` this call created removed.
/// `owner`, when given, is who the new file belongs to (fchown before the rename): `tcestd
/// state` run by root keeps a file the daemon's user can read.
struct FileOwner {
  unsigned uid = 0, gid = 0;
};
bool write_learned_state_file(const char* path, const char* tmp, const char* dir,
                              const std::uint8_t* bytes, std::size_t n, SaveError& e,
                              const FileOwner* owner = nullptr);
/// One line for the log: the file concerned (`tmp`, `path` or `dir`), the step, the error.
std::string save_error_message(const SaveError& e, const std::string& path, const std::string& tmp,
                               const std::string& dir);

/// Atomic save: `path`.tmp, write, fsync, rename over `path`, fsync the directory.
bool save_learned_state(const std::string& path, const est::PipelineLearnedState& s,
                        const LearnedStateIdentity& id, std::uint64_t sequence, std::string& error,
                        const LearnedStateProvenance& prov = {});
/// Atomic save of encoded bytes (as above).
bool save_learned_state_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes,
                              std::string& error);

/// Whether `dir` may hold learned state: "" when it may, else one line naming it and what is
/// expected. It must be a folder (a symbolic link to one is followed: systemd's
/// DynamicUser= makes StateDirectory= such a link; the folder it reaches is what is checked),
/// owned by this user or root, writable by this user, and neither group- nor world-writable
/// (mode & 022, a sticky 1777 /tmp included): in a folder others may write, another user can
/// plant links at the file's names between two saves, so it is refused as ssh's StrictModes
/// and chrony refuse theirs. The ancestors of `dir` are not checked.
std::string check_state_dir(const std::string& dir);

/// Whether `path` may be the learned-state file (`tcestd replay --state`), checked before
/// anything runs: "" when it may, else one line naming it and what is expected. It must be a
/// regular file or not exist yet, never a symbolic link (a save replaces the link itself and
/// leaves its target behind, so the next load would read a different file), a folder, a
/// device, a fifo or a socket; and its folder must pass check_state_dir(), so that a save
/// at the end of a replay cannot fail for want of a folder.
std::string check_state_path(const std::string& path);

/// An exclusive flock(2) on a state folder, held by `tcestd run` for as long as it runs and
/// by `tcestd state reset` / `import` while they write: a file is changed by one of them at
/// a time, and a reset refuses while the daemon runs (docs/files.md, "Learned state
/// commands"). The kernel drops the lock when its holder exits, SIGKILL included.
class StateDirLock {
 public:
  StateDirLock() = default;
  ~StateDirLock();
  StateDirLock(const StateDirLock&) = delete;
  StateDirLock& operator=(const StateDirLock&) = delete;
  /// Takes the lock without waiting: "" on success; "held" when another process holds it;
  /// else the folder and the error.
  std::string acquire(const std::string& dir);

 private:
  int fd_ = -1;
};
inline constexpr char kStateDirLockHeld[] = "held";

struct LoadedLearnedState {
  LearnedStateStatus status = LearnedStateStatus::kNone;
  std::string message;   ///< for the log: what was found and done
  std::string moved_to;  ///< where a bad file went
  est::PipelineLearnedState state;
  std::uint64_t sequence = 0;
};
/// Load `path`; a file that fails a check is renamed to `path`.bad-YYYYMMDDTHHMMSSZ[-k].
/// `accept` runs the estimators' own check (axis, finite, positive definite); a rejected
/// state is moved aside as well. Only a regular file is read or moved: a symbolic link, a
/// folder, a device, a fifo or a socket at `path` is left where it is (kDefaulted, which
/// the callers never save over).
LoadedLearnedState load_learned_state(const std::string& path, const LearnedStateIdentity& id,
                                      bool (*accept)(const est::PipelineLearnedState&,
                                                     void*) = nullptr,
                                      void* accept_ctx = nullptr);

}  // namespace tcestd::daemon
