// libFuzzer: the candump log-line parser. A line that parses must format back into a line
// that parses to the same frame (what `tcestd replay --out` then canplayer relies on).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "tcestd/can/candump_log.hpp"

using namespace tcestd::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  LogRecord rec;
  const LineResult res = parse_log_line(line, rec);
  if (res.status == LineStatus::kError && res.reason == nullptr) std::abort();
  if (res.status != LineStatus::kFrame) return 0;
  if (rec.frame.len > (rec.frame.fd ? kFdMaxLen : kClassicMaxLen)) std::abort();
  char buf[kMaxLogLine];
  const std::size_t n = format_log_line(buf, rec.time_ns, rec.iface, rec.frame);
  if (n == 0 || n > kMaxLogLine || buf[n - 1] != '\n') std::abort();
  LogRecord again;
  if (parse_log_line(std::string_view(buf, n), again).status != LineStatus::kFrame) std::abort();
  const Frame& a = rec.frame;
  const Frame& b = again.frame;
  if (a.id != b.id || a.extended != b.extended || a.kind != b.kind || a.len != b.len ||
      a.fd != b.fd || std::memcmp(a.data.data(), b.data.data(), a.len) != 0)
    std::abort();
  return 0;
}
