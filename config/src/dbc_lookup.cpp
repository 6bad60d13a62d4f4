#include <algorithm>
#include <cstdio>
#include <optional>

#include "dbc_sources.hpp"
#include "tcestd/can/frame.hpp"
#include "tcestd/config/units.hpp"

namespace tcestd::config {
namespace detail {

// Find a DBC message by name: in the file named by `dbc:` if given, else in all of them.
const can::DbcMessage* find_message(const Ctx& ctx, const std::vector<LoadedDbc>& dbcs,
                                    const YAML::Node& msg_node, const std::string& dbc_name,
                                    const std::string& name) {
  const can::DbcMessage* found = nullptr;
  std::string where;
  std::string searched;
  bool any_failed = false;
  for (const auto& d : dbcs) {
    if (!dbc_name.empty() && d.name != dbc_name) continue;
    any_failed |= d.failed;
    if (d.failed) continue;
    d.used.insert(name);
    searched += (searched.empty() ? "" : ", ") + d.name;
    if (const can::DbcMessage* m = d.db.find_message(name)) {
      if (found) {
        ctx.error(msg_node.Mark(), "message '" + name + "' is in both " + where + " and " + d.name +
                                       "; say which with 'dbc:'");
        return nullptr;
      }
      found = m;
      where = d.name;
    }
  }
  if (!found && any_failed) return nullptr;  // the DBC's own errors say why
  if (!found) {
    if (searched.empty())
      ctx.error(msg_node.Mark(), dbc_name.empty()
                                     ? "message '" + name + "' named but no DBC file is loaded"
                                     : "DBC file '" + dbc_name + "' is not in the 'dbc' list");
    else
      ctx.error(msg_node.Mark(), "message '" + name + "' not found in " + searched);
  }
  return found;
}

// A DBC may keep an id above 0x7FF without the extended flag (dbc.hpp): no frame carries it,
// so an input or trigger that names the message could never be received.
bool receivable(const Ctx& ctx, const YAML::Node& msg_node, const can::DbcMessage& m) {
  if (m.extended || m.id <= can::kSffMask) return true;
  char id[40];
  std::snprintf(id, sizeof id, "%u (0x%X)", m.id, m.id);
  ctx.error(msg_node.Mark(), "message '" + m.name + "' (DBC line " + std::to_string(m.line) +
                                 ") has id " + id +
                                 " without the extended flag (bit 31): expected at most 0x7FF "
                                 "for a standard frame");
  return false;
}

}  // namespace detail

std::optional<SignalSource> find_dbc_signal(const Config& c, const std::string& message,
                                            const std::string& signal, std::string& why) {
  for (std::size_t i = 0; i < c.dbcs.size(); ++i) {
    const can::DbcMessage* m = c.dbcs[i].find_message(message);
    if (!m) continue;
    if (i < c.dbc_warnings.size()) {
      for (const can::DbcError& e : c.dbc_warnings[i].warnings) {
        if (std::find(e.messages.begin(), e.messages.end(), message) == e.messages.end()) continue;
        why = c.dbc_warnings[i].path + ":" + std::to_string(e.line) + ":" +
              std::to_string(e.column) + ": " + e.message + " (in message '" + message +
              "', which the reference uses)";
        return std::nullopt;
      }
    }
    const can::DbcSignal* sg = m->find_signal(signal);
    if (!sg) {
      why = "signal '" + signal + "' not found in message '" + message + "'";
      return std::nullopt;
    }
    SignalSource s;
    s.id = m->id;
    s.extended = m->extended;
    s.frame_len = m->length;
    s.layout = sg->layout;
    s.unit = sg->unit;
    if (const auto conv = lookup_unit(sg->unit)) {
      s.si_scale = conv->scale;
      s.si_offset = conv->offset;
    }
    s.has_range = sg->minimum < sg->maximum;
    s.minimum = sg->minimum;
    s.maximum = sg->maximum;
    s.period_ns = std::int64_t{m->cycle_time_ms} * 1'000'000;
    s.timeout_ns = 10 * s.period_ns;
    s.message = message;
    s.signal = signal;
    return s;
  }
  why = "message '" + message + "' not found in the configuration's DBC files";
  return std::nullopt;
}

}  // namespace tcestd::config
