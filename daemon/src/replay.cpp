#include "tcestd/daemon/replay.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <memory>

#include "tcestd/can/candump_log.hpp"
#include "tcestd/daemon/csv_writer.hpp"

namespace tcestd::daemon {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// Writes each tick to the requested files. Buffers are large so that writing costs little
// beside parsing; write errors are remembered and reported once at the end.
class FileSink final : public TickSink {
 public:
  FileSink(std::FILE* log, std::FILE* csv, std::string iface, ReplayReport& r)
      : log_(log), csv_(csv), iface_(std::move(iface)), r_(r) {}
  void on_tick(const est::Outputs& out,
               const std::array<can::Frame, kOutputFrameCount>& frames) override {
    if (log_) {
      // One timestamp and interface for all frames of a tick: format the prefix once.
      char buf[kOutputFrameCount * can::kMaxLogLine];
      const std::size_t prefix = can::format_log_prefix(buf, out.time_ns, iface_);
      std::size_t n = 0;
      for (const can::Frame& f : frames) {
        if (n > 0) std::memcpy(buf + n, buf, prefix);
        n += prefix;
        n += can::format_log_frame(buf + n, f);
      }
      if (std::fwrite(buf, 1, n, log_) != n) failed_ = true;
      r_.output_frames += frames.size();
    }
    if (csv_) {
      if (!CsvWriter::write_row(csv_, out)) failed_ = true;
      ++r_.csv_rows;
    }
  }
  bool failed() const { return failed_; }

 private:
  std::FILE* log_;
  std::FILE* csv_;
  std::string iface_;
  ReplayReport& r_;
  bool failed_ = false;
};

File open_output(const std::string& path, std::vector<char>& buffer, std::string& error) {
  if (path.empty()) return File{};
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) {
    error = path + ": cannot write: " + std::strerror(errno);
    return File{};
  }
  buffer.resize(1 << 20);
  std::setvbuf(f.get(), buffer.data(), _IOFBF, buffer.size());
  return f;
}

}  // namespace

int run_replay(const config::Config& c, const ReplayOptions& opt, ReplayReport& r) {
  const int fd = ::open(opt.log_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    r.error = opt.log_path + ": cannot read: " + std::strerror(errno);
    return 1;
  }
  struct stat st {};
  const std::int64_t total_bytes = ::fstat(fd, &st) == 0 ? st.st_size : 0;

  std::vector<char> log_buf, csv_buf;
  File out_log = open_output(opt.out_log, log_buf, r.error);
  File out_csv = open_output(opt.csv_path, csv_buf, r.error);
  if (!r.error.empty()) {
    ::close(fd);
    return 1;
  }
  if (out_csv) std::fprintf(out_csv.get(), "%s\n", CsvWriter::header().c_str());

  FileSink sink(out_log.get(), out_csv.get(), c.outputs.interface, r);
  Engine engine(c, sink);

  // Read in large chunks and cut lines in place: no per-line allocation, memory flat in the
  // length of the log.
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
      const std::string msg =
          fmt::format("{}:{}:{}: {}", opt.log_path, r.lines, res.column, res.reason);
      ++r.bad_lines;
      if (!opt.skip_bad_lines) {
        r.error = msg;
        return false;
      }
      if (r.first_bad.size() < 5) r.first_bad.push_back(msg);
      return true;
    }
    if (r.frames == 0) r.first_ns = rec.time_ns;
    ++r.frames;
    r.last_ns = rec.time_ns;
    bool ours = false;
    for (const std::string& i : c.interfaces) ours |= (i == rec.iface);
    if (!ours) {
      ++r.other_interface;
      return true;
    }
    if (rec.frame.kind == can::FrameKind::kError) {
      ++r.error_frames;
      return true;
    }
    if (rec.frame.kind == can::FrameKind::kRemote) {
      ++r.remote_frames;
      return true;
    }
    engine.on_frame(rec.frame, rec.time_ns);
    return true;
  };

  while (rc == 0) {
    if (!eof && have < buf.size()) {
      const ssize_t n = ::read(fd, buf.data() + have, buf.size() - have);
      if (n < 0) {
        if (errno == EINTR) continue;
        r.error = opt.log_path + ": read error: " + std::strerror(errno);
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
      const std::size_t end = static_cast<std::size_t>(static_cast<const char*>(nl) - buf.data());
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
      r.error = fmt::format("{}:{}: line longer than {} bytes", opt.log_path, r.lines + 1, kChunk);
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
        std::fprintf(stderr, "\r  replay %5.1f %%  %llu frames  %.1f s of log", pct,
                     static_cast<unsigned long long>(r.frames),
                     double(r.last_ns - r.first_ns) * 1e-9);
        std::fflush(stderr);
      }
    }
  }
  ::close(fd);
  if (opt.progress && std::chrono::steady_clock::now() - start > std::chrono::milliseconds(200))
    std::fprintf(stderr, "\r%60s\r", "");

  r.engine = engine.counters();
  r.roles = engine.inputs().counters();
  if (sink.failed() || (out_log && std::fflush(out_log.get()) != 0) ||
      (out_csv && std::fflush(out_csv.get()) != 0)) {
    if (r.error.empty()) r.error = "write error on an output file";
    rc = 1;
  }
  return rc;
}

