#include "tcestd/daemon/log_reader.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "tcestd/can/asc_log.hpp"
#include "tcestd/can/blf_log.hpp"
#include "tcestd/can/candump_log.hpp"
#include "tcestd/daemon/output_file.hpp"

namespace tcestd::daemon {

std::string ChannelMap::interface_of(std::uint16_t channel) const {
  for (const auto& [n, name] : names)
    if (n == channel) return name;
  return fmt::format("can{}", channel - 1);
}

std::string parse_channel_map(std::string_view text, ChannelMap& map) {
  map.names.clear();
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    const std::size_t eq = item.find('=');
    const std::string_view num = item.substr(0, eq == std::string_view::npos ? 0 : eq);
    unsigned long ch = 0;
    bool digits = !num.empty() && num.size() <= 5;
    for (char c : num) {
      digits &= c >= '0' && c <= '9';
      ch = ch * 10 + static_cast<unsigned long>(c - '0');
    }
    if (eq == std::string_view::npos || !digits || ch < 1 || ch > 65535)
      return fmt::format(
          "--channel-map: expected CHANNEL=INTERFACE with a channel 1-65535, "
          "got '{}'",
          item);
    const std::string_view name = item.substr(eq + 1);
    if (name.empty() || name.size() > 15)
      return fmt::format("--channel-map: expected an interface name of 1-15 characters in '{}'",
                         item);
    for (const auto& [n, other] : map.names)
      if (n == ch) return fmt::format("--channel-map: channel {} named twice", ch);
    map.names.emplace_back(static_cast<std::uint16_t>(ch), std::string(name));
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  if (map.names.empty()) return "--channel-map: expected CHANNEL=INTERFACE[,CHANNEL=INTERFACE...]";
  return "";
}

namespace {

// A date and time as the file writes it, local time, as an instant (mktime: the TZ zone).
bool local_time_ns(int year, int month, int day, int hour, int minute, int second, std::int64_t ns,
                   std::int64_t& out) {
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = second;
  tm.tm_isdst = -1;
  errno = 0;
  const std::time_t t = std::mktime(&tm);
  if (t == static_cast<std::time_t>(-1) && errno != 0) return false;
  out = static_cast<std::int64_t>(t) * 1'000'000'000 + ns;
  return true;
}

// The frames of every format on their way to the handler: counted, filtered by interface
// and kind; and the bad records, counted, kept for the summary or stopping the read.
class FrameCounter {
 public:
  FrameCounter(const LogReadOptions& opt, LogReadCounts& r, const DataFrameHandler& on_data)
      : opt_(opt), r_(r), on_data_(on_data), ours_by_channel_(65536, -1) {}

  void frame(std::int64_t t, bool ours, const can::Frame& f) {
    if (r_.frames == 0) r_.first_ns = t;
    ++r_.frames;
    r_.last_ns = t;
    if (!ours) {
      ++r_.other_interface;
    } else if (f.kind == can::FrameKind::kError) {
      ++r_.error_frames;
    } else if (f.kind == can::FrameKind::kRemote) {
      ++r_.remote_frames;
    } else {
      on_data_(f, t);
    }
  }

  bool ours(std::string_view iface) const {
    for (const std::string& i : opt_.interfaces)
      if (i == iface) return true;
    return false;
  }

  // A channel's interface looked up (and its name made) once, not per frame.
  bool channel_ours(std::uint16_t channel) {
    std::int8_t& known = ours_by_channel_[channel];
    if (known < 0) known = ours(opt_.channels.interface_of(channel)) ? 1 : 0;
    return known == 1;
  }

  /// A malformed record; false when the read stops here.
  bool bad(std::string msg, std::string& error) {
    ++r_.bad_lines;
    if (!opt_.skip_bad_lines) {
      error = std::move(msg);
      return false;
    }
    if (r_.first_bad.size() < 5) r_.first_bad.push_back(std::move(msg));
    return true;
  }

 private:
  const LogReadOptions& opt_;
  LogReadCounts& r_;
  const DataFrameHandler& on_data_;
  std::vector<std::int8_t> ours_by_channel_;  ///< per channel: -1 not looked up, 0 or 1
};

// The log's bytes, a chunk at a time, with the progress line.
class ChunkReader {
 public:
  ChunkReader(int fd, const LogReadOptions& opt, const LogReadCounts& r, std::int64_t total)
      : buf(kChunk), fd_(fd), opt_(opt), r_(r), total_(total) {
    last_progress_ = start_ = std::chrono::steady_clock::now();
  }
  ~ChunkReader() {
    if (opt_.progress && std::chrono::steady_clock::now() - start_ > std::chrono::milliseconds(200))
      std::fprintf(stderr, "\r%60s\r", "");
  }

