// The DBC reader (dbc.hpp). A hand-written single-pass scanner over the text (dbc_scanner.hpp):
// statements are read token by token, errors are collected with their position and the reader
// resynchronises at the next line that starts with a keyword, so one pass reports every
// problem in a file.
#include "dbc_parser.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <new>
#include <optional>
#include <system_error>
#include <utility>

#include "tcestd/can/frame.hpp"

namespace tcestd::can::dbc {
namespace {

// CANdb++ parks signals that belong to no frame in this pseudo-message (id 0xC0000000, DLC 0).
// It is not a frame the daemon can receive, so it is skipped together with the statements that
// refer to it.
constexpr std::string_view kIndependentSignals = "VECTOR__INDEPENDENT_SIG_MSG";
constexpr std::string_view kCycleTimeAttribute = "GenMsgCycleTime";
constexpr std::uint64_t kMaxPayloadBytes = 64;

// A BO_ id with bit 31 set carries a 29-bit identifier: bits 29 and 30 belong to no frame, as
// a hand layout's 'id' above 0x1FFFFFFF does not. (An id above 0x7FF without bit 31 is kept as
// written: real files use it, see dbc.hpp.)
const char* extended_id_error(std::uint32_t raw) {
  if ((raw & kExtendedFlag) != 0 && (raw & ~kExtendedFlag) > kEffMask)
    return "expected an extended message id (bit 31 set) of 2147483648 to 2684354559, a "
           "29-bit identifier of at most 0x1FFFFFFF";
  return nullptr;
}

}  // namespace

void Parser::run() {
  // A UTF-8 byte order mark is not part of line 1's columns.
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") {
    cur_.pos = 3;
    cur_.line_start = 3;
  }
  while (true) {
    multiline_ = true;
    skip_ws();
    if (eof()) break;
    error_recorded_ = false;
    subject_.clear();
    subject_id_.reset();
    statement_start_ = here();
    const std::string_view keyword = scan_ident();
    last_end_ = cur_;
    // SG_ lines belong to the BO_ above them; any other statement closes the message.
    if (keyword != "SG_") current_ = kNoMessage;
    if (!statement(keyword)) resync();
  }
  resolve_references();
  resolve_subjects();
  std::stable_sort(out_.errors.begin(), out_.errors.end(),
                   [](const DbcError& a, const DbcError& b) {
                     return a.line != b.line ? a.line < b.line : a.column < b.column;
                   });
}

bool Parser::statement(std::string_view keyword) {
  if (keyword == "BO_") return parse_message();
  if (keyword == "SG_") return parse_signal();
  if (keyword == "BA_") return parse_attribute();
  if (keyword == "VAL_") return parse_value_descriptions();
  if (keyword == "CM_") return parse_comment();
  if (keyword == "SG_MUL_VAL_") return parse_multiplex_ranges();
  if (keyword == "SIG_VALTYPE_") return parse_value_type();
  if (keyword == "VERSION") return parse_version();
  if (keyword == "NS_") return skip_new_symbols();
  if (keyword == "BS_") {
    skip_to_eol();  // bit timing: obsolete, and without a ';' when empty
    return true;
  }
  if (keyword == "BU_") return parse_nodes();
  if (is_keyword(keyword)) return skip_statement(keyword);
  return fail(statement_start_,
              "expected a DBC keyword (VERSION, BU_, BO_, SG_, CM_, BA_, VAL_, ...) at the "
              "start of a statement");
}

bool Parser::parse_version() {
  multiline_ = false;
  std::string version;
  if (!read_string(version)) return expected("expected version string in quotes after VERSION");
  out_.db.version = std::move(version);
  return expect_eol("expected end of line after version string");
}

// NS_ : is followed by indented keyword lines (the symbols the file may use); nothing in them
// matters to a reader, so skip every line that starts with a blank.
bool Parser::skip_new_symbols() {
  skip_to_eol();
  while (!eof()) {
    const std::size_t next = cur_.pos + 1;
    if (next >= text_.size()) break;
    const char c = text_[next];
    if (!is_blank(c) && c != '\n') break;
    bump();
    skip_to_eol();
  }
  mark_end();
  return true;
}

