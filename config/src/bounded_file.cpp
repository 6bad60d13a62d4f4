#include "tcestd/config/bounded_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <new>

namespace tcestd::config {
namespace {

// Closes the descriptor on every path out of read_regular_file.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISCHR(mode)) return "is a character device";
  if (S_ISBLK(mode)) return "is a block device";
  if (S_ISFIFO(mode)) return "is a fifo";
  if (S_ISSOCK(mode)) return "is a socket";
  return "is not a regular file";
}

FileText failed(FileText::Outcome outcome, std::string why) {
  FileText f;
  f.outcome = outcome;
  f.why = std::move(why);
  return f;
}

}  // namespace

std::string format_byte_limit(std::size_t bytes) {
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  return std::to_string(bytes) + " bytes";
}

FileText read_regular_file(const std::string& path, std::size_t max_bytes) {
  using Outcome = FileText::Outcome;
  try {
    // O_NONBLOCK: opening a fifo for reading would otherwise wait for a writer; it changes
    // nothing for a regular file.
    const Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK));
    if (fd.get() < 0) return failed(Outcome::kCannotOpen, std::strerror(errno));
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0) return failed(Outcome::kCannotRead, std::strerror(errno));
    if (!S_ISREG(st.st_mode))
      return failed(Outcome::kNotRegular,
                    std::string(kind_of(st.st_mode)) + ", expected a regular file");
    const std::string limit = format_byte_limit(max_bytes);
    if (st.st_size < 0 || static_cast<std::uintmax_t>(st.st_size) > max_bytes)
      return failed(Outcome::kTooLarge,
                    "is " + std::to_string(st.st_size) + " bytes, above the " + limit + " limit");
    FileText f;
    f.text.reserve(static_cast<std::size_t>(st.st_size));
    // st_size is a hint only: files of /proc report 0, and a file may grow while it is read.
    char buffer[65536];
    while (true) {
      const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
      if (n < 0) {
        if (errno == EINTR) continue;
        return failed(Outcome::kCannotRead, std::strerror(errno));
      }
      if (n == 0) break;
      if (static_cast<std::size_t>(n) > max_bytes - f.text.size())
        return failed(Outcome::kTooLarge, "grows beyond the " + limit + " limit while being read");
      f.text.append(buffer, static_cast<std::size_t>(n));
    }
    f.outcome = Outcome::kRead;
    return f;
  } catch (const std::bad_alloc&) {
    FileText f;
    f.outcome = Outcome::kCannotRead;
    f.why = "out of memory";  // short enough for the string's own buffer: allocates nothing
    return f;
  }
}

}  // namespace tcestd::config
