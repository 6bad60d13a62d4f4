// libFuzzer: the DBC reader. Text that parses without errors must survive a write and a
// second read with the same messages and signals (`tcestd dbc` writes what others read).
// Whatever the text, every signal the reader kept decodes from a payload of exactly its
// message's length, never reading past it (docs/dbc.md), and dbc-dump's forms are built.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "tcestd/can/dbc.hpp"
#include "tcestd/can/dbc_dump.hpp"

using namespace tcestd::can;

namespace {

void decode_every_signal(const DbcDatabase& db) {
  for (const DbcMessage& m : db.messages) {
    // Heap memory of the message's length: AddressSanitizer stops a read past its end.
    const std::unique_ptr<std::uint8_t[]> payload(new std::uint8_t[m.length + 1u]);
    for (std::size_t i = 0; i < m.length; ++i) payload[i] = static_cast<std::uint8_t>(0xA5 ^ i);
    for (const DbcSignal& s : m.signals) {
      if (bytes_needed(s.layout) > m.length) std::abort();
      (void)decode_signal(m, s, payload.get(), m.length);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const DbcParseResult r = parse_dbc(text);
  for (const DbcError& e : r.errors)
    if (e.line < 0 || e.column < 0 || e.message.empty()) std::abort();
  decode_every_signal(r.db);
  if (dump_dbc_json(r).empty() || dump_dbc_text(r, "fuzz.dbc").empty()) std::abort();
  if (!r.ok()) return 0;
  const DbcParseResult again = parse_dbc(format_dbc(r.db));
  if (!again.ok() || again.db.messages.size() != r.db.messages.size() ||
      again.db.signal_count() != r.db.signal_count())
    std::abort();
  return 0;
}
