// The logger: its sink chosen by where the process runs, its level, and the way of one line
// into it (docs/live.md "Logs").
#include <spdlog/logger.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <memory>

#include "journal_sink.hpp"
#include "journal_stream.hpp"
#include "log_queue.hpp"
#include "logger.hpp"
#include "stderr_sink.hpp"

namespace tcestd::daemon::log {
namespace {

struct State {
  // Two loggers over the same sinks: "tcestd" puts `tcestd: ` ahead of its lines on standard
  // error, the unnamed one writes located() lines as they are.
  std::shared_ptr<spdlog::logger> named, plain;
  std::atomic<Level> level{Level::kInfo};
  std::atomic<bool> level_from_command_line{false};
  std::mutex context_mutex;
  detail::Context context;
  std::atomic<LoopQueue*> queue{nullptr};
};

// Built once and never destroyed: a line written while the process exits (a static's
// destructor, a thread not yet joined) still finds its logger.
State& state() {
  static State* const s = [] {
    auto* st = new State;
    spdlog::sink_ptr sink;
    if (is_journal_stream(std::getenv("JOURNAL_STREAM"), STDERR_FILENO))
      sink = std::make_shared<JournalSink>();
    else
      sink = std::make_shared<StderrSink>();
    st->named = std::make_shared<spdlog::logger>("tcestd", sink);
    st->plain = std::make_shared<spdlog::logger>("", sink);
    for (auto* l : {st->named.get(), st->plain.get()}) {
      l->set_level(detail::to_spdlog(Level::kInfo));
      l->flush_on(spdlog::level::off);
    }
    spdlog::set_default_logger(st->named);
    return st;
  }();
  return *s;
}

thread_local const Fields* t_fields = nullptr;

// Through the queue when this thread owns one (`wait`: for a free slot; else a full queue
// drops the line), otherwise written at once.
void route(Level level, std::string_view text, const Fields* fields, bool plain, bool wait) {
  if (!enabled(level)) return;
  LoopQueue* q = state().queue.load(std::memory_order_acquire);
  if (!q || !q->owner())
    detail::emit(level, text, fields, plain);
  else if (wait)
    q->push(level, text, fields, plain);
  else
    q->try_push(level, text, fields, plain);
}

}  // namespace

namespace detail {

spdlog::level::level_enum to_spdlog(Level level) {
  switch (level) {
    case Level::kTrace:
      return spdlog::level::trace;
    case Level::kDebug:
      return spdlog::level::debug;
    case Level::kInfo:
      return spdlog::level::info;
    case Level::kWarning:
      return spdlog::level::warn;
    case Level::kError:
      return spdlog::level::err;
    case Level::kOff:
      break;
  }
  return spdlog::level::off;
}

void emit(Level level, std::string_view text, const Fields* fields, bool plain) {
  State& s = state();
  t_fields = fields;
  (plain ? s.plain : s.named)
      ->log(to_spdlog(level), spdlog::string_view_t(text.data(), text.size()));
  t_fields = nullptr;
}

const Fields* current_fields() {
  return t_fields;
}

void write_nowait(Level level, std::string_view text, const Fields* fields) {
  route(level, text, fields, false, false);
}

std::mutex& context_mutex() {
  return state().context_mutex;
}

const Context& context() {
  return state().context;
}

void set_queue(LoopQueue* q) {
  state().queue.store(q, std::memory_order_release);
}

void use_sinks(std::vector<spdlog::sink_ptr> sinks) {
  State& s = state();
  s.named->sinks() = sinks;
  s.plain->sinks() = std::move(sinks);
}

void reset_level() {
  state().level_from_command_line.store(false, std::memory_order_relaxed);
  set_level(Level::kInfo, LevelSource::kConfiguration);
}

}  // namespace detail

void init() {
  state();
}

void set_level(Level level, LevelSource source) {
  State& s = state();
  if (source == LevelSource::kConfiguration &&
      s.level_from_command_line.load(std::memory_order_relaxed))
    return;
  if (source == LevelSource::kCommandLine)
    s.level_from_command_line.store(true, std::memory_order_relaxed);
  s.level.store(level, std::memory_order_relaxed);
  s.named->set_level(detail::to_spdlog(level));
  s.plain->set_level(detail::to_spdlog(level));
}

void set_level_from(const config::LoggingConfig& logging) {
  set_level(logging.level_given ? logging.level : Level::kInfo, LevelSource::kConfiguration);
}

Level level() {
  return state().level.load(std::memory_order_relaxed);
}

bool enabled(Level l) {
  return l != Level::kOff && l >= level();
}

void set_context(const std::string& config_file, const std::vector<std::string>& interfaces) {
  State& s = state();
  // The lines queued so far carry the context they were written under.
  if (LoopQueue* q = s.queue.load(std::memory_order_acquire); q && q->owner()) q->flush();
  std::lock_guard<std::mutex> lock(s.context_mutex);
  s.context.config_file = config_file.empty() ? "" : "TCESTD_CONFIG_FILE=" + config_file;
  s.context.interfaces.clear();
  for (const std::string& i : interfaces) {
    std::string f = "INTERFACE=" + i;
    if (std::find(s.context.interfaces.begin(), s.context.interfaces.end(), f) ==
        s.context.interfaces.end())
      s.context.interfaces.push_back(std::move(f));
  }
}

void write(Level level, std::string_view text, const Fields* fields) {
  route(level, text, fields, false, true);
}

void located(Level level, std::string_view text) {
  route(level, text, nullptr, true, true);
}

}  // namespace tcestd::daemon::log
