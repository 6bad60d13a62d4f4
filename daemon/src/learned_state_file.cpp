#include "tcestd/daemon/learned_state_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "tcestd/daemon/output_file.hpp"

namespace tcestd::daemon {
namespace {

bool write_all(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

bool fsync_dir(const char* dir) {
  const int fd = ::open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

// Creates the temporary file and never opens an existing one: O_EXCL and O_NOFOLLOW make a
// link planted at its name (a symbolic link, or a hard link to another file) fail the open
// instead of sending the write to the link's target. A regular file there is a crashed
// save's leftover: unlink(2) removes that name only, never a target, and the exclusive open
// runs once more. Anything else is not ours to remove. Allocates nothing (the live writer
// thread calls it).
int open_temporary(const char* tmp, SaveError& e) {
  constexpr int kFlags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(tmp, kFlags, 0600);
    if (fd >= 0) return fd;
    if (errno != EEXIST && errno != ELOOP) break;
    struct stat st {};
    if (::lstat(tmp, &st) != 0) {
      if (errno == ENOENT) continue;  // gone in between: create it again
      e = SaveError{"lstat", errno};
      return -1;
    }
    if (S_ISLNK(st.st_mode)) {
      e = SaveError{kSaveStepTmpLink, EEXIST};
      return -1;
    }
    if (!S_ISREG(st.st_mode)) {
      e = SaveError{kSaveStepTmpNotFile, EEXIST};
      return -1;
    }
    if (attempt == 1) {  // a file again, after removing one: another process is saving
      errno = EEXIST;
      break;
    }
    if (::unlink(tmp) != 0 && errno != ENOENT) {
      e = SaveError{"unlink", errno};
      return -1;
    }
  }
  e = SaveError{"open", errno};
  return -1;
}

// path.bad-YYYYMMDDTHHMMSSZ, with -1, -2... if that exists: a bad file is never overwritten.
std::string move_aside(const std::string& path, std::string& error) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  const std::string base = path + ".bad-" + stamp;
  for (int k = 0; k < 1000; ++k) {
    const std::string to = k == 0 ? base : base + "-" + std::to_string(k);
    struct stat st {};
    if (::lstat(to.c_str(), &st) == 0) continue;
    if (::rename(path.c_str(), to.c_str()) != 0) {
      error = std::strerror(errno);
      return {};
    }
    fsync_dir(dir_of(path).c_str());
    return to;
  }
  error = "no free name to move it aside";
  return {};
}

std::string octal_mode(mode_t m) {
  char b[8];
  std::snprintf(b, sizeof b, "%04o", static_cast<unsigned>(m & 07777));
  return b;
}

}  // namespace

std::string check_state_dir(const std::string& dir) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    const int err = errno;
    return dir + ": " + std::strerror(err) +
           (err == ENOENT ? ": a learned-state folder must exist (create it, mode 0700)" : "");
  }
  if (!S_ISDIR(st.st_mode))
    return dir + ": " + file_kind(st.st_mode) + ", not a folder: learned state needs a folder";
  if ((st.st_mode & 022) != 0)
    return dir + ": group- or world-writable (mode " + octal_mode(st.st_mode) +
           "): a learned-state folder must be writable by its owner only; chmod go-w " + dir +
           " or choose another folder";
  const uid_t me = ::geteuid();
  if (st.st_uid != me && st.st_uid != 0)
    return dir + ": owned by uid " + std::to_string(st.st_uid) + ", neither this user (uid " +
           std::to_string(me) + ") nor root: a learned-state folder must be its user's own";
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    return dir + ": not writable by this user (" + std::strerror(errno) +
           "): learned state is saved there";
  return {};
}

std::string check_state_path(const std::string& path) {
  if (path.empty()) return "an empty learned-state path";
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      return path + ": " + file_kind(st.st_mode) +
             ": a learned-state file must be a regular file or a path that does not exist yet";
  } else if (errno != ENOENT && errno != ENOTDIR) {  // ENOTDIR: its folder is checked below
    return path + ": " + std::strerror(errno);
  }
  // A link or anything but a leftover regular file at the temporary's name would make every
  // save fail: refused here rather than at the end of the replay.
  const std::string tmp = path + ".tmp";
  if (::lstat(tmp.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    return tmp + ": " + file_kind(st.st_mode) +
           " holds the learned state's temporary name (never followed): remove it";
  return check_state_dir(dir_of(path));
}

bool write_learned_state_file(const char* path, const char* tmp, const char* dir,
                              const std::uint8_t* bytes, std::size_t n, SaveError& e,
                              const FileOwner* owner) {
  e = SaveError{};
  const int fd = open_temporary(tmp, e);
  if (fd < 0) return false;
  if (owner && ::fchown(fd, owner->uid, owner->gid) != 0) {
    e = SaveError{"fchown", errno};
    ::close(fd);
    ::unlink(tmp);
    return false;
  }
  // The fsync comes before the rename: without it, ext4 may commit the rename before the data
  // (docs/friction.md, "Learned state").
  if (!write_all(fd, bytes, n)) {
    e = SaveError{"write", errno};
  } else if (::fsync(fd) != 0) {
    e = SaveError{"fsync", errno};
  }
  if (e.step) {
    ::close(fd);
    ::unlink(tmp);
    return false;
  }
  if (::close(fd) != 0) {
    e = SaveError{"close", errno};
  } else if (::rename(tmp, path) != 0) {
    e = SaveError{"rename", errno};
  }
  if (e.step) {
    ::unlink(tmp);  // the old file is untouched: rename is the only step that replaces it
    return false;
  }
  if (!fsync_dir(dir)) {  // the rename itself is durable only after this
    e = SaveError{"fsync(directory)", errno};
    return false;
  }
  return true;
}

bool save_learned_state(const std::string& path, const est::PipelineLearnedState& s,
                        const LearnedStateIdentity& id, std::uint64_t sequence, std::string& error,
                        const LearnedStateProvenance& prov) {
  const std::vector<std::uint8_t> bytes = encode_learned_state(s, id, sequence, prov);
  return save_learned_state_bytes(path, bytes, error);
}

bool save_learned_state_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes,
                              std::string& error) {
  if (bytes.empty()) {
    error = path + ": state does not fit its layout";
    return false;
  }
  const std::string tmp = path + ".tmp";
  const std::string dir = dir_of(path);
  SaveError e;
  if (!write_learned_state_file(path.c_str(), tmp.c_str(), dir.c_str(), bytes.data(), bytes.size(),
                                e)) {
    error = save_error_message(e, path, tmp, dir);
    return false;
  }
  return true;
}

