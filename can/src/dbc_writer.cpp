// The DBC writer: a database back as DBC text, as CANdb++ lays it out (dbc.hpp format_dbc).
#include <algorithm>
#include <string>
#include <string_view>

#include "dbc_syntax.hpp"
#include "number_text.hpp"
#include "tcestd/can/dbc.hpp"

namespace tcestd::can {
namespace {

using dbc::kNoNode;
using dbc::raw_id;

// What format_dbc lists under NS_, as CANdb++ writes it.
// clang-format off
constexpr std::string_view kNewSymbols[] = {
    "NS_DESC_", "CM_", "BA_DEF_", "BA_", "VAL_", "CAT_DEF_", "CAT_", "FILTER", "BA_DEF_DEF_",
    "EV_DATA_", "ENVVAR_DATA_", "SGTYPE_", "SGTYPE_VAL_", "BA_DEF_SGTYPE_", "BA_SGTYPE_",
    "SIG_TYPE_REF_", "VAL_TABLE_", "SIG_GROUP_", "SIG_VALTYPE_", "SIGTYPE_VALTYPE_", "BO_TX_BU_",
    "BA_DEF_REL_", "BA_REL_", "BA_DEF_DEF_REL_", "BU_SG_REL_", "BU_EV_REL_", "BU_BO_REL_",
    "SG_MUL_VAL_"};
// clang-format on

using chars::append_int;
using chars::append_shortest;

void append_quoted(std::string& out, std::string_view text) {
  out.push_back('"');
  for (const char c : text) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  out.push_back('"');
}

void append_node(std::string& out, const std::string& node) {
  out.append(node.empty() ? kNoNode : std::string_view(node));
}

}  // namespace

std::string format_dbc(const DbcDatabase& db) {
  std::string out;
  out.reserve(256 + db.messages.size() * 512);
  out += "VERSION ";
  append_quoted(out, db.version);
  out += "\n\n\nNS_ :\n";
  for (const std::string_view symbol : kNewSymbols) {
    out += "\t";
    out += symbol;
    out += "\n";
  }
  out += "\nBS_:\n\nBU_:";
  for (const std::string& node : db.nodes) {
    out += ' ';
    out += node;
  }
  out += "\n\n";

  for (const DbcMessage& m : db.messages) {
    out += "\nBO_ ";
    append_int(out, raw_id(m.id, m.extended));
    out += ' ';
    out += m.name;
    out += ": ";
    append_int(out, static_cast<unsigned>(m.length));
    out += ' ';
    append_node(out, m.transmitter);
    out += '\n';
    for (const DbcSignal& s : m.signals) {
      out += " SG_ ";
      out += s.name;
      if (s.is_multiplexed) {
        out += " m";
        append_int(out, s.multiplex_value);
        if (s.is_multiplexor) out += 'M';
      } else if (s.is_multiplexor) {
        out += " M";
      }
      out += " : ";
      append_int(out, static_cast<unsigned>(s.layout.start_bit));
      out += '|';
      append_int(out, static_cast<unsigned>(s.layout.length));
      out += s.layout.order == ByteOrder::kIntel ? "@1" : "@0";
      out += s.layout.is_signed ? "- (" : "+ (";
      append_shortest(out, s.layout.factor);
      out += ',';
      append_shortest(out, s.layout.offset);
      out += ") [";
      append_shortest(out, s.minimum);
      out += '|';
      append_shortest(out, s.maximum);
      out += "] ";
      append_quoted(out, s.unit);
      out += ' ';
      if (s.receivers.empty()) out += kNoNode;
      for (std::size_t i = 0; i < s.receivers.size(); ++i) {
        if (i > 0) out += ',';
        out += s.receivers[i];
      }
      out += '\n';
    }
  }
  out += "\n\n";

  for (const DbcMessage& m : db.messages) {
    if (!m.comment.empty()) {
      out += "CM_ BO_ ";
      append_int(out, raw_id(m.id, m.extended));
      out += ' ';
      append_quoted(out, m.comment);
      out += ";\n";
    }
    for (const DbcSignal& s : m.signals) {
      if (s.comment.empty()) continue;
      out += "CM_ SG_ ";
      append_int(out, raw_id(m.id, m.extended));
      out += ' ';
      out += s.name;
      out += ' ';
      append_quoted(out, s.comment);
      out += ";\n";
    }
  }

  int max_cycle = 65535;
  for (const DbcMessage& m : db.messages) max_cycle = std::max(max_cycle, m.cycle_time_ms);
  out += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 ";
  append_int(out, max_cycle);
  out += ";\nBA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n";
  for (const DbcMessage& m : db.messages) {
    if (m.cycle_time_ms == 0) continue;
    out += "BA_ \"GenMsgCycleTime\" BO_ ";
    append_int(out, raw_id(m.id, m.extended));
    out += ' ';
    append_int(out, m.cycle_time_ms);
    out += ";\n";
  }

  for (const DbcMessage& m : db.messages) {
    for (const DbcSignal& s : m.signals) {
      if (s.value_descriptions.empty()) continue;
      out += "VAL_ ";
      append_int(out, raw_id(m.id, m.extended));
      out += ' ';
      out += s.name;
      // Highest value first, as CANdb++ writes them.
      for (auto it = s.value_descriptions.rbegin(); it != s.value_descriptions.rend(); ++it) {
        out += ' ';
        append_int(out, it->first);
        out += ' ';
        append_quoted(out, it->second);
      }
      out += " ;\n";
    }
  }

  for (const DbcMessage& m : db.messages) {
    for (const DbcSignal& s : m.signals) {
      if (s.layout.value_type == ValueType::kInteger) continue;
      out += "SIG_VALTYPE_ ";
      append_int(out, raw_id(m.id, m.extended));
      out += ' ';
      out += s.name;
      out += s.layout.value_type == ValueType::kFloat32 ? " : 1;\n" : " : 2;\n";
    }
  }
  for (const DbcMessage& m : db.messages) {
    for (const DbcSignal& s : m.signals) {
      if (s.multiplexor.empty() || s.multiplex_ranges.empty()) continue;
      out += "SG_MUL_VAL_ ";
      append_int(out, raw_id(m.id, m.extended));
      out += ' ';
      out += s.name;
      out += ' ';
      out += s.multiplexor;
      for (std::size_t i = 0; i < s.multiplex_ranges.size(); ++i) {
        out += i == 0 ? " " : ", ";
        append_int(out, s.multiplex_ranges[i].first);
        out += '-';
        append_int(out, s.multiplex_ranges[i].second);
      }
      out += ";\n";
    }
  }
  return out;
}

}  // namespace tcestd::can
