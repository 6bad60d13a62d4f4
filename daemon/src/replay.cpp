#include "tcestd/daemon/replay.hpp"

#include <fmt/format.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "tcestd/can/candump_log.hpp"
#include "tcestd/daemon/csv_writer.hpp"
#include "tcestd/daemon/learned_state_file.hpp"
#include "tcestd/daemon/log.hpp"
#include "tcestd/daemon/log_reader.hpp"
#include "tcestd/daemon/output_file.hpp"
#include "tcestd/daemon/provenance.hpp"

namespace tcestd::daemon {
namespace {

// Writes each tick to the requested files on a second thread, so that formatting and
// writing (about as much work as the estimation) run beside it: the replay thread copies
// each tick into a ring of kSlots records allocated at construction and goes on; the writer
// formats and writes them in order. When the ring is full the replay thread waits, when it
// is empty the writer does until kWakeBatch more ticks are there or the replay ends (futex
// waits through std::atomic, no spinning). Write errors are
// remembered (with their errno) and reported at commit, after finish().
class FileSink final : public TickSink {
 public:
  FileSink(OutputFile& log, OutputFile& csv, std::string iface, ReplayReport& r)
      : log_(log.is_open() ? &log : nullptr),
        csv_(csv.is_open() ? &csv : nullptr),
        iface_(std::move(iface)),
        r_(r),
        slots_(log_ || csv_ ? kSlots : 0) {
    if (log_ || csv_) writer_ = std::thread([this] { write_all(); });
  }
  ~FileSink() override { finish(); }
  FileSink(const FileSink&) = delete;
  FileSink& operator=(const FileSink&) = delete;

  void on_tick(const est::Outputs& out, const OutputFrameSet& frames) override {
    if (!writer_.joinable()) return;
    const std::uint32_t h = head_.load(std::memory_order_relaxed);
    std::uint32_t t = tail_.load(std::memory_order_acquire);
    while (h - t >= kSlots) {  // full: wait for the writer to take some
      producer_waiting_.store(true);
      t = tail_.load();
      if (h - t >= kSlots) tail_.wait(t);
      producer_waiting_.store(false);
      t = tail_.load(std::memory_order_acquire);
    }
    Slot& s = slots_[h % kSlots];
    s.out = out;
    s.frames = frames;
    head_.store(h + 1);
    // The writer, once idle, is woken for a batch of ticks, not for each: one futex call
    // per kWakeBatch ticks at most.
    if ((h + 1) % kWakeBatch == 0 && consumer_waiting_.load()) wake();
  }

  /// Everything written; the writer thread joined. Called before the files are committed.
  void finish() {
    if (!writer_.joinable()) return;
    done_.store(true);
    wake();
    writer_.join();
  }

 private:
  static constexpr std::uint32_t kSlots = 128;  ///< a power of two: indices wrap with it
  static constexpr std::uint32_t kWakeBatch = 32;
  struct Slot {
    est::Outputs out;
    OutputFrameSet frames;
  };

  void wake() {
    wake_.fetch_add(1);
    wake_.notify_one();
  }

  void write_all() {
    std::uint32_t t = tail_.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint32_t seen = wake_.load();
      const std::uint32_t h = head_.load(std::memory_order_acquire);
      if (h == t) {
        if (done_.load() && head_.load() == t) return;
        consumer_waiting_.store(true);
        if (head_.load() == t && !done_.load()) wake_.wait(seen);
        consumer_waiting_.store(false);
        continue;
      }
      for (; t != h; ++t) write_tick(slots_[t % kSlots]);
      tail_.store(t);
      if (producer_waiting_.load()) tail_.notify_one();
    }
  }

  void write_tick(const Slot& s) {
    if (log_) {
      // One timestamp and interface for all frames of a tick: format the prefix once.
      char buf[kMaxOutputFrames * can::kMaxLogLine];
      const std::size_t prefix = can::format_log_prefix(buf, s.out.time_ns, iface_);
      std::size_t n = 0;
      for (const can::Frame& f : s.frames) {
        if (n > 0) std::memcpy(buf + n, buf, prefix);
        n += prefix;
        n += can::format_log_frame(buf + n, f);
      }
      if (std::fwrite(buf, 1, n, log_->get()) != n) log_->note_write_error(errno);
      r_.output_frames += s.frames.size();
    }
    if (csv_) {
      if (!CsvWriter::write_row(csv_->get(), s.out)) csv_->note_write_error(errno);
      ++r_.csv_rows;
    }
  }