// The node list may go on over indented lines (tesla_can.dbc writes one node a line): the
// format separates tokens by any white space, and no statement starts indented.
bool Parser::parse_nodes() {
  multiline_ = false;
  if (!expect_char(':', "expected ':' after BU_")) return false;
  while (true) {
    skip_blanks();
    if (!eof() && peek() == '\n' && cur_.pos + 1 < text_.size() && is_blank(text_[cur_.pos + 1]) &&
        !next_line_is_keyword()) {
      bump();
      continue;
    }
    if (eof() || peek() == '\n') return true;
    const std::string_view node = ident();
    if (node.empty()) return expected("expected node name or end of line in BU_");
    if (node != kNoNode) out_.db.nodes.emplace_back(node);
  }
}

bool Parser::parse_message() {
  multiline_ = false;
  current_ = kSkippedMessage;  // until the BO_ line is good, its SG_ lines are ignored
  const Pos id_pos = token_pos();
  const auto id = read_uint(std::numeric_limits<std::uint32_t>::max());
  if (!id) return expected("expected message id (0 to 4294967295) after BO_");
  const auto raw = static_cast<std::uint32_t>(*id);
  // Whatever else is wrong with this BO_, statements naming its id should not cascade.
  const bool ok = parse_message_rest(raw, id_pos);
  if (!ok) ignored_ids_.insert(raw);
  return ok;
}

bool Parser::parse_message_rest(std::uint32_t raw, Pos id_pos) {
  subject_id_ = raw;
  const Pos name_pos = token_pos();
  const std::string_view name = name_token();
  if (name.empty()) return expected("expected message name after message id");
  subject_ = name;
  check_name(name_pos, name);
  if (name == kIndependentSignals) {
    ignored_ids_.insert(raw);
    skip_to_eol();
    return true;
  }
  if (!expect_char(':', "expected ':' after message name")) return false;
  const auto length = read_uint(kMaxPayloadBytes);
  if (!length) return expected("expected message length in bytes (0 to 64) after ':'");
  const std::string_view transmitter = ident();
  if (transmitter.empty()) return expected("expected transmitter node name after message length");
  if (!expect_eol("expected end of line after transmitter node name")) return false;
  if (const char* why = extended_id_error(raw)) {
    char got[48];
    std::snprintf(got, sizeof got, ", got %u (0x%X)", raw, raw);
    return fail(id_pos, why + std::string(got));
  }

  const auto [it, inserted] = index_.emplace(raw, out_.db.messages.size());
  if (!inserted) {
    fail(id_pos, "duplicate message id " + std::to_string(raw) + " (first defined on line " +
                     std::to_string(out_.db.messages[it->second].line) + ")");
    // Frames of this id are described twice: the problem concerns the first one too.
    out_.errors.back().messages.push_back(out_.db.messages[it->second].name);
    return true;  // the line itself was read; its SG_ lines are skipped
  }
  DbcMessage& m = out_.db.messages.emplace_back();
  m.extended = (raw & kExtendedFlag) != 0;
  m.id = raw & ~kExtendedFlag;
  m.name = name;
  m.length = static_cast<std::uint8_t>(*length);
  if (transmitter != kNoNode) m.transmitter = transmitter;
  m.line = statement_start_.line;
  current_ = it->second;
  return true;
}

// "M", "m<k>" or "m<k>M".
bool Parser::parse_multiplex(std::string_view word, DbcSignal& s) {
  if (word == "M") {
    s.is_multiplexor = true;
    return true;
  }
  if (word.size() < 2 || word[0] != 'm') return false;
  word.remove_prefix(1);
  if (word.back() == 'M') {
    s.is_multiplexor = true;
    word.remove_suffix(1);
  }
  std::uint32_t value = 0;
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (word.empty() || ec != std::errc() || ptr != word.data() + word.size()) return false;
  s.is_multiplexed = true;
  s.multiplex_value = value;
  return true;
}

