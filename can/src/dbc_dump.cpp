#include "tcestd/can/dbc_dump.hpp"

#include "number_text.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>

namespace tcestd::can {
namespace {

// JSON has no NaN or infinity: those are null.
void append_number(std::string& out, double value) {
  if (!std::isfinite(value))
    out += "null";
  else
    chars::append_shortest(out, value);
}

void append_uint(std::string& out, std::uint64_t value) {
  chars::append_int(out, value);
}

// Length of the well-formed UTF-8 sequence at text[i], 0 when there is none.
std::size_t utf8_length(std::string_view text, std::size_t i) {
  const auto b = static_cast<unsigned char>(text[i]);
  std::size_t n = 0;
  std::uint32_t cp = 0;
  if (b >= 0xC2 && b <= 0xDF) {
    n = 2;
    cp = b & 0x1Fu;
  } else if (b >= 0xE0 && b <= 0xEF) {
    n = 3;
    cp = b & 0x0Fu;
  } else if (b >= 0xF0 && b <= 0xF4) {
    n = 4;
    cp = b & 0x07u;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    const auto c = static_cast<unsigned char>(text[i + k]);
    if ((c & 0xC0u) != 0x80u) return 0;
    cp = (cp << 6) | (c & 0x3Fu);
  }
  // Overlong forms, surrogates and code points above U+10FFFF are not UTF-8.
  if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
      (cp >= 0xD800 && cp <= 0xDFFF))
    return 0;
  return n;
}

void append_json_string(std::string& out, std::string_view text) {
  out.push_back('"');
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    char esc[8];
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(static_cast<char>(c));
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7F) {
      std::snprintf(esc, sizeof esc, "\\u%04x", c);
      out += esc;
    } else if (c >= 0x80) {
      const std::size_t n = utf8_length(text, i);
      if (n > 0) {
        out.append(text.substr(i, n));
        i += n;
        continue;
      }
      std::snprintf(esc, sizeof esc, "\\u%04x", c);  // Latin-1
      out += esc;
    } else {
      out.push_back(static_cast<char>(c));
    }
    ++i;
  }
  out.push_back('"');
}

const char* order_name(ByteOrder order) {
  return order == ByteOrder::kIntel ? "intel" : "motorola";
}

std::string number_text(double value) {
  std::string s;
  append_number(s, value);
  return s;
}

std::string multiplexing_text(const DbcSignal& s) {
  std::string out;
  if (s.is_multiplexor) out = "multiplexor";
  if (s.is_multiplexed) {
    if (!out.empty()) out += ", ";
    if (s.multiplex_ranges.empty()) {
      out += "present when the multiplexor is " + std::to_string(s.multiplex_value);
    } else {
      out += "present when " + s.multiplexor + " is in";
      for (std::size_t i = 0; i < s.multiplex_ranges.size(); ++i) {
        out += i == 0 ? " " : ", ";
        out += std::to_string(s.multiplex_ranges[i].first) + "-" +
               std::to_string(s.multiplex_ranges[i].second);
      }
    }
  }
  return out;
}

const char* type_name(const SignalLayout& l) {
  switch (l.value_type) {
    case ValueType::kFloat32:
      return "float (IEEE 754, 32 bits)";
    case ValueType::kFloat64:
      return "double (IEEE 754, 64 bits)";
    default:
      return "integer";
  }
}

}  // namespace