  OutputFile* log_;
  OutputFile* csv_;
  std::string iface_;
  ReplayReport& r_;  ///< output_frames and csv_rows: the writer's until finish()
  std::vector<Slot> slots_;
  std::atomic<std::uint32_t> head_{0};  ///< ticks handed over (wrapping)
  std::atomic<std::uint32_t> tail_{0};  ///< ticks written (wrapping)
  std::atomic<std::uint32_t> wake_{0};  ///< bumped to wake the writer
  std::atomic<bool> consumer_waiting_{false}, producer_waiting_{false}, done_{false};
  std::thread writer_;
};

}  // namespace

int run_replay(const config::Config& c, const ReplayOptions& opt, ReplayReport& r) {
  for (const std::string& line : config::dbc_warning_summary(c))
    log::located(log::Level::kWarning, line);
  // The outputs are temporaries until the replay has succeeded (output_file.hpp).
  OutputFile out_log, out_csv;
  // An output that cannot be written is refused before the replay starts.
  if (!opt.out_log.empty() && !out_log.open(opt.out_log, r.error, 1 << 20)) return 2;
  if (!opt.csv_path.empty() && !out_csv.open(opt.csv_path, r.error, 1 << 20)) return 2;
  if (out_csv.is_open() && std::fprintf(out_csv.get(), "%s\n", CsvWriter::header().c_str()) < 0)
    out_csv.note_write_error(errno);

  FileSink sink(out_log, out_csv, c.outputs.interface, r);
  Engine engine(c, sink);

  // Learned state: load before the first tick; a bad file is moved aside (never overwritten).
  const LearnedStateIdentity id = learned_state_identity(c.vehicle_name, c.pipeline.friction.table);
  bool may_save = !opt.state_path.empty();
  std::uint64_t sequence = 0;
  if (!opt.state_path.empty()) {
    auto accept = [](const est::PipelineLearnedState& s, void* ctx) {
      return static_cast<est::Pipeline*>(ctx)->set_learned_state(s);
    };
    const LoadedLearnedState loaded =
        load_learned_state(opt.state_path, id, accept, &engine.pipeline());
    r.learned_status = loaded.status;
    r.learned_message = loaded.message;
    engine.set_learned_state_status(loaded.status);
    sequence = loaded.sequence;
    // An unreadable file that could not be moved aside stays as it is: not saved over.
    may_save = loaded.status != LearnedStateStatus::kDefaulted;
  }
  std::string save_error;
  // The state has learned up to the log's time of the last frame read.
  LearnedStateProvenance prov;
  if (may_save) prov = learned_state_provenance(StateWriter::kReplay, c);
  std::int64_t last_frame_ns = 0;
  auto save = [&]() {
    if (!may_save) return;
    prov.learned_until_unix_ns = last_frame_ns;
    if (save_learned_state(opt.state_path, engine.pipeline().learned_state(), id, ++sequence,
                           save_error, prov)) {
      ++r.state_saves;
      r.state_sequence = sequence;
    }
  };
  std::uint64_t engagements = engine.pipeline().engagements();
  const LogReadOptions read_opt{opt.log_path, c.interfaces, opt.skip_bad_lines, opt.progress,
                                opt.channels};
  int rc = read_log(read_opt, r.log, r.error, [&](const can::Frame& f, std::int64_t t) {
    engine.on_frame(f, t);
    last_frame_ns = t;
    if (may_save && engine.pipeline().engagements() != engagements) {
      engagements = engine.pipeline().engagements();
      save();  // after each completed engagement
    }
  });
  sink.finish();
  // And at the end of a replay that read its whole log; a failed one keeps the state of its
  // last completed engagement.
  if (rc == 0) save();
  r.table = engine.pipeline().learned_state().table;
  if (!save_error.empty() && r.error.empty()) {
    r.error = "learned state not saved: " + save_error;
    rc = 1;
  }

  r.engine = engine.counters();
  r.roles = engine.inputs().counters();
  r.messages = engine.inputs().messages();
  // Only a replay that read its whole log puts its outputs in place; otherwise the files
  // already there stay as they were.
  std::vector<OutputFile*> outputs;
  for (OutputFile* f : {&out_log, &out_csv})
    if (f->is_open()) outputs.push_back(f);
  if (rc == 0 && !OutputFile::commit_all(outputs, r.error)) rc = 1;
  if (rc != 0) {
    out_log.discard();
    out_csv.discard();
  } else {
    r.outputs_written = true;
  }
  return rc;
}

