// libFuzzer: the DBC reader. Text that parses without errors must survive a write and a
// second read with the same messages and signals (`tcestd dbc` writes what others read).
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tcestd/can/dbc.hpp"

using namespace tcestd::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const DbcParseResult r = parse_dbc(text);
  for (const DbcError& e : r.errors)
    if (e.line < 0 || e.column < 0 || e.message.empty()) std::abort();
  if (!r.ok()) return 0;
  const DbcParseResult again = parse_dbc(format_dbc(r.db));
  if (!again.ok() || again.db.messages.size() != r.db.messages.size() ||
      again.db.signal_count() != r.db.signal_count())
    std::abort();
  return 0;
}