std::string save_error_message(const SaveError& e, const std::string& path, const std::string& tmp,
                               const std::string& dir) {
  const char* step = e.step ? e.step : "?";
  if (std::strcmp(step, kSaveStepTmpLink) == 0 || std::strcmp(step, kSaveStepTmpNotFile) == 0)
    return tmp + ": " + step;
  const std::string& what = std::strcmp(step, "rename") == 0             ? path
                            : std::strcmp(step, "fsync(directory)") == 0 ? dir
                                                                         : tmp;
  return what + ": " + step + ": " + std::strerror(e.err);
}

StateDirLock::~StateDirLock() {
  if (fd_ >= 0) ::close(fd_);
}

std::string StateDirLock::acquire(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return dir + ": " + std::strerror(errno);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    return err == EWOULDBLOCK ? kStateDirLockHeld : dir + ": flock: " + std::strerror(err);
  }
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  return {};
}

LoadedLearnedState load_learned_state(const std::string& path, const LearnedStateIdentity& id,
                                      bool (*accept)(const est::PipelineLearnedState&, void*),
                                      void* accept_ctx) {
  LoadedLearnedState out;
  // Only a regular file is opened (opening a device can act on it); O_NOFOLLOW, O_NONBLOCK
  // and the fstat cover a name replaced between the lstat and the open: a link is not
  // followed, a fifo does not block, and what opened is checked again.
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    out.status = LearnedStateStatus::kDefaulted;
    out.message = path + ": " + file_kind(st.st_mode) +
                  ", not a learned-state file: left in place, using defaults";
    return out;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) {
      out.message = path + ": no learned state, starting from the configuration's defaults";
      return out;
    }
    const int err = errno;
    out.status = LearnedStateStatus::kDefaulted;
    if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
      out.message = path + ": " + file_kind(st.st_mode) +
                    ", not a learned-state file: left in place, using defaults";
      return out;
    }
    out.message = path + ": cannot read (" + std::strerror(err) + "), using defaults";
    return out;
  }
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    out.status = LearnedStateStatus::kDefaulted;
    out.message = path + ": " + file_kind(st.st_mode) +
                  ", not a learned-state file: left in place, using defaults";
    return out;
  }
  std::vector<std::uint8_t> bytes;
  std::uint8_t buf[4096];
  bool read_ok = true;
  for (;;) {
    const ssize_t r = ::read(fd, buf, sizeof buf);
    if (r < 0) {
      if (errno == EINTR) continue;
      read_ok = false;
      break;
    }
    if (r == 0) break;
    bytes.insert(bytes.end(), buf, buf + r);
    if (bytes.size() > (1u << 20)) break;  // far larger than any valid file: corrupt
  }
  ::close(fd);
  if (!read_ok) {
    out.status = LearnedStateStatus::kDefaulted;
    out.message = path + ": read error, using defaults";
    return out;
  }
  DecodedLearnedState d = decode_learned_state(bytes.data(), bytes.size(), id);
  if (d.ok && accept && !accept(d.state, accept_ctx)) {
    d.ok = false;
    d.why = "rejected by the estimators (axis, non-finite value or R not positive definite)";
  }
  if (d.ok) {
    out.status = LearnedStateStatus::kRestored;
    out.state = d.state;
    out.sequence = d.sequence;
    out.message = path + ": learned state restored (sequence " + std::to_string(d.sequence) + ")";
    return out;
  }
  std::string err;
  out.moved_to = move_aside(path, err);
  out.status = LearnedStateStatus::kMovedAside;
  out.message = path + ": " + d.why + "; " +
                (out.moved_to.empty() ? "could not move it aside (" + err + ")"
                                      : "moved aside to " + out.moved_to) +
                ", using defaults";
  if (out.moved_to.empty()) out.status = LearnedStateStatus::kDefaulted;
  return out;
}

}  // namespace tcestd::daemon