std::string format_summary(const config::Config& c, const ReplayOptions& opt,
                           const ReplayReport& r) {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  const double span = double(r.log.last_ns - r.log.first_ns) * 1e-9;
  const auto& e = r.engine;
  fmt::format_to(out, "tcestd replay of {} ({})\n", opt.log_path,
                 c.vehicle_name.empty() ? c.path : c.vehicle_name);
  // Records are lines, or the objects of a BLF file.
  const bool blf = r.log.format == can::LogFormat::kBlf;
  const char* records = blf ? "objects" : "lines";
  fmt::format_to(out, "  log       {}{} {}, {} frames over {:.2f} s; {} {} without a frame",
                 r.log.format == can::LogFormat::kCandump
                     ? ""
                     : fmt::format("{}, ", can::log_format_name(r.log.format)),
                 r.log.lines, records, r.log.frames, span, r.log.skipped_lines, records);
  if (r.log.bad_lines && opt.skip_bad_lines)
    fmt::format_to(out, "; {} BAD {} skipped", r.log.bad_lines, blf ? "OBJECTS" : "LINES");
  else if (r.log.bad_lines)
    fmt::format_to(out, "; STOPPED at bad {} {}", blf ? "object" : "line", r.log.lines);
  fmt::format_to(out, "\n");
  for (const auto& m : r.log.first_bad) fmt::format_to(out, "            {}\n", m);
  fmt::format_to(out,
                 "  frames    {} used, {} with IDs no input uses, {} on other interfaces, "
                 "{} error, {} remote, {} out of order\n",
                 e.frames_used, e.frames_unknown, r.log.other_interface, r.log.error_frames,
                 r.log.remote_frames, e.out_of_order);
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
  if (!r.messages.empty()) {
    fmt::format_to(out, "  integrity {:<20} {:>9} {:>9} {:>8} {:>8} {:>9} {:>8} {:>8}\n", "message",
                   "checked", "checksum", "counter", "bad len", "repeated", "jumped", "lost");
    for (const MessageStatus& m : r.messages) {
      const MessageCounters& n = m.counters;
      fmt::format_to(out, "            {:<20} {:>9} {:>9} {:>8} {:>8} {:>9} {:>8} {:>8}\n", m.name,
                     n.checked, n.failed_checksum, n.bad_counter, n.wrong_length, n.repeated,
                     n.jumped, n.lost);
    }
  }
  const double ticks = e.ticks ? double(e.ticks) : 1.0;
  auto share = [&](std::uint16_t bit) {
    std::size_t i = 0;
    while ((1u << i) != bit) ++i;
    return 100.0 * double(e.valid_ticks[i]) / ticks;
  };
  namespace v = est::output_valid;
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
  auto wrote = [&](const std::string& path, std::uint64_t n, const char* unit) {
    if (path.empty()) return;
    if (r.outputs_written)
      fmt::format_to(out, "  wrote     {} ({} {})\n", path, n, unit);
    else
      fmt::format_to(out, "  not written {} (the replay failed; a file already there is kept)\n",
                     path);
  };
  wrote(opt.out_log, r.output_frames, "frames");
  wrote(opt.csv_path, r.csv_rows, "rows");
  if (!opt.state_path.empty()) {
    fmt::format_to(out, "  state     {}\n", r.learned_message);
    fmt::format_to(out, "            saved {} times, last sequence {}\n", r.state_saves,
                   r.state_sequence);
  }
  {
    const est::AdaptiveTableState& t = r.table;
    fmt::format_to(out, "  table     mu at");
    for (std::size_t k = 0; k < t.node_count; ++k)
      fmt::format_to(out, " {:g} rpm {:.5f} (n {})", t.nodes_rpm[k], t.theta[k], t.counts[k]);
    fmt::format_to(out, "; {} updates\n", t.updates);
  }
  return fmt::to_string(b);
}

}  // namespace tcestd::daemon
