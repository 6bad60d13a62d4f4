#include "stderr_sink.hpp"

#include <sys/uio.h>

#include <cstdio>

namespace tcestd::daemon::log {

void write_line(int fd, int priority, std::string_view name, std::string_view text) {
  char prefix[8];
  int prefix_n = 0;
  if (priority >= 0) prefix_n = std::snprintf(prefix, sizeof prefix, "<%d>", priority);
  char sep[] = ": ", nl[] = "\n";
  iovec v[5];
  int n = 0;
  auto add = [&](const char* p, std::size_t len) {
    if (len > 0) v[n++] = {const_cast<char*>(p), len};
  };
  add(prefix, prefix_n > 0 ? static_cast<std::size_t>(prefix_n) : 0);
  if (!name.empty()) {
    add(name.data(), name.size());
    add(sep, 2);
  }
  add(text.data(), text.size());
  add(nl, 1);
  const ssize_t w = ::writev(fd, v, n);
  (void)w;  // nowhere left to report a failed log write
}

void StderrSink::sink_it_(const spdlog::details::log_msg& msg) {
  write_line(fd_, -1, std::string_view(msg.logger_name.data(), msg.logger_name.size()),
             std::string_view(msg.payload.data(), msg.payload.size()));
}

}  // namespace tcestd::daemon::log