  static constexpr std::size_t kChunk = 1 << 20;
  std::vector<char> buf;  ///< the bytes read and not yet consumed are its first `have`
  std::size_t have = 0;
  bool eof = false;  ///< the file's end is read

  /// Fills the buffer after its first `have` bytes (one read); false on a read error.
  bool fill(std::string& error) {
    while (!eof && have < buf.size()) {
      const ssize_t n = ::read(fd_, buf.data() + have, buf.size() - have);
      if (n < 0) {
        if (errno == EINTR) continue;
        error = opt_.path + ": read error: " + std::strerror(errno);
        return false;
      }
      if (n == 0) eof = true;
      have += static_cast<std::size_t>(n);
      break;
    }
    return true;
  }

  /// `n` bytes of the buffer's start are read: dropped, the rest moved to the front.
  void consume(std::size_t n) {
    consumed_ += static_cast<std::int64_t>(n);
    std::memmove(buf.data(), buf.data() + n, have - n);
    have -= n;
    show_progress();
  }

 private:
  void show_progress() {
    if (!opt_.progress) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_progress_ <= std::chrono::milliseconds(200)) return;
    last_progress_ = now;
    const double pct = total_ > 0 ? 100.0 * double(consumed_) / double(total_) : 0.0;
    std::fprintf(stderr, "\r  reading %5.1f %%  %llu frames  %.1f s of log", pct,
                 static_cast<unsigned long long>(r_.frames),
                 double(r_.last_ns - r_.first_ns) * 1e-9);
    std::fflush(stderr);
  }

