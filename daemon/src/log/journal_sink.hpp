// The journal sink: each line one journal entry through sd_journal_sendv(3), with the fields
// MESSAGE=, PRIORITY=, SYSLOG_IDENTIFIER=tcestd, TCESTD_CONFIG_FILE=, INTERFACE= (the line's
// interface, else each of the daemon's) and TCESTD_TICKS= (lines from the loop).
//
// Not spdlog's systemd_sink: spdlog 1.10's sends a fixed set (MESSAGE, PRIORITY,
// SYSLOG_IDENTIFIER, CODE_*) and no field of the caller's, through sd_journal_send(), whose
// printf-style fields are formatted into heap memory on every call. Here the entry is built
// in storage the sink owns (JournalEntry) and sent with sd_journal_sendv, which copies
// nothing to the heap, so a line from the loop allocates nowhere on its way (docs/live.md
// "Logs").
#pragma once

#include <sys/uio.h>

#include <array>
#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>

#include <spdlog/sinks/base_sink.h>

#include "logger.hpp"

namespace tcestd::daemon::log {

/// The syslog priority of a level: 7 debug and trace, 6 info, 4 warning, 3 error, 2 critical.
int syslog_priority(spdlog::level::level_enum level);

/// One journal entry's fields, each an iovec `NAME=value` over storage of its own.
class JournalEntry {
 public:
  /// INTERFACE= fields of the context beyond this many are left out.
  static constexpr std::size_t kMaxInterfaces = 16;

  JournalEntry();
  void build(spdlog::level::level_enum level, std::string_view message, const Fields* fields,
             const detail::Context& context);
  const iovec* data() const { return iov_.data(); }
  int size() const { return static_cast<int>(n_); }
  /// The i-th field as text.
  std::string_view field(std::size_t i) const;

 private:
  void add(const char* p, std::size_t n);

  std::array<iovec, 5 + kMaxInterfaces> iov_{};
  std::size_t n_ = 0;
  std::string message_;  ///< "MESSAGE=...", its capacity reserved for the loop's lines
  char priority_[16] = {};
  char interface_[40] = {};
  char ticks_[40] = {};
};

class JournalSink final : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  /// A line the journal refuses goes to standard error (the journal's stream) with its
  /// syslog prefix.
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override {}

 private:
  JournalEntry entry_;
};

}  // namespace tcestd::daemon::log