bool Parser::parse_signal() {
  multiline_ = false;
  if (current_ == kNoMessage) {
    return fail(statement_start_, "expected SG_ only in the lines after a BO_ message");
  }
  if (current_ == kSkippedMessage) {
    skip_to_eol();
    return true;
  }
  subject_ = out_.db.messages[current_].name;
  DbcSignal s;
  s.line = statement_start_.line;
  const Pos name_pos = token_pos();
  const std::string_view name = name_token();
  if (name.empty()) return expected("expected signal name after SG_");
  check_name(name_pos, name);
  s.name = name;
  skip_ws();
  if (peek() != ':') {
    const Pos mux_pos = here();
    const std::string_view mux = ident();
    if (mux == "m") {
      // vw_pq.dbc writes its multiplexor so; the m<k> signals and SG_MUL_VAL_ lines name it.
      s.is_multiplexor = true;
      notice(mux_pos,
             "expected 'M' for a multiplexor: a lowercase 'm' without a value is "
             "read as 'M'");
    } else if (mux.empty() || !parse_multiplex(mux, s)) {
      return fail(mux_pos,
                  "expected ':' or a multiplexer indicator (M, m<value>, m<value>M) after "
                  "signal name");
    }
  }
  if (!expect_char(':', "expected ':' after signal name")) return false;
  const Pos start_pos = token_pos();
  const auto start = read_uint(std::numeric_limits<std::uint16_t>::max());
  if (!start) return expected("expected start bit after ':'");
  if (!expect_char('|', "expected '|' after start bit")) return false;
  const Pos length_pos = token_pos();
  const auto length = read_uint(std::numeric_limits<std::uint64_t>::max());
  if (!length) return expected("expected signal length after '|'");
  if (!expect_char('@', "expected '@' after signal length")) return false;
  skip_ws();
  if (peek() != '0' && peek() != '1') {
    return expected("expected byte order '0' (Motorola) or '1' (Intel) after '@'");
  }
  s.layout.order = peek() == '0' ? ByteOrder::kMotorola : ByteOrder::kIntel;
  bump();
  mark_end();
  skip_ws();
  if (peek() != '+' && peek() != '-') {
    return expected("expected '+' (unsigned) or '-' (signed) after byte order");
  }
  s.layout.is_signed = peek() == '-';
  bump();
  mark_end();
  if (!expect_char('(', "expected '(' before factor")) return false;
  const Pos factor_pos = token_pos();
  const auto factor = read_real();
  if (!factor) return expected("expected factor after '('");
  if (!expect_char(',', "expected ',' after factor")) return false;
  const auto offset = read_real();
  if (!offset) return expected("expected offset after ','");
  if (!expect_char(')', "expected ')' after offset")) return false;
  if (!expect_char('[', "expected '[' before minimum")) return false;
  const auto minimum = read_real();
  if (!minimum) return expected("expected minimum after '['");
  if (!expect_char('|', "expected '|' after minimum")) return false;
  const auto maximum = read_real();
  if (!maximum) return expected("expected maximum after '|'");
  if (!expect_char(']', "expected ']' after maximum")) return false;
  if (!read_string(s.unit)) return expected("expected unit string in quotes after ']'");
  while (true) {
    skip_blanks();
    if (eof() || peek() == '\n') break;
    const std::string_view receiver = ident();
    if (receiver.empty()) return expected("expected receiver node name or end of line");
    if (receiver != kNoNode) s.receivers.emplace_back(receiver);
    skip_blanks();
    if (peek() == ',') {
      bump();
      mark_end();
    }
  }
  s.layout.factor = *factor;
  s.layout.offset = *offset;
  s.minimum = *minimum;
  s.maximum = *maximum;
  s.layout.start_bit = static_cast<std::uint16_t>(*start);

  // The line is read; what follows are checks of its meaning, reported without resync.
  DbcMessage& m = out_.db.messages[current_];
  const std::uint32_t raw = raw_id(m.id, m.extended);
  if (*length < 1 || *length > 64) {
    rejected_signals_.emplace(raw, s.name);
    return note(length_pos, "expected signal length 1 to 64 bits; '" + s.name + "' is dropped");
  }
  s.layout.length = static_cast<std::uint8_t>(*length);
  if (!std::isfinite(*factor) || *factor == 0.0) {
    rejected_signals_.emplace(raw, s.name);
    return note(factor_pos, "expected a finite, non-zero factor; '" + s.name + "' is dropped");
  }
  if (const char* why = layout_error(s.layout, m.length)) {
    rejected_signals_.emplace(raw, s.name);
    return note(start_pos, "expected the signal's bits inside the " + std::to_string(m.length) +
                               "-byte message: " + why + "; '" + s.name + "' is dropped");
  }
  if (const DbcSignal* first = m.find_signal(s.name)) {
    return note(name_pos, "duplicate signal name '" + s.name + "' in message '" + m.name +
                              "' (first defined on line " + std::to_string(first->line) + ")");
  }
  m.signals.push_back(std::move(s));
  return true;
}

