#include "tcestd/daemon/output_file.hpp"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace tcestd::daemon {
namespace {

// The temporaries pending at any moment, in fixed storage that a signal handler may read:
// a slot's paths are written while its `used` flag is 0 and the flag is set last.
constexpr int kSlots = 8;
struct PendingSlot {
  volatile sig_atomic_t used = 0;
  char tmp[PATH_MAX] = {};
  char name[PATH_MAX] = {};  ///< the output as the user named it
};
PendingSlot g_slots[kSlots];

bool copy_bounded(char* dst, const std::string& s) {
  if (s.size() + 1 > PATH_MAX) return false;
  std::memcpy(dst, s.c_str(), s.size() + 1);
  return true;
}

int claim_slot(const std::string& tmp, const std::string& name) {
  for (int k = 0; k < kSlots; ++k) {
    if (g_slots[k].used) continue;
    if (!copy_bounded(g_slots[k].tmp, tmp) || !copy_bounded(g_slots[k].name, name)) return -1;
    std::atomic_signal_fence(std::memory_order_seq_cst);
    g_slots[k].used = 1;
    return k;
  }
  return -1;
}

// The signals that end replay and calibrate, blocked while a slot changes hands so that the
// handler never sees a file renamed but still listed, or listed but already gone.
sigset_t interrupt_signals() {
  sigset_t s;
  sigemptyset(&s);
  sigaddset(&s, SIGINT);
  sigaddset(&s, SIGTERM);
  sigaddset(&s, SIGHUP);
  sigaddset(&s, SIGPIPE);
  return s;
}

class SignalsBlocked {
 public:
  SignalsBlocked() {
    const sigset_t s = interrupt_signals();
    sigprocmask(SIG_BLOCK, &s, &old_);
  }
  ~SignalsBlocked() { sigprocmask(SIG_SETMASK, &old_, nullptr); }

 private:
  sigset_t old_;
};

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string real_dir(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(dir_of(path).c_str(), buf) == nullptr) return {};
  return buf;
}

mode_t current_umask() {
  const mode_t m = ::umask(0);
  ::umask(m);
  return m;
}

void fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Async-signal-safe output of a few strings to standard error.
void say(const char* s) {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

extern "C" void on_interrupt(int sig) {
  const char* name = sig == SIGINT    ? "SIGINT"
                     : sig == SIGTERM ? "SIGTERM"
                     : sig == SIGHUP  ? "SIGHUP"
                                      : "SIGPIPE";
  say("tcestd: interrupted by ");
  say(name);
  bool any = false;
  for (PendingSlot& s : g_slots) {
    if (!s.used) continue;
    ::unlink(s.tmp);
    say(any ? ", " : ": ");
    say(s.name);
    any = true;
  }
  say(any ? " not written (files already there are left as they were)\n" : "\n");
  ::_exit(128 + sig);
}

}  // namespace

const char* file_kind(mode_t m) {
  if (S_ISREG(m)) return "a regular file";
  if (S_ISDIR(m)) return "a folder";
  if (S_ISLNK(m)) return "a symbolic link";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a fifo";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

OutputFile::~OutputFile() {
  discard();
}

bool OutputFile::open(const std::string& path, std::string& error, std::size_t buffer_bytes) {
  discard();
  path_ = path;
  write_errno_ = 0;
  if (path == "-") {
    is_stdout_ = true;
    f_ = stdout;
    return true;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
      // Nothing to lose: written in place.
      f_ = std::fopen(path.c_str(), "w");
      if (f_ == nullptr) {
        error = path + ": cannot write: " + std::strerror(errno);
        return false;
      }
    } else if (!S_ISREG(st.st_mode)) {
      error = path + ": " + file_kind(st.st_mode) + ", expected a regular file to write";
      return false;
    } else {
      // A file its owner made read-only is not replaced behind their back through the
      // folder's write permission.
      if (::access(path.c_str(), W_OK) != 0) {
        error = path + ": cannot write: " + std::strerror(errno);
        return false;
      }
      char buf[PATH_MAX];
      if (::realpath(path.c_str(), buf) == nullptr) {
        error = path + ": cannot resolve: " + std::strerror(errno);
        return false;
      }
      final_ = buf;
    }
  } else if (errno == ENOENT) {
    struct stat lst {};
    if (::lstat(path.c_str(), &lst) == 0) {
      error = path + ": a symbolic link to nothing, expected a regular file to write";
      return false;
    }
    const std::string dir = real_dir(path);
    if (dir.empty()) {
      error = path + ": cannot write: folder " + dir_of(path) + ": " + std::strerror(errno);
      return false;
    }
    final_ = (dir == "/" ? "" : dir) + "/" + base_of(path);
  } else {
    error = path + ": cannot write: " + std::strerror(errno);
    return false;
  }
  if (!final_.empty()) {
    // The temporary is a hidden name beside the file: same file system, so rename() is
    // atomic, and a name no one else chooses.
    std::string tmpl = dir_of(final_) + "/." + base_of(final_) + ".tcestd-XXXXXX";
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    const mode_t mode =
        ::stat(final_.c_str(), &st) == 0 ? (st.st_mode & 07777) : (0666 & ~current_umask());
    int fd = -1;
    {
      SignalsBlocked blocked;
      fd = ::mkostemp(name.data(), O_CLOEXEC);
      if (fd >= 0) {
        tmp_ = name.data();
        slot_ = claim_slot(tmp_, path_);
      }
    }
    if (fd < 0) {
      error = path + ": cannot write (temporary file in " + dir_of(final_) +
              "): " + std::strerror(errno);
      final_.clear();
      return false;
    }
    ::fchmod(fd, mode);
    f_ = ::fdopen(fd, "w");
    if (f_ == nullptr) {
      error = path + ": cannot write: " + std::strerror(errno);
      ::close(fd);
      discard();
      return false;
    }
  }
  if (!is_stdout_ && buffer_bytes > 0) {
    buf_.resize(buffer_bytes);
    std::setvbuf(f_, buf_.data(), _IOFBF, buf_.size());
  }
  return true;
}