std::string dump_dbc_text(const DbcParseResult& r, std::string_view file_name) {
  std::string out;
  const std::string rule(72, '-');
  out += "================================= Messages =================================\n";
  for (const DbcMessage& m : r.db.messages) {
    char id[32];
    std::snprintf(id, sizeof id, "0x%x%s", m.id, m.extended ? " (extended)" : "");
    out += "\n  " + rule + "\n\n";
    out += "  Name:        " + m.name + "\n";
    out += "  Id:          " + std::string(id) + "\n";
    out += "  Length:      " + std::to_string(m.length) + " bytes\n";
    out += "  Cycle time:  " +
           (m.cycle_time_ms > 0 ? std::to_string(m.cycle_time_ms) + " ms" : std::string("-")) +
           "\n";
    out += "  Transmitter: " + (m.transmitter.empty() ? std::string("-") : m.transmitter) + "\n";
    if (!m.comment.empty()) out += "  Comment:     " + m.comment + "\n";
    out += "  Signals:     " + std::to_string(m.signals.size()) + "\n";
    for (const DbcSignal& s : m.signals) {
      out += "\n    Name:          " + s.name + "\n";
      out += "    Start bit:     " + std::to_string(s.layout.start_bit) + "\n";
      out += "    Length:        " + std::to_string(s.layout.length) + " bits\n";
      out += "    Byte order:    " + std::string(order_name(s.layout.order)) + "\n";
      out += "    Type:          " + std::string(type_name(s.layout)) + ", " +
             (s.layout.is_signed ? "signed" : "unsigned") + "\n";
      out += "    Factor:        " + number_text(s.layout.factor) + "\n";
      out += "    Offset:        " + number_text(s.layout.offset) + "\n";
      out += "    Minimum:       " + number_text(s.minimum) + "\n";
      out += "    Maximum:       " + number_text(s.maximum) + "\n";
      out += "    Unit:          " + (s.unit.empty() ? std::string("-") : s.unit) + "\n";
      const std::string mux = multiplexing_text(s);
      if (!mux.empty()) out += "    Multiplexing:  " + mux + "\n";
      if (!s.value_descriptions.empty()) {
        out += "    Value table:\n";
        for (const auto& [value, text] : s.value_descriptions)
          out += "      " + std::to_string(value) + " " + text + "\n";
      }
    }
  }
  out += "\n  " + rule + "\n\n";
  out += "================================= Warnings =================================\n\n";
  for (const DbcError& e : r.errors)
    out += std::string(file_name) + ":" + std::to_string(e.line) + ":" + std::to_string(e.column) +
           ": " + e.message + "\n";
  out += std::to_string(r.db.messages.size()) + " messages, " +
         std::to_string(r.db.signal_count()) + " signals, " + std::to_string(r.errors.size()) +
         " warnings\n";
  return out;
}

std::string dump_dbc_json(const DbcParseResult& r) {
  std::string out = "{\"messages\": [";
  for (std::size_t i = 0; i < r.db.messages.size(); ++i) {
    const DbcMessage& m = r.db.messages[i];
    out += i == 0 ? "\n  " : ",\n  ";
    out += "{\"id\": ";
    append_uint(out, m.id);
    out += m.extended ? ", \"extended\": true" : ", \"extended\": false";
    out += ", \"name\": ";
    append_json_string(out, m.name);
    out += ", \"length\": ";
    append_uint(out, m.length);
    out += ", \"signals\": [";
    for (std::size_t k = 0; k < m.signals.size(); ++k) {
      const DbcSignal& s = m.signals[k];
      out += k == 0 ? "\n    " : ",\n    ";
      out += "{\"name\": ";
      append_json_string(out, s.name);
      out += ", \"start_bit\": ";
      append_uint(out, s.layout.start_bit);
      out += ", \"length\": ";
      append_uint(out, s.layout.length);
      out += ", \"byte_order\": \"";
      out += order_name(s.layout.order);
      out += s.layout.is_signed ? "\", \"signed\": true" : "\", \"signed\": false";
      out += ", \"factor\": ";
      append_number(out, s.layout.factor);
      out += ", \"offset\": ";
      append_number(out, s.layout.offset);
      out += ", \"minimum\": ";
      append_number(out, s.minimum);
      out += ", \"maximum\": ";
      append_number(out, s.maximum);
      out += ", \"unit\": ";
      append_json_string(out, s.unit);
      out += "}";
    }
    out += m.signals.empty() ? "]}" : "\n  ]}";
  }
  out += r.db.messages.empty() ? "],\n \"warnings\": [" : "\n ],\n \"warnings\": [";
  for (std::size_t i = 0; i < r.errors.size(); ++i) {
    const DbcError& e = r.errors[i];
    out += i == 0 ? "\n  " : ",\n  ";
    out += "{\"line\": ";
    append_uint(out, static_cast<std::uint64_t>(e.line));
    out += ", \"column\": ";
    append_uint(out, static_cast<std::uint64_t>(e.column));
    out += ", \"message\": ";
    append_json_string(out, e.message);
    out += "}";
  }
  out += r.errors.empty() ? "]}\n" : "\n ]}\n";
  return out;
}

}  // namespace tcestd::can