// Reads "<id>" (BO_) or "<id> <signal>" (SG_) into the reference.
bool Parser::read_target(Reference& ref, bool with_signal) {
  ref.id_pos = token_pos();
  const auto id = read_uint(std::numeric_limits<std::uint32_t>::max());
  if (!id) return expected("expected message id after BO_/SG_");
  ref.raw_id = static_cast<std::uint32_t>(*id);
  subject_id_ = ref.raw_id;
  if (!with_signal) return true;
  ref.signal_pos = token_pos();
  ref.signal = name_token();
  if (ref.signal.empty()) return expected("expected signal name after message id");
  return true;
}

bool Parser::parse_comment() {
  Reference ref;
  ref.kind = Reference::Kind::kComment;
  ref.statement = "CM_";
  bool has_target = false;
  skip_ws();
  if (peek() != '"') {
    const Pos kind_pos = here();
    const std::string_view kind = ident();
    if (kind == "BO_" || kind == "SG_") {
      if (!read_target(ref, kind == "SG_")) return false;
      has_target = true;
    } else if (kind == "BU_" || kind == "EV_") {
      // Node and environment variable comments have no place in the structs.
      if (ident().empty()) return expected("expected node or variable name after BU_/EV_");
    } else {
      return fail(kind_pos, "expected comment string or BU_, BO_, SG_, EV_ after CM_");
    }
  }
  if (!read_string(ref.text)) return expected("expected comment string in quotes");
  if (!end_statement("CM_")) return false;
  if (has_target) refs_.push_back(std::move(ref));
  return true;
}

bool Parser::parse_attribute() {
  std::string name;
  if (!read_string(name)) return expected("expected attribute name in quotes after BA_");
  Reference ref;
  ref.statement = "BA_";
  bool has_target = false;
  bool on_message = false;
  skip_ws();
  if (is_ident_start(peek())) {
    const Pos kind_pos = here();
    const std::string_view kind = ident();
    if (kind == "BO_" || kind == "SG_") {
      if (!read_target(ref, kind == "SG_")) return false;
      has_target = true;
      on_message = kind == "BO_";
    } else if (kind == "BU_" || kind == "EV_") {
      if (ident().empty()) return expected("expected node or variable name after BU_/EV_");
    } else {
      return fail(kind_pos, "expected BU_, BO_, SG_, EV_ or a value after attribute name");
    }
  }
  const Pos value_pos = token_pos();
  std::optional<double> number;
  std::string text;
  skip_ws();
  if (peek() == '"') {
    if (!read_string(text)) return false;
  } else {
    number = read_real();
    if (!number) return expected("expected attribute value (number or string)");
  }
  if (!expect_char(';', "expected ';' after attribute value")) return false;
  if (!has_target) return true;
  if (on_message && name == kCycleTimeAttribute) {
    if (!number || *number < 0 || *number > std::numeric_limits<int>::max() ||
        *number != std::floor(*number)) {
      return note(value_pos, "expected a non-negative integer cycle time in ms");
    }
    ref.kind = Reference::Kind::kCycleTime;
    ref.cycle_time_ms = static_cast<int>(*number);
  }
  refs_.push_back(std::move(ref));
  return true;
}

