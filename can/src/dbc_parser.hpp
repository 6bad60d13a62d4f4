// The DBC reader: the statements of the format read over the scanner (dbc_scanner.hpp), and
// the references of CM_, BA_, VAL_, SG_MUL_VAL_ and SIG_VALTYPE_ to messages and signals,
// collected during the pass and resolved at its end (dbc_references.cpp), so their order in
// the file does not matter and an unknown id is reported at the statement that names it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "dbc_scanner.hpp"
#include "tcestd/can/dbc.hpp"

namespace tcestd::can::dbc {

// A CM_/BA_/VAL_/SG_MUL_VAL_/SIG_VALTYPE_ statement's target and payload, applied once all
// messages are known.
struct Reference {
  enum class Kind { kComment, kCycleTime, kCheck, kValues, kMultiplexRanges, kValueType };
  Kind kind = Kind::kCheck;
  const char* statement = "";
  std::uint32_t raw_id = 0;
  Pos id_pos;
  std::string_view signal;  // empty when the statement refers to the message itself
  Pos signal_pos;
  std::string text;
  int cycle_time_ms = 0;
  std::map<std::int64_t, std::string> values;
  std::string_view multiplexor;  // SG_MUL_VAL_
  Pos multiplexor_pos;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
  std::uint64_t value_type = 0;  // SIG_VALTYPE_
  Pos value_type_pos;
};

class Parser : public Scanner {
 public:
  Parser(std::string_view text, DbcParseResult& out) : Scanner(text, out) {}

  void run();

 private:
  static constexpr std::size_t kNoMessage = std::numeric_limits<std::size_t>::max();
  static constexpr std::size_t kSkippedMessage = kNoMessage - 1;

  // ---- statements (dbc_parser.cpp) ------------------------------------------------------------
  bool statement(std::string_view keyword);
  bool parse_version();
  bool skip_new_symbols();
  bool parse_nodes();
  bool parse_message();
  bool parse_message_rest(std::uint32_t raw, Pos id_pos);
  static bool parse_multiplex(std::string_view word, DbcSignal& s);
  bool parse_signal();
  bool read_target(Reference& ref, bool with_signal);
  bool parse_comment();
  bool parse_attribute();
  bool parse_value_descriptions();
  bool parse_multiplex_ranges();
  bool parse_value_type();
  bool skip_statement(std::string_view keyword);

  // ---- references (dbc_references.cpp) --------------------------------------------------------
  void resolve_references();
  void apply_multiplex_ranges(const Reference& ref, const DbcMessage& m, DbcSignal& s);
  void apply_value_type(const Reference& ref, DbcSignal& s);
  void resolve_subjects();

  Pos statement_start_;
  std::size_t current_ = kNoMessage;                      // message the next SG_ line belongs to
  std::unordered_map<std::uint32_t, std::size_t> index_;  // raw BO_ id -> messages index
  std::unordered_set<std::uint32_t> ignored_ids_;         // skipped or broken BO_ ids
  std::set<std::pair<std::uint32_t, std::string>> rejected_signals_;
  std::vector<Reference> refs_;
  std::vector<std::pair<std::size_t, std::string>> dropped_signals_;  // message, signal
};

}  // namespace tcestd::can::dbc
