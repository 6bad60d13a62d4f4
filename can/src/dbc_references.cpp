// The DBC reader's second half: the statements that name a message or signal by id (CM_, BA_,
// VAL_, SG_MUL_VAL_, SIG_VALTYPE_) applied once every BO_ is read, and the messages named in
// the errors recorded while only their id was known.
#include <algorithm>
#include <string>

#include "dbc_parser.hpp"

namespace tcestd::can::dbc {

void Parser::resolve_references() {
  for (Reference& ref : refs_) {
    subject_.clear();
    subject_id_.reset();
    const auto it = index_.find(ref.raw_id);
    if (it == index_.end()) {
      if (ignored_ids_.count(ref.raw_id) == 0) {
        fail(ref.id_pos, std::string("expected the id of a BO_ message in ") + ref.statement +
                             ": no message has id " + std::to_string(ref.raw_id));
      }
      continue;
    }
    DbcMessage& m = out_.db.messages[it->second];
    subject_ = m.name;
    if (ref.signal.empty()) {
      if (ref.kind == Reference::Kind::kComment) m.comment = std::move(ref.text);
      if (ref.kind == Reference::Kind::kCycleTime) m.cycle_time_ms = ref.cycle_time_ms;
      continue;
    }
    DbcSignal* s = nullptr;
    for (DbcSignal& candidate : m.signals) {
      if (candidate.name == ref.signal) {
        s = &candidate;
        break;
      }
    }
    if (s == nullptr) {
      if (rejected_signals_.count({ref.raw_id, std::string(ref.signal)}) == 0) {
        fail(ref.signal_pos, std::string("expected a signal of message '") + m.name + "' in " +
                                 ref.statement + ": it has no signal '" + std::string(ref.signal) +
                                 "'");
      }
      continue;
    }
    if (ref.kind == Reference::Kind::kComment) s->comment = std::move(ref.text);
    if (ref.kind == Reference::Kind::kValues) s->value_descriptions = std::move(ref.values);
    if (ref.kind == Reference::Kind::kMultiplexRanges) apply_multiplex_ranges(ref, m, *s);
    if (ref.kind == Reference::Kind::kValueType) apply_value_type(ref, *s);
  }
  // A signal whose value type does not fit its length would decode as garbage: dropped.
  for (const auto& dropped : dropped_signals_) {
    auto& sigs = out_.db.messages[dropped.first].signals;
    const std::string& name = dropped.second;
    sigs.erase(std::remove_if(sigs.begin(), sigs.end(),
                              [&](const DbcSignal& x) { return x.name == name; }),
               sigs.end());
  }
}

void Parser::apply_multiplex_ranges(const Reference& ref, const DbcMessage& m, DbcSignal& s) {
  const DbcSignal* mux = m.find_signal(ref.multiplexor);
  if (mux == nullptr) {
    notice(ref.multiplexor_pos, "expected a multiplexor of message '" + m.name +
                                    "' in SG_MUL_VAL_: it has no signal '" +
                                    std::string(ref.multiplexor) + "'");
    return;
  }
  if (!mux->is_multiplexor || !s.is_multiplexed || mux == &s) {
    notice(ref.multiplexor_pos,
           "expected SG_MUL_VAL_ to name a multiplexed signal (m<k>) and "
           "a multiplexor (M) of message '" +
               m.name + "'; '" + s.name + "' on '" + mux->name + "' is ignored");
    return;
  }
  s.multiplexor = mux->name;
  s.multiplex_ranges = ref.ranges;
}

void Parser::apply_value_type(const Reference& ref, DbcSignal& s) {
  using tcestd::can::ValueType;
  if (ref.value_type > 2) {
    notice(ref.value_type_pos,
           "expected value type 0, 1 (float) or 2 (double) in "
           "SIG_VALTYPE_: the signal stays an integer");
    return;
  }
  const ValueType type = ref.value_type == 1   ? ValueType::kFloat32
                         : ref.value_type == 2 ? ValueType::kFloat64
                                               : ValueType::kInteger;
  const unsigned bits = ref.value_type == 1 ? 32u : 64u;
  if (type != ValueType::kInteger && s.layout.length != bits) {
    notice(ref.value_type_pos, "expected a " + std::to_string(bits) +
                                   "-bit signal for value type " + std::to_string(ref.value_type) +
                                   ": '" + s.name + "' has " + std::to_string(s.layout.length) +
                                   " bits and is dropped");
    dropped_signals_.emplace_back(index_.at(ref.raw_id), s.name);
    return;
  }
  s.layout.value_type = type;
}

// Errors recorded while only a message's id was known get its name once all BO_ are read.
void Parser::resolve_subjects() {
  for (const auto& [index, raw] : pending_subjects_) {
    const auto it = index_.find(raw);
    if (it != index_.end())
      out_.errors[index].messages.push_back(out_.db.messages[it->second].name);
  }
}

}  // namespace tcestd::can::dbc
