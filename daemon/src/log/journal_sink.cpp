#include "journal_sink.hpp"

#include <systemd/sd-journal.h>

#include <algorithm>
#include <cstdio>

#include "stderr_sink.hpp"

namespace tcestd::daemon::log {
namespace {

constexpr char kIdentifier[] = "SYSLOG_IDENTIFIER=tcestd";
constexpr char kMessage[] = "MESSAGE=";

}  // namespace

int syslog_priority(spdlog::level::level_enum level) {
  switch (level) {
    case spdlog::level::trace:
    case spdlog::level::debug:
      return 7;
    case spdlog::level::warn:
      return 4;
    case spdlog::level::err:
      return 3;
    case spdlog::level::critical:
      return 2;
    default:
      return 6;
  }
}

JournalEntry::JournalEntry() {
  message_.reserve(1024);
}

void JournalEntry::add(const char* p, std::size_t n) {
  if (n_ < iov_.size()) iov_[n_++] = {const_cast<char*>(p), n};
}

void JournalEntry::build(spdlog::level::level_enum level, std::string_view message,
                         const Fields* fields, const detail::Context& context) {
  n_ = 0;
  message_.assign(kMessage);
  message_.append(message);
  add(message_.data(), message_.size());
  const int p = std::snprintf(priority_, sizeof priority_, "PRIORITY=%d", syslog_priority(level));
  add(priority_, static_cast<std::size_t>(p));
  add(kIdentifier, sizeof kIdentifier - 1);
  if (!context.config_file.empty()) add(context.config_file.data(), context.config_file.size());
  if (fields && fields->interface && fields->interface[0] != '\0') {
    const int k = std::snprintf(interface_, sizeof interface_, "INTERFACE=%s", fields->interface);
    add(interface_, static_cast<std::size_t>(std::min<int>(k, sizeof interface_ - 1)));
  } else {
    std::size_t i = 0;
    for (const std::string& f : context.interfaces)
      if (i++ < kMaxInterfaces) add(f.data(), f.size());
  }
  if (fields && fields->has_ticks) {
    const int k = std::snprintf(ticks_, sizeof ticks_, "TCESTD_TICKS=%llu",
                                static_cast<unsigned long long>(fields->ticks));
    add(ticks_, static_cast<std::size_t>(k));
  }
}

std::string_view JournalEntry::field(std::size_t i) const {
  if (i >= n_) return {};
  return {static_cast<const char*>(iov_[i].iov_base), iov_[i].iov_len};
}

void JournalSink::sink_it_(const spdlog::details::log_msg& msg) {
  const std::string_view text(msg.payload.data(), msg.payload.size());
  int rc = 0;
  {
    std::lock_guard<std::mutex> lock(detail::context_mutex());
    entry_.build(msg.level, text, detail::current_fields(), detail::context());
    rc = ::sd_journal_sendv(entry_.data(), entry_.size());
  }
  if (rc < 0)
    write_line(STDERR_FILENO, syslog_priority(msg.level),
               std::string_view(msg.logger_name.data(), msg.logger_name.size()), text);
}

}  // namespace tcestd::daemon::log
