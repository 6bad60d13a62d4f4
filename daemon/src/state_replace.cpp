// The checked replacement of a learned-state file by `tcestd state reset` and `import`:
// under the state folder's lock, the old file kept aside first, the daemon's atomic write.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "state_subcommands.hpp"
#include "tcestd/daemon/output_file.hpp"

namespace tcestd::daemon::state_cli {

// A name for the old file beside it that nothing has: FILE.WHAT-YYYYMMDDTHHMMSSZ[-k]. A hard
// link, so the file keeps its name until it is replaced (link(2) never overwrites).
std::string keep_aside(const std::string& path, const char* what, std::string& error) {
  char stamp[32];
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  const std::string base = path + "." + what + "-" + stamp;
  for (int k = 0; k < 1000; ++k) {
    const std::string to = k == 0 ? base : base + "-" + std::to_string(k);
    if (::link(path.c_str(), to.c_str()) == 0) return to;
    if (errno != EEXIST) {
      error = "cannot keep " + path + " aside as " + to + ": " + std::strerror(errno);
      return {};
    }
  }
  error = "no free name to keep " + path + " aside";
  return {};
}

// What reset and import check before they write: the file a regular one or absent, its
// folder a folder nobody else may write, and the folder's lock.
int prepare_write(const Args& a, const std::string& path, StateDirLock& lock, bool& exists,
                  FileOwner& owner, bool& chown_needed) {
  const std::string dir = dir_of(path);
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    log::error("{}: {}", dir, std::strerror(errno));
    return kFailed;
  }
  if (!S_ISDIR(st.st_mode)) {
    log::error("{}: {}, not a folder", dir, file_kind(st.st_mode));
    return kFailed;
  }
  if ((st.st_mode & 022) != 0) {
    log::error(
        "{}: group- or world-writable: a learned-state folder must be writable by its owner "
        "only (docs/live.md)",
        dir);
    return kFailed;
  }
  owner = FileOwner{st.st_uid, st.st_gid};
  exists = false;
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) {
      log::error("{}: {}: a learned-state file must be a regular file", path,
                 file_kind(st.st_mode));
      return kFailed;
    }
    exists = true;
    owner = FileOwner{st.st_uid, st.st_gid};
  } else if (errno != ENOENT) {
    log::error("{}: {}", path, std::strerror(errno));
    return kFailed;
  }
  // Root writes for the daemon's user: the new file keeps the old one's owner (or the
  // folder's), so that a DynamicUser= daemon can read it.
  chown_needed = ::geteuid() == 0;
  const std::string held = lock.acquire(dir);
  if (held == kStateDirLockHeld) {
    std::string how = a.instance.empty()
                          ? std::string("stop it first")
                          : "stop it first (systemctl stop tcestd@" + a.instance + ")";
    log::error(
        "{}: refused: a running tcestd holds this state folder's lock (tcestd run on it); {}, "
        "then run this again: the daemon loads the file when it starts. Nothing was changed.",
        dir, how);
    return kFailed;
  }
  if (!held.empty()) {
    log::error("{}", held);
    return kFailed;
  }
  return kOk;
}

int write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes,
                const FileOwner& owner, bool chown_needed) {
  const std::string tmp = path + ".tmp";
  const std::string dir = dir_of(path);
  SaveError e;
  if (!write_learned_state_file(path.c_str(), tmp.c_str(), dir.c_str(), bytes.data(), bytes.size(),
                                e, chown_needed ? &owner : nullptr)) {
    log::error("{}; {} is as it was", save_error_message(e, path, tmp, dir), path);
    return kFailed;
  }
  return kOk;
}

}  // namespace tcestd::daemon::state_cli
