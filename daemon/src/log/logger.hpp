// What the logger's parts share inside the daemon (log.hpp is the rest of the tree's view):
// the path of one line into spdlog, the fields of the line being written, the context of the
// journal's fields, and the queue a thread's lines go through.
#pragma once

#include <spdlog/common.h>
#include <spdlog/sinks/sink.h>

#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "tcestd/daemon/log.hpp"

namespace tcestd::daemon::log {

class LoopQueue;

namespace detail {

spdlog::level::level_enum to_spdlog(Level level);

/// One line into spdlog on this thread, at once: `plain` for located() lines. The journal sink
/// reads `fields` through current_fields() while the line is written.
void emit(Level level, std::string_view text, const Fields* fields, bool plain);
/// The fields of the line this thread is writing (nullptr: none).
const Fields* current_fields();

/// The line from inside the loop: through the queue when this thread owns one, never waiting
/// for room (a full queue drops and counts it); else written at once.
void write_nowait(Level level, std::string_view text, const Fields* fields);

/// The journal's fields of set_context(), each one `NAME=value`.
struct Context {
  std::string config_file;              ///< "TCESTD_CONFIG_FILE=..."; "" when not set
  std::vector<std::string> interfaces;  ///< "INTERFACE=..." each
};
/// The context, read under its mutex.
std::mutex& context_mutex();
const Context& context();

/// The queue of this process (one at a time), registered by its constructor.
void set_queue(LoopQueue* q);

/// The sinks every line goes to, in place of those init() chose (tests).
void use_sinks(std::vector<spdlog::sink_ptr> sinks);
/// The level info, as if no command line nor configuration had set one (tests).
void reset_level();

}  // namespace detail
}  // namespace tcestd::daemon::log