  int fd_;
  const LogReadOptions& opt_;
  const LogReadCounts& r_;
  std::int64_t total_;
  std::int64_t consumed_ = 0;
  std::chrono::steady_clock::time_point last_progress_, start_;
};

// Line formats: each line of the file to `handle_line`, which returns false to stop.
template <typename LineHandler>
int read_lines(ChunkReader& in, const LogReadOptions& opt, LogReadCounts& r, std::string& error,
               LineHandler&& handle_line) {
  for (;;) {
    std::size_t pos = 0;
    while (pos < in.have) {
      const void* nl = std::memchr(in.buf.data() + pos, '\n', in.have - pos);
      if (!nl) break;
      const auto end = static_cast<std::size_t>(static_cast<const char*>(nl) - in.buf.data());
      ++r.lines;
      if (!handle_line(std::string_view(in.buf.data() + pos, end - pos))) return 1;
      pos = end + 1;
    }
    if (in.eof && pos < in.have) {  // last line without a newline
      ++r.lines;
      if (!handle_line(std::string_view(in.buf.data() + pos, in.have - pos))) return 1;
      pos = in.have;
    }
    if (pos == 0 && in.have == in.buf.size()) {
      error = fmt::format("{}:{}: line longer than {} bytes", opt.path, r.lines + 1,
                          ChunkReader::kChunk);
      return 1;
    }
    in.consume(pos);
    if (in.eof && in.have == 0) return 0;
    if (!in.fill(error)) return 1;
  }
}

int read_candump(ChunkReader& in, const LogReadOptions& opt, LogReadCounts& r, std::string& error,
                 FrameCounter& out) {
  can::LogRecord rec;
  return read_lines(in, opt, r, error, [&](std::string_view line) {
    const can::LineResult res = can::parse_log_line(line, rec);
    if (res.status == can::LineStatus::kSkip) {
      ++r.skipped_lines;
      return true;
    }
    if (res.status == can::LineStatus::kError)
      return out.bad(fmt::format("{}:{}:{}: {}", opt.path, r.lines, res.column, res.reason), error);
    out.frame(rec.time_ns, out.ours(rec.iface), rec.frame);
    return true;
  });
}

int read_asc(ChunkReader& in, const LogReadOptions& opt, LogReadCounts& r, std::string& error,
             FrameCounter& out) {
  can::AscParser parser;
  can::AscRecord rec;
  std::int64_t start_ns = 0;  // the measurement start; the epoch until a date says otherwise
  return read_lines(in, opt, r, error, [&](std::string_view line) {
    const can::AscLineResult res = parser.parse_line(line, rec);
    switch (res.status) {
      case can::AscStatus::kSkip:
        ++r.skipped_lines;
        return true;
      case can::AscStatus::kError:
        return out.bad(fmt::format("{}:{}:{}: {}", opt.path, r.lines, res.column, res.reason),
                       error);
      case can::AscStatus::kStart: {
        ++r.skipped_lines;
        const can::CivilTime& c = rec.start;
        if (!local_time_ns(c.year, c.month, c.day, c.hour, c.minute, c.second, c.nanosecond,
                           start_ns))
          return out.bad(
              fmt::format("{}:{}: a date the local time zone cannot place", opt.path, r.lines),
              error);
        return true;
      }
      case can::AscStatus::kFrame:
        break;
    }
    out.frame(start_ns + rec.time_ns, out.channel_ours(rec.channel), rec.frame);
    return true;
  });
}

int read_blf(ChunkReader& in, const LogReadOptions& opt, LogReadCounts& r, std::string& error,
             FrameCounter& out) {
  can::BlfReader blf;
  can::BlfRecord rec;
  std::int64_t start_ns = 0;
  bool started = false;
  for (;;) {
    blf.feed(reinterpret_cast<const std::uint8_t*>(in.buf.data()), in.have);
    if (in.eof) blf.finish();
    for (;;) {
      const can::BlfStatus st = blf.next(rec);
      if (st == can::BlfStatus::kNeedInput) break;
      if (st == can::BlfStatus::kEnd) return 0;
      ++r.lines;
      if (st == can::BlfStatus::kError) {
        const std::int64_t inner = blf.error_inner_offset();
        std::string msg =
            inner < 0 ? fmt::format("{}:{}: {}", opt.path, blf.error_offset(), blf.error_reason())
                      : fmt::format(
                            "{}:{}: in the log container at this offset, byte {} of its "
                            "data: {}",
                            opt.path, blf.error_offset(), inner, blf.error_reason());
        if (!out.bad(std::move(msg), error)) return 1;
        continue;
      }
      if (!started) {  // the header's start time, read before the first object
        started = true;
        const can::BlfSystemTime& t = blf.start_time();
        if (t.year != 0 && !local_time_ns(t.year, t.month, t.day, t.hour, t.minute, t.second,
                                          std::int64_t{t.milliseconds} * 1'000'000, start_ns)) {
          start_ns = 0;
          if (!out.bad(
                  fmt::format("{}:40: a start time the local time zone cannot place", opt.path),
                  error))
            return 1;
        }
      }
      if (st == can::BlfStatus::kSkipped) {
        ++r.skipped_lines;
        continue;
      }
      out.frame(start_ns + rec.time_ns, out.channel_ours(rec.channel), rec.frame);
    }
    in.consume(in.have);
    if (in.eof) continue;  // finish() given above: the next round reads to kEnd
    if (!in.fill(error)) return 1;
  }
}

}  // namespace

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
    error = (from_stdin ? std::string("standard input") : opt.path) + ": " + file_kind(st.st_mode) +
            ", expected a candump, ASC or BLF log (a regular file, or a pipe)";
    return 1;
  }
  ChunkReader in(fd, opt, r, S_ISREG(st.st_mode) ? st.st_size : 0);
  // The format from the first bytes: read until there are enough of them or the file ends.
  while (!in.eof && in.have < can::kLogFormatProbe)
    if (!in.fill(error)) return 1;
  r.format = can::detect_log_format(
      std::string_view(in.buf.data(), std::min(in.have, can::kLogFormatProbe)));
  FrameCounter out(opt, r, on_data_frame);
  int rc = 0;
  switch (r.format) {
    case can::LogFormat::kBlf:
      rc = read_blf(in, opt, r, error, out);
      break;
    case can::LogFormat::kAsc:
      rc = read_asc(in, opt, r, error, out);
      break;
    case can::LogFormat::kCandump:
      rc = read_candump(in, opt, r, error, out);
      break;
  }
  // A file without one frame is not a log (random bytes, a CSV, the wrong file): replaying
  // it would "succeed" with nothing estimated.
  if (rc == 0 && r.frames == 0) {
    if (r.lines == 0 && r.format != can::LogFormat::kBlf)
      error = opt.path + ": empty, expected a candump log";
    else if (r.format == can::LogFormat::kCandump)
      error = fmt::format(
          "{}: no CAN frame in {} lines, expected a candump log (lines like "
          "'(1700000000.000000) can0 123#11223344')",
          opt.path, r.lines);
    else
      error = fmt::format("{}: no CAN frame in {} {} of a {} file", opt.path, r.lines,
                          r.format == can::LogFormat::kBlf ? "objects" : "lines",
                          can::log_format_name(r.format));
    rc = 1;
  }
  return rc;
}

}  // namespace tcestd::daemon
