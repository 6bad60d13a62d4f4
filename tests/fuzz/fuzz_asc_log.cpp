// libFuzzer: the Vector ASC reader, a file's lines in order through one AscParser (so the
// header's base and relative times reach the frame lines). Every result is one of the four,
// an error names a reason and a column on the line, a frame fits its kind.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tcestd/can/asc_log.hpp"

using namespace tcestd::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  AscParser parser;
  AscRecord rec;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    const std::string_view line = text.substr(0, nl);
    const AscLineResult res = parser.parse_line(line, rec);
    switch (res.status) {
      case AscStatus::kError:
        if (res.reason == nullptr || res.column < 1 ||
            static_cast<std::size_t>(res.column) > line.size() + 1)
          std::abort();
        break;
      case AscStatus::kFrame:
        if (rec.frame.len > (rec.frame.fd ? kFdMaxLen : kClassicMaxLen)) std::abort();
        if (rec.channel == 0 || rec.time_ns < 0) std::abort();
        if (rec.frame.id > (rec.frame.extended ? kEffMask : kSffMask)) std::abort();
        break;
      case AscStatus::kStart:
        if (rec.start.month < 1 || rec.start.month > 12 || rec.start.hour > 23) std::abort();
        break;
      case AscStatus::kSkip:
        break;
    }
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
  return 0;
}