bool Parser::parse_value_descriptions() {
  skip_ws();
  // VAL_ <environment variable> ...; describes no signal.
  if (is_ident_start(peek())) return skip_statement("VAL_");
  Reference ref;
  ref.kind = Reference::Kind::kValues;
  ref.statement = "VAL_";
  ref.id_pos = token_pos();
  const auto id = read_uint(std::numeric_limits<std::uint32_t>::max());
  if (!id) return expected("expected message id or environment variable name after VAL_");
  ref.raw_id = static_cast<std::uint32_t>(*id);
  subject_id_ = ref.raw_id;
  ref.signal_pos = token_pos();
  ref.signal = name_token();
  if (ref.signal.empty()) return expected("expected signal name after message id");
  std::string description;
  while (true) {
    skip_ws();
    if (peek() == ';' || eof() || (here().line != last_end_.line && at_keyword())) {
      if (!end_statement("VAL_")) return false;
      break;
    }
    const Pos value_pos = here();
    auto value = read_int();
    if (!value) value = read_integral_real(value_pos);
    if (!value) return expected("expected integer value or ';' in VAL_");
    if (!read_string(description)) return expected("expected description in quotes after value");
    ref.values.insert_or_assign(*value, std::move(description));
  }
  refs_.push_back(std::move(ref));
  return true;
}

// SG_MUL_VAL_ <id> <signal> <multiplexor> <first>-<last>[, <first>-<last>]... ;
bool Parser::parse_multiplex_ranges() {
  Reference ref;
  ref.kind = Reference::Kind::kMultiplexRanges;
  ref.statement = "SG_MUL_VAL_";
  if (!read_target(ref, true)) return false;
  ref.multiplexor_pos = token_pos();
  ref.multiplexor = name_token();
  if (ref.multiplexor.empty()) return expected("expected multiplexor signal name in SG_MUL_VAL_");
  constexpr auto kMax = std::numeric_limits<std::uint32_t>::max();
  while (true) {
    const auto first = read_uint(kMax);
    if (!first) return expected("expected a multiplexor value range <first>-<last>");
    if (!expect_char('-', "expected '-' between the values of a range")) return false;
    const Pos last_pos = token_pos();
    const auto last = read_uint(kMax);
    if (!last) return expected("expected the last value of the range after '-'");
    if (*last < *first)
      return fail(last_pos, "expected the last value of the range, not below its first");
    ref.ranges.emplace_back(static_cast<std::uint32_t>(*first), static_cast<std::uint32_t>(*last));
    skip_ws();
    if (peek() != ',') break;
    bump();
    mark_end();
  }
  if (!expect_char(';', "expected ';' after the ranges of SG_MUL_VAL_")) return false;
  refs_.push_back(std::move(ref));
  return true;
}

// SIG_VALTYPE_ <id> <signal> : <0 integer | 1 IEEE float | 2 IEEE double> ;
bool Parser::parse_value_type() {
  Reference ref;
  ref.kind = Reference::Kind::kValueType;
  ref.statement = "SIG_VALTYPE_";
  if (!read_target(ref, true)) return false;
  if (!expect_char(':', "expected ':' after signal name in SIG_VALTYPE_")) return false;
  ref.value_type_pos = token_pos();
  const auto type = read_uint(std::numeric_limits<std::uint32_t>::max());
  if (!type) return expected("expected value type 0, 1 (float) or 2 (double) after ':'");
  ref.value_type = *type;
  if (!expect_char(';', "expected ';' after the value type of SIG_VALTYPE_")) return false;
  refs_.push_back(std::move(ref));
  return true;
}

// Statements that carry nothing the structs hold: read up to ';', minding strings. A line that
// starts with a keyword before the ';' means the ';' was forgotten.
bool Parser::skip_statement(std::string_view keyword) {
  const std::string message =
      "expected ';' at the end of the " + std::string(keyword) + " statement";
  while (!eof()) {
    const char c = text_[cur_.pos];
    if (c == ';') {
      bump();
      mark_end();
      return true;
    }
    if (c == '"') {
      std::string ignored;
      if (!read_string(ignored)) return false;
      continue;
    }
    if (c == '\n' && next_line_is_keyword()) {
      mark_end();  // resync then starts at that keyword line
      return fail(here(), message);
    }
    bump();
  }
  return fail(here(), message);
}

}  // namespace tcestd::can::dbc

namespace tcestd::can {

DbcParseResult parse_dbc(std::string_view text) {
  DbcParseResult result;
  dbc::Parser parser(text, result);
  try {
    parser.run();
  } catch (const std::exception&) {
    // Only allocation can throw here; report it instead of letting it escape.
    const dbc::Pos p = parser.position();
    try {
      result.errors.push_back(
          DbcError{p.line, p.column, "out of memory while reading the DBC", {}});
    } catch (...) {
    }
  }
  return result;
}

}  // namespace tcestd::can