bool OutputFile::commit_all(const std::vector<OutputFile*>& files, std::string& error) {
  bool ok = true;
  for (OutputFile* f : files)
    if (ok && !f->finish(error)) ok = false;
  if (ok) {
    SignalsBlocked blocked;
    for (OutputFile* f : files)
      if (ok && !f->place(error)) ok = false;
    if (!ok) {
      // A rename that fails (it hardly can, beside its file) leaves the rest unplaced.
      for (OutputFile* f : files) f->discard();
    }
  }
  if (!ok)
    for (OutputFile* f : files) f->discard();
  return ok;
}

bool OutputFile::finish(std::string& error) {
  if (f_ == nullptr) {
    error = path_ + ": not open";
    return false;
  }
  const char* name = is_stdout_ ? "standard output" : path_.c_str();
  int err = write_errno_;
  if (std::fflush(f_) != 0 && err == 0) err = errno;
  if (err == 0 && std::ferror(f_)) err = EIO;
  if (err == 0 && !tmp_.empty() && ::fsync(fileno(f_)) != 0) err = errno;
  if (is_stdout_) {
    f_ = nullptr;
  } else {
    if (std::fclose(f_) != 0 && err == 0) err = errno;
    f_ = nullptr;
  }
  if (err != 0) {
    error = std::string(name) + ": write error: " + std::strerror(err);
    discard();
    return false;
  }
  return true;
}

bool OutputFile::place(std::string& error) {
  if (tmp_.empty()) return true;  // written in place
  SignalsBlocked blocked;
  const bool ok = ::rename(tmp_.c_str(), final_.c_str()) == 0;
  if (!ok) {
    error = path_ + ": cannot put in place (rename): " + std::strerror(errno);
    ::unlink(tmp_.c_str());
  }
  if (slot_ >= 0) g_slots[slot_].used = 0;
  slot_ = -1;
  tmp_.clear();
  if (ok) fsync_dir(dir_of(final_));
  return ok;
}

void OutputFile::discard() {
  if (f_ != nullptr && !is_stdout_) std::fclose(f_);
  f_ = nullptr;
  is_stdout_ = false;
  if (!tmp_.empty()) {
    SignalsBlocked blocked;
    ::unlink(tmp_.c_str());
    if (slot_ >= 0) g_slots[slot_].used = 0;
  }
  slot_ = -1;
  tmp_.clear();
  final_.clear();
}

std::string check_distinct_files(const std::vector<NamedPath>& inputs,
                                 const std::vector<NamedPath>& outputs) {
  struct Key {
    bool exists = false;
    bool device = false;
    dev_t dev = 0;
    ino_t ino = 0;
    std::string resolved;  ///< for names not taken yet
  };
  auto key_of = [](const std::string& path, int std_fd) {
    Key k;
    struct stat st {};
    if (path == "-") {
      // The file behind the stream: a pipe or a terminal is nobody's file.
      if (::fstat(std_fd, &st) == 0 && S_ISREG(st.st_mode)) {
        k.exists = true;
        k.dev = st.st_dev;
        k.ino = st.st_ino;
      } else {
        k.device = true;
        k.resolved = std_fd == STDIN_FILENO ? "-in" : "-out";
      }
      return k;
    }
    if (::stat(path.c_str(), &st) == 0) {
      k.exists = true;
      k.device = S_ISCHR(st.st_mode);
      k.dev = st.st_dev;
      k.ino = st.st_ino;
    } else {
      const std::string dir = real_dir(path);
      k.resolved = (dir.empty() ? dir_of(path) : dir) + "/" + base_of(path);
    }
    return k;
  };
  auto same = [](const Key& a, const Key& b) {
    if (a.exists != b.exists) return false;
    if (a.device || b.device)
      return a.device && b.device && a.resolved == b.resolved && a.resolved == "-out";
    return a.exists ? (a.dev == b.dev && a.ino == b.ino) : a.resolved == b.resolved;
  };
  auto name = [](const NamedPath& p) {
    return p.what.rfind("--", 0) == 0 || p.what.rfind("-o", 0) == 0 ? p.what + " " + p.path
                                                                    : p.what + " (" + p.path + ")";
  };
  std::vector<Key> in_keys, out_keys;
  for (const NamedPath& p : inputs) in_keys.push_back(key_of(p.path, STDIN_FILENO));
  for (const NamedPath& p : outputs) out_keys.push_back(key_of(p.path, STDOUT_FILENO));
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    // Character devices may repeat; standard output twice (--out - --csv -) may not.
    if (out_keys[o].device && out_keys[o].resolved != "-out") continue;
    for (std::size_t i = 0; i < inputs.size(); ++i)
      if (same(out_keys[o], in_keys[i]))
        return name(outputs[o]) + " is the same file as " + name(inputs[i]) +
               ": an output must not replace an input";
    for (std::size_t p = 0; p < o; ++p)
      if (same(out_keys[o], out_keys[p]))
        return name(outputs[o]) + " is the same file as " + name(outputs[p]) +
               ": each output needs its own file";
  }
  return {};
}

void remove_outputs_on_interrupt() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  // The handler ends the process: block the other interrupts while it runs.
  sa.sa_mask = interrupt_signals();
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::sigaction(sig, &sa, nullptr);
  ::signal(SIGXFSZ, SIG_IGN);
}

}  // namespace tcestd::daemon
