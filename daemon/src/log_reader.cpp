#include "tcestd/daemon/log_reader.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "tcestd/can/candump_log.hpp"
#include "tcestd/daemon/output_file.hpp"

namespace tcestd::daemon {

int read_log(const LogReadOptions& opt, LogReadCounts& r, std::string& error,
             const DataFrameHandler& on_data_frame) {
  // "-" is standard input (a pipe from candump or xzcat); otherwise a regular file or a pipe.
  const bool from_stdin = opt.path == "-";
  const int fd = from_stdin ? STDIN_FILENO : ::open(opt.path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = opt.path + ": cannot read: " + std::strerror(errno);
    return 1;
  }
  struct FdCloser {
    int fd;
    bool own;
    ~FdCloser() {
      if (own) ::close(fd);
    }
  } closer{fd, !from_stdin};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    error = opt.path + ": cannot read: " + std::strerror(errno);
    return 1;
  }
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    error = (from_stdin ? std::string("standard input") : opt.path) + ": " +
            file_kind(st.st_mode) + ", expected a candump log (a regular file, or a pipe)";
    return 1;
  }
  const std::int64_t total_bytes = S_ISREG(st.st_mode) ? st.st_size : 0;

  constexpr std::size_t kChunk = 1 << 20;
  std::vector<char> buf(kChunk);
  std::size_t have = 0;
  std::int64_t consumed = 0;
  bool eof = false;
  can::LogRecord rec;
  auto last_progress = std::chrono::steady_clock::now();
  const auto start = last_progress;
  int rc = 0;

  auto handle_line = [&](std::string_view line) -> bool {
    ++r.lines;
    const can::LineResult res = can::parse_log_line(line, rec);
    if (res.status == can::LineStatus::kSkip) {
      ++r.skipped_lines;
      return true;
    }
    if (res.status == can::LineStatus::kError) {
      std::string msg = fmt::format("{}:{}:{}: {}", opt.path, r.lines, res.column, res.reason);
      ++r.bad_lines;
      if (!opt.skip_bad_lines) {
        error = std::move(msg);
        return false;
      }
      if (r.first_bad.size() < 5) r.first_bad.push_back(std::move(msg));
      return true;
    }
    if (r.frames == 0) r.first_ns = rec.time_ns;
    ++r.frames;
    r.last_ns = rec.time_ns;
    bool ours = false;
    const std::string_view iface(rec.iface);
    for (const std::string& i : opt.interfaces) ours |= (i == iface);
    if (!ours) {
      ++r.other_interface;
    } else if (rec.frame.kind == can::FrameKind::kError) {
      ++r.error_frames;
    } else if (rec.frame.kind == can::FrameKind::kRemote) {
      ++r.remote_frames;
    } else {
      on_data_frame(rec.frame, rec.time_ns);
    }
    return true;
  };

  while (rc == 0) {
    if (!eof && have < buf.size()) {
      const ssize_t n = ::read(fd, buf.data() + have, buf.size() - have);
      if (n < 0) {
        if (errno == EINTR) continue;
        error = opt.path + ": read error: " + std::strerror(errno);
        rc = 1;
        break;
      }
      if (n == 0) eof = true;
      have += static_cast<std::size_t>(n);
    }
    std::size_t pos = 0;
    while (pos < have) {
      const void* nl = std::memchr(buf.data() + pos, '\n', have - pos);
      if (!nl) break;
      const auto end = static_cast<std::size_t>(static_cast<const char*>(nl) - buf.data());
      if (!handle_line(std::string_view(buf.data() + pos, end - pos))) {
        rc = 1;
        break;
      }
      pos = end + 1;
    }
    if (rc != 0) break;
    if (eof && pos < have) {  // last line without a newline
      if (!handle_line(std::string_view(buf.data() + pos, have - pos))) rc = 1;
      pos = have;
    }
    if (pos == 0 && have == buf.size()) {
      error = fmt::format("{}:{}: line longer than {} bytes", opt.path, r.lines + 1, kChunk);
      rc = 1;
      break;
    }
    consumed += static_cast<std::int64_t>(pos);
    std::memmove(buf.data(), buf.data() + pos, have - pos);
    have -= pos;
    if (eof && have == 0) break;

    if (opt.progress) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_progress > std::chrono::milliseconds(200)) {
        last_progress = now;
        const double pct = total_bytes > 0 ? 100.0 * double(consumed) / double(total_bytes) : 0.0;
        std::fprintf(stderr, "\r  reading %5.1f %%  %llu frames  %.1f s of log", pct,
                     static_cast<unsigned long long>(r.frames),
                     double(r.last_ns - r.first_ns) * 1e-9);
        std::fflush(stderr);
      }
    }
  }
  if (opt.progress && std::chrono::steady_clock::now() - start > std::chrono::milliseconds(200))
    std::fprintf(stderr, "\r%60s\r", "");
  // A file without one frame line is not a candump log (random bytes, a CSV, the wrong file):
  // replaying it would "succeed" with nothing estimated.
  if (rc == 0 && r.frames == 0) {
    error = r.lines == 0
                ? opt.path + ": empty, expected a candump log"
                : fmt::format("{}: no CAN frame in {} lines, expected a candump log (lines like "
                              "'(1700000000.000000) can0 123#11223344')",
                              opt.path, r.lines);
    rc = 1;
  }
  return rc;
}

}  // namespace tcestd::daemon