std::string format_summary(const config::Config& c, const ReplayOptions& opt,
                           const ReplayReport& r) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  const double span = double(r.last_ns - r.first_ns) * 1e-9;
  const auto& e = r.engine;
  fmt::format_to(out, "tcestd replay of {} ({})\n", opt.log_path,
                 c.vehicle_name.empty() ? c.path : c.vehicle_name);
  fmt::format_to(out, "  log       {} lines, {} frames over {:.2f} s; {} lines without a frame",
                 r.lines, r.frames, span, r.skipped_lines);
  if (r.bad_lines) fmt::format_to(out, "; {} BAD LINES skipped", r.bad_lines);
  fmt::format_to(out, "\n");
  for (const auto& m : r.first_bad) fmt::format_to(out, "            {}\n", m);
  fmt::format_to(out,
                 "  frames    {} used, {} with IDs no input uses, {} on other interfaces, "
                 "{} error, {} remote, {} out of order\n",
                 e.frames_used, e.frames_unknown, r.other_interface, r.error_frames,
                 r.remote_frames, e.out_of_order);
  fmt::format_to(out, "  ticks     {} ({}){}\n", e.ticks,
                 c.tick.triggered
                     ? fmt::format("on frame 0x{:X}", c.tick.trigger_id)
                     : fmt::format("every {} ms of log time", double(c.tick.period_ns) / 1e6),
                 e.gaps_skipped ? fmt::format(", {} silent gaps skipped", e.gaps_skipped) : "");
  fmt::format_to(out, "  inputs    {:<20} {:>9} {:>8} {:>8} {:>12}\n", "role", "frames", "bad len",
                 "range", "stale ticks");
  for (std::size_t k = 0; k < est::kRoleCount; ++k) {
    if (!c.inputs[k].configured) continue;
    const RoleCounters& rc = r.roles[k];
    fmt::format_to(out, "            {:<20} {:>9} {:>8} {:>8} {:>12}\n", est::kRoleNames[k],
                   rc.frames, rc.wrong_length, rc.out_of_range, rc.stale_ticks);
  }
  const double ticks = e.ticks ? double(e.ticks) : 1.0;
  auto share = [&](std::uint16_t bit) {
    std::size_t i = 0;
    while ((1u << i) != bit) ++i;
    return 100.0 * double(e.valid_ticks[i]) / ticks;
  };
  namespace v = est::valid;
  fmt::format_to(out,
                 "  valid     v {:.1f} %, T_f {:.1f} %, T_r {:.1f} %, clutch state {:.1f} %, "
                 "x_ct {:.1f} %, mu_c {:.1f} % of ticks\n",
                 share(v::kVehicleSpeed), share(v::kFrontTorque), share(v::kRearTorque),
                 share(v::kClutchState), share(v::kTouchpoint), share(v::kMuDirect));
  const std::uint64_t tf_n = e.valid_ticks[4];
  fmt::format_to(out, "  estimates T_f mean {:.1f} N*m, peak {:.1f} N*m; top speed {:.1f} km/h\n",
                 tf_n ? e.t_f_sum / double(tf_n) : 0.0, e.t_f_max, e.v_max * 3.6);
  fmt::format_to(out,
                 "  clutch    open {:.1f} %, overtaken {:.1f} %, slip {:.1f} %, unknown {:.1f} %\n",
                 100.0 * double(e.clutch_state_ticks[1]) / ticks,
                 100.0 * double(e.clutch_state_ticks[2]) / ticks,
                 100.0 * double(e.clutch_state_ticks[3]) / ticks,
                 100.0 * double(e.clutch_state_ticks[0]) / ticks);
  if (!opt.out_log.empty())
    fmt::format_to(out, "  wrote     {} ({} frames)\n", opt.out_log, r.output_frames);
  if (!opt.csv_path.empty())
    fmt::format_to(out, "  wrote     {} ({} rows)\n", opt.csv_path, r.csv_rows);
  return fmt::to_string(b);
}

}  // namespace tcestd::daemon
