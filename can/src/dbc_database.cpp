// Queries of a read DBC database: messages and signals by name or id, and whether a
// multiplexed signal is carried by a payload.
#include "tcestd/can/dbc.hpp"

#include <optional>

namespace tcestd::can {

const DbcSignal* DbcMessage::find_signal(std::string_view signal_name) const {
  for (const DbcSignal& s : signals) {
    if (s.name == signal_name) return &s;
  }
  return nullptr;
}

const DbcMessage* DbcDatabase::find_message(std::string_view message_name) const {
  for (const DbcMessage& m : messages) {
    if (m.name == message_name) return &m;
  }
  return nullptr;
}

const DbcMessage* DbcDatabase::find_message(std::uint32_t id, bool extended) const {
  for (const DbcMessage& m : messages) {
    if (m.id == id && m.extended == extended) return &m;
  }
  return nullptr;
}

std::size_t DbcDatabase::signal_count() const {
  std::size_t n = 0;
  for (const DbcMessage& m : messages) n += m.signals.size();
  return n;
}

namespace {

// The multiplexor a multiplexed signal depends on: the one SG_MUL_VAL_ names, else the
// message's top-level `M`.
const DbcSignal* multiplexor_of(const DbcMessage& m, const DbcSignal& s) {
  if (!s.multiplexor.empty()) return m.find_signal(s.multiplexor);
  for (const DbcSignal& c : m.signals)
    if (c.is_multiplexor && !c.is_multiplexed) return &c;
  return nullptr;
}

bool present(const DbcMessage& m, const DbcSignal& s, const std::uint8_t* data, std::uint8_t len,
             std::size_t depth) {
  if (!s.is_multiplexed) return true;
  // A chain of multiplexors is at most as long as the message has signals; longer is a cycle.
  if (depth > m.signals.size()) return false;
  const DbcSignal* mux = multiplexor_of(m, s);
  if (mux == nullptr || mux == &s || bytes_needed(mux->layout) > len) return false;
  if (!present(m, *mux, data, len, depth + 1)) return false;
  const std::uint64_t raw = extract_raw(mux->layout, data);
  if (s.multiplex_ranges.empty()) return raw == s.multiplex_value;
  for (const auto& [first, last] : s.multiplex_ranges)
    if (raw >= first && raw <= last) return true;
  return false;
}

}  // namespace

bool signal_present(const DbcMessage& m, const DbcSignal& s, const std::uint8_t* data,
                    std::uint8_t len) {
  return present(m, s, data, len, 0);
}

std::optional<double> decode_signal(const DbcMessage& m, const DbcSignal& s,
                                    const std::uint8_t* data, std::uint8_t len) {
  if (!signal_present(m, s, data, len)) return std::nullopt;
  return decode(s.layout, data, len);
}

}  // namespace tcestd::can
