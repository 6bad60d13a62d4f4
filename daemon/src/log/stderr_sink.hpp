// The standard-error sink: one line per call, `tcestd: message`, or the message alone for a
// line that names its own place (located()), written with one writev(2) from the message as
// it is: no formatting buffer, no heap, no stdio lock, no partial lines between threads.
#pragma once

#include <unistd.h>

#include <mutex>
#include <string_view>

#include <spdlog/sinks/base_sink.h>

namespace tcestd::daemon::log {

/// `<priority>name: text` and a newline to `fd` in one writev(2); `name` empty leaves out
/// `name: `, `priority` < 0 the syslog prefix (which journald reads on its stream).
void write_line(int fd, int priority, std::string_view name, std::string_view text);

class StderrSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit StderrSink(int fd = STDERR_FILENO) : fd_(fd) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override {}

 private:
  int fd_;
};

}  // namespace tcestd::daemon::log
