// DBC reader and writer. A hand-written single-pass scanner over the text: statements are read
// token by token, errors are collected with their position and the reader resynchronises at the
// next line that starts with a keyword, so one pass reports every problem in a file.
//
// References from CM_, BA_ and VAL_ to messages and signals are collected during the pass and
// resolved at the end, so their order in the file does not matter and an unknown id is reported
// at the statement that names it.
#include "tcestd/can/dbc.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <new>
#include <optional>
#include <set>
#include <system_error>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "tcestd/can/frame.hpp"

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

// Bit 31 of a BO_ id marks an extended (29-bit) identifier.
constexpr std::uint32_t kExtendedFlag = 0x80000000u;
// DBC's spelling of "no node": kept out of the structs so an empty list means "none".
constexpr std::string_view kNoNode = "Vector__XXX";
// CANdb++ parks signals that belong to no frame in this pseudo-message (id 0xC0000000, DLC 0).
// It is not a frame the daemon can receive, so it is skipped together with the statements that
// refer to it.
constexpr std::string_view kIndependentSignals = "VECTOR__INDEPENDENT_SIG_MSG";
constexpr std::string_view kCycleTimeAttribute = "GenMsgCycleTime";
constexpr std::uint64_t kMaxPayloadBytes = 64;

// Every statement keyword of the format: the reader resynchronises at lines starting with one.
// clang-format off
constexpr std::string_view kKeywords[] = {
    "VERSION", "NS_", "NS_DESC_", "BS_", "BU_", "BO_", "SG_", "CM_", "BA_DEF_", "BA_", "VAL_",
    "CAT_DEF_", "CAT_", "FILTER", "BA_DEF_DEF_", "EV_DATA_", "ENVVAR_DATA_", "SGTYPE_",
    "SGTYPE_VAL_", "BA_DEF_SGTYPE_", "BA_SGTYPE_", "SIG_TYPE_REF_", "VAL_TABLE_", "SIG_GROUP_",
    "SIG_VALTYPE_", "SIGTYPE_VALTYPE_", "BO_TX_BU_", "BA_DEF_REL_", "BA_REL_", "BA_DEF_DEF_REL_",
    "BU_SG_REL_", "BU_EV_REL_", "BU_BO_REL_", "SG_MUL_VAL_", "EV_", "ENVVAR_"};
// clang-format on

// What format_dbc lists under NS_, as CANdb++ writes it.
// clang-format off
constexpr std::string_view kNewSymbols[] = {
    "NS_DESC_", "CM_", "BA_DEF_", "BA_", "VAL_", "CAT_DEF_", "CAT_", "FILTER", "BA_DEF_DEF_",
    "EV_DATA_", "ENVVAR_DATA_", "SGTYPE_", "SGTYPE_VAL_", "BA_DEF_SGTYPE_", "BA_SGTYPE_",
    "SIG_TYPE_REF_", "VAL_TABLE_", "SIG_GROUP_", "SIG_VALTYPE_", "SIGTYPE_VALTYPE_", "BO_TX_BU_",
    "BA_DEF_REL_", "BA_REL_", "BA_DEF_DEF_REL_", "BU_SG_REL_", "BU_EV_REL_", "BU_BO_REL_",
    "SG_MUL_VAL_"};
// clang-format on

bool is_keyword(std::string_view word) {
  return std::find(std::begin(kKeywords), std::end(kKeywords), word) != std::end(kKeywords);
}

bool is_ident_start(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}
bool is_ident_char(char c) {
  return is_ident_start(c) || (c >= '0' && c <= '9');
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
// '\r' counts as a blank so that CRLF files read like LF files.
bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

std::uint32_t raw_id(std::uint32_t id, bool extended) {
  return extended ? id | kExtendedFlag : id;
}

// A BO_ id with bit 31 set carries a 29-bit identifier: bits 29 and 30 belong to no frame, as
// a hand layout's 'id' above 0x1FFFFFFF does not. (An id above 0x7FF without bit 31 is kept as
// written: real files use it, see dbc.hpp.)
const char* extended_id_error(std::uint32_t raw) {
  if ((raw & kExtendedFlag) != 0 && (raw & ~kExtendedFlag) > kEffMask)
    return "expected an extended message id (bit 31 set) of 2147483648 to 2684354559, a "
           "29-bit identifier of at most 0x1FFFFFFF";
  return nullptr;
}

struct Pos {
  int line = 1;
  int column = 1;
};

// Where the scanner stands; copied to remember the end of the last token.
struct Cursor {
  std::size_t pos = 0;
  int line = 1;
  std::size_t line_start = 0;
};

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

class Parser {
 public:
  explicit Parser(std::string_view text, DbcParseResult& out) : text_(text), out_(out) {}

  void run() {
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

  // Used when an exception (only std::bad_alloc is possible) stops the pass.
  Pos position() const { return here(); }

 private:
  static constexpr std::size_t kNoMessage = std::numeric_limits<std::size_t>::max();
  static constexpr std::size_t kSkippedMessage = kNoMessage - 1;

  // ---- cursor ----------------------------------------------------------------------------------
  bool eof() const { return cur_.pos >= text_.size(); }
  char peek() const { return eof() ? '\0' : text_[cur_.pos]; }
  Pos here() const { return {cur_.line, static_cast<int>(cur_.pos - cur_.line_start) + 1}; }
  void bump() {
    if (text_[cur_.pos] == '\n') {
      ++cur_.line;
      cur_.line_start = cur_.pos + 1;
    }
    ++cur_.pos;
  }
  void skip_blanks() {
    while (!eof() && is_blank(text_[cur_.pos])) ++cur_.pos;
  }
  // Line statements (BO_, SG_, BU_, VERSION) end at the end of the line; the others end at ';'
  // and may span lines, like a multi-line CM_.
  void skip_ws() {
    if (!multiline_) {
      skip_blanks();
      return;
    }
    while (!eof() && (is_blank(text_[cur_.pos]) || text_[cur_.pos] == '\n')) bump();
  }
  void skip_to_eol() {
    while (!eof() && text_[cur_.pos] != '\n') ++cur_.pos;
  }
  void mark_end() { last_end_ = cur_; }

  // ---- errors ----------------------------------------------------------------------------------
  bool fail(Pos p, std::string message) {
    notice(p, std::move(message));
    error_recorded_ = true;
    return false;
  }
  // A problem that leaves the statement readable: recorded with the message it concerns (by
  // name, or by id until all BO_ lines are known), without stopping the statement.
  void notice(Pos p, std::string message) {
    DbcError& e = out_.errors.emplace_back(DbcError{p.line, p.column, std::move(message), {}});
    if (!subject_.empty()) {
      e.messages.emplace_back(subject_);
    } else if (subject_id_) {
      pending_subjects_.emplace_back(out_.errors.size() - 1, *subject_id_);
    }
  }
  // A name outside the grammar's C identifiers that real files use: read as written.
  void check_name(Pos p, std::string_view name) {
    if (!name.empty() && is_digit(name.front()))
      notice(p, "expected a name that begins with a letter or '_': '" + std::string(name) +
                    "' begins with a digit (read as written)");
  }
  // The statement ends without its ';' when the next token is a statement keyword on a later
  // line, or the end of the text: real files write CM_ and VAL_ so (docs/dbc.md).
  bool end_statement(const char* statement) {
    skip_ws();
    if (peek() == ';') {
      bump();
      mark_end();
      return true;
    }
    if (eof() || (here().line != last_end_.line && at_keyword())) {
      notice({last_end_.line, static_cast<int>(last_end_.pos - last_end_.line_start) + 1},
             std::string("expected ';' at the end of the ") + statement +
                 " statement (read up to the end of its line)");
      return true;
    }
    return expected(std::string("expected ';' after the ") + statement + " statement");
  }
  // Whether the line after the '\n' at the cursor starts (after blanks) with a keyword.
  bool next_line_is_keyword() const {
    std::size_t p = cur_.pos + 1;
    while (p < text_.size() && is_blank(text_[p])) ++p;
    std::size_t e = p;
    while (e < text_.size() && is_ident_char(text_[e])) ++e;
    return e > p && is_keyword(text_.substr(p, e - p));
  }
  bool at_keyword() const {
    std::size_t e = cur_.pos;
    while (e < text_.size() && is_ident_char(text_[e])) ++e;
    return e > cur_.pos && is_keyword(text_.substr(cur_.pos, e - cur_.pos));
  }
  // The position of the next token; when it lies on a later line than the last token (a
  // forgotten ';'), the error belongs right after the last token instead.
  Pos token_pos() {
    skip_ws();
    const Pos p = here();
    if (p.line != last_end_.line) {
      return {last_end_.line, static_cast<int>(last_end_.pos - last_end_.line_start) + 1};
    }
    return p;
  }
  // For problems found after a statement was read completely: no resync is needed.
  bool note(Pos p, std::string message) {
    fail(p, std::move(message));
    return true;
  }
  // Records "expected ..." at the next token, unless this statement already reported a more
  // specific problem (an unterminated string).
  bool expected(std::string message) {
    if (error_recorded_) return false;
    return fail(token_pos(), std::move(message));
  }
  bool expect_char(char c, const char* message) {
    skip_ws();
    if (peek() != c) return expected(message);
    bump();
    mark_end();
    return true;
  }
  bool expect_eol(const char* message) {
    skip_blanks();
    if (!eof() && peek() != '\n') return fail(here(), message);
    return true;
  }

  // Skip to the first line after the last good token that starts with a keyword.
  void resync() {
    cur_ = last_end_;
    skip_to_eol();
    while (!eof()) {
      bump();  // the '\n'
      std::size_t p = cur_.pos;
      while (p < text_.size() && is_blank(text_[p])) ++p;
      std::size_t e = p;
      while (e < text_.size() && is_ident_char(text_[e])) ++e;
      if (e > p && is_keyword(text_.substr(p, e - p))) return;
      skip_to_eol();
    }
  }

  // ---- tokens ----------------------------------------------------------------------------------
  std::string_view scan_ident() {
    const std::size_t start = cur_.pos;
    if (eof() || !is_ident_start(text_[start])) return {};
    while (!eof() && is_ident_char(text_[cur_.pos])) ++cur_.pos;
    return text_.substr(start, cur_.pos - start);
  }
  std::string_view ident() {
    skip_ws();
    const std::string_view word = scan_ident();
    if (!word.empty()) mark_end();
    return word;
  }
  // A message or signal name: an identifier, or letters, digits and '_' that begin with a
  // digit (check_name reports those where they are defined).
  std::string_view name_token() {
    skip_ws();
    const std::size_t start = cur_.pos;
    if (eof() || !is_ident_char(text_[start])) return {};
    while (!eof() && is_ident_char(text_[cur_.pos])) ++cur_.pos;
    mark_end();
    return text_.substr(start, cur_.pos - start);
  }

  // Unsigned decimal integer up to `max`; the cursor stays put when there is none.
  std::optional<std::uint64_t> read_uint(std::uint64_t max) {
    skip_ws();
    const std::size_t start = cur_.pos;
    while (!eof() && is_digit(text_[cur_.pos])) ++cur_.pos;
    std::uint64_t value = 0;
    const char* first = text_.data() + start;
    const char* last = text_.data() + cur_.pos;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (start == cur_.pos || ec != std::errc() || ptr != last || value > max ||
        (!eof() && is_ident_char(peek()))) {
      cur_.pos = start;
      return std::nullopt;
    }
    mark_end();
    return value;
  }

  // The characters of a decimal number: [+-]digits[.digits][(e|E)[+-]digits].
  std::string_view scan_number() {
    const std::size_t start = cur_.pos;
    std::size_t p = start;
    const std::size_t n = text_.size();
    if (p < n && (text_[p] == '+' || text_[p] == '-')) ++p;
    std::size_t digits = 0;
    while (p < n && is_digit(text_[p])) ++p, ++digits;
    if (p < n && text_[p] == '.') {
      ++p;
      while (p < n && is_digit(text_[p])) ++p, ++digits;
    }
    if (digits == 0) return {};
    if (p < n && (text_[p] == 'e' || text_[p] == 'E')) {
      std::size_t q = p + 1;
      if (q < n && (text_[q] == '+' || text_[q] == '-')) ++q;
      if (q < n && is_digit(text_[q])) {
        while (q < n && is_digit(text_[q])) ++q;
        p = q;
      }
    }
    // "12abc" is not a number followed by a name.
    if (p < n && (is_ident_char(text_[p]) || text_[p] == '.')) return {};
    return text_.substr(start, p - start);
  }

  // Locale-independent real number (from_chars, not strtod).
  std::optional<double> read_real() {
    skip_ws();
    std::string_view token = scan_number();
    if (token.empty()) return std::nullopt;
    const std::size_t length = token.size();
    if (token.front() == '+') token.remove_prefix(1);  // from_chars takes no '+'
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size()) return std::nullopt;
    cur_.pos += length;
    mark_end();
    return value;
  }

  // Signed integer; values above INT64_MAX (raw values of 64-bit signals) keep their bits.
  std::optional<std::int64_t> read_int() {
    skip_ws();
    std::string_view token = scan_number();
    if (token.empty()) return std::nullopt;
    const std::size_t length = token.size();
    if (token.front() == '+') token.remove_prefix(1);
    const char* first = token.data();
    const char* last = token.data() + token.size();
    std::int64_t value = 0;
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec == std::errc::result_out_of_range && token.front() != '-') {
      std::uint64_t u = 0;
      const auto r = std::from_chars(first, last, u);
      ptr = r.ptr;
      ec = r.ec;
      value = static_cast<std::int64_t>(u);
    }
    if (ec != std::errc() || ptr != last) return std::nullopt;
    cur_.pos += length;
    mark_end();
    return value;
  }

  // A VAL_ value written as a real number with no fraction ("1.0"), as some files do.
  std::optional<std::int64_t> read_integral_real(Pos p) {
    const Cursor before = cur_;
    const auto real = read_real();
    if (!real || *real != std::floor(*real) || std::fabs(*real) > 9007199254740992.0) {
      cur_ = before;
      return std::nullopt;
    }
    notice(p, "expected an integer value in VAL_: a whole real number is read as that integer");
    return static_cast<std::int64_t>(*real);
  }

  // "..." with \" and \\ as escapes; may span lines. CRLF inside becomes LF.
  // Returns false without an error when there is no string here; records an error when the
  // string is not closed.
  bool read_string(std::string& out) {
    skip_ws();
    if (peek() != '"') return false;
    const Pos start = here();
    bump();
    out.clear();
    while (!eof()) {
      const char c = text_[cur_.pos];
      if (c == '"') {
        bump();
        mark_end();
        return true;
      }
      if (c == '\\' && cur_.pos + 1 < text_.size() &&
          (text_[cur_.pos + 1] == '"' || text_[cur_.pos + 1] == '\\')) {
        out.push_back(text_[cur_.pos + 1]);
        cur_.pos += 2;
        continue;
      }
      if (c == '\r' && cur_.pos + 1 < text_.size() && text_[cur_.pos + 1] == '\n') {
        ++cur_.pos;
        continue;
      }
      out.push_back(c);
      bump();
    }
    fail(start, "expected '\"' to close the string opened here");
    return false;
  }

  // ---- statements ------------------------------------------------------------------------------
  bool statement(std::string_view keyword) {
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

  bool parse_version() {
    multiline_ = false;
    std::string version;
    if (!read_string(version)) return expected("expected version string in quotes after VERSION");
    out_.db.version = std::move(version);
    return expect_eol("expected end of line after version string");
  }

  // NS_ : is followed by indented keyword lines (the symbols the file may use); nothing in them
  // matters to a reader, so skip every line that starts with a blank.
  bool skip_new_symbols() {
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
  bool parse_nodes() {
    multiline_ = false;
    if (!expect_char(':', "expected ':' after BU_")) return false;
    while (true) {
      skip_blanks();
      if (!eof() && peek() == '\n' && cur_.pos + 1 < text_.size() &&
          is_blank(text_[cur_.pos + 1]) && !next_line_is_keyword()) {
        bump();
        continue;
      }
      if (eof() || peek() == '\n') return true;
      const std::string_view node = ident();
      if (node.empty()) return expected("expected node name or end of line in BU_");
      if (node != kNoNode) out_.db.nodes.emplace_back(node);
    }
  }

  bool parse_message() {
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

  bool parse_message_rest(std::uint32_t raw, Pos id_pos) {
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
  static bool parse_multiplex(std::string_view word, DbcSignal& s) {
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

  bool parse_signal() {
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
  bool read_target(Reference& ref, bool with_signal) {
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

  bool parse_comment() {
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

  bool parse_attribute() {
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

  bool parse_value_descriptions() {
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
  bool parse_multiplex_ranges() {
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
      ref.ranges.emplace_back(static_cast<std::uint32_t>(*first),
                              static_cast<std::uint32_t>(*last));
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
  bool parse_value_type() {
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
  bool skip_statement(std::string_view keyword) {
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
      if (c == '\n') {
        std::size_t p = cur_.pos + 1;
        while (p < text_.size() && is_blank(text_[p])) ++p;
        std::size_t e = p;
        while (e < text_.size() && is_ident_char(text_[e])) ++e;
        if (e > p && is_keyword(text_.substr(p, e - p))) {
          mark_end();  // resync then starts at that keyword line
          return fail(here(), message);
        }
      }
      bump();
    }
    return fail(here(), message);
  }

  // ---- references ------------------------------------------------------------------------------
  void resolve_references() {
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
                                   ref.statement + ": it has no signal '" +
                                   std::string(ref.signal) + "'");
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

  void apply_multiplex_ranges(const Reference& ref, const DbcMessage& m, DbcSignal& s) {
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

  void apply_value_type(const Reference& ref, DbcSignal& s) {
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
                                     "-bit signal for value type " +
                                     std::to_string(ref.value_type) + ": '" + s.name + "' has " +
                                     std::to_string(s.layout.length) + " bits and is dropped");
      dropped_signals_.emplace_back(index_.at(ref.raw_id), s.name);
      return;
    }
    s.layout.value_type = type;
  }

  // Errors recorded while only a message's id was known get its name once all BO_ are read.
  void resolve_subjects() {
    for (const auto& [index, raw] : pending_subjects_) {
      const auto it = index_.find(raw);
      if (it != index_.end())
        out_.errors[index].messages.push_back(out_.db.messages[it->second].name);
    }
  }

  std::string_view text_;
  DbcParseResult& out_;
  Cursor cur_;
  Cursor last_end_;  // just after the last token read: where "expected ';'" belongs
  Pos statement_start_;
  bool multiline_ = true;
  bool error_recorded_ = false;
  std::size_t current_ = kNoMessage;                      // message the next SG_ line belongs to
  std::unordered_map<std::uint32_t, std::size_t> index_;  // raw BO_ id -> messages index
  std::unordered_set<std::uint32_t> ignored_ids_;         // skipped or broken BO_ ids
  std::set<std::pair<std::uint32_t, std::string>> rejected_signals_;
  std::vector<Reference> refs_;
  std::string subject_;                      // name of the message the statement concerns
  std::optional<std::uint32_t> subject_id_;  // its raw id, while the name is not known
  std::vector<std::pair<std::size_t, std::uint32_t>> pending_subjects_;  // error, raw id
  std::vector<std::pair<std::size_t, std::string>> dropped_signals_;     // message, signal
};

// ---- writer ------------------------------------------------------------------------------------

// Shortest text that reads back to the same double, independent of the locale.
void append_number(std::string& out, double value) {
  char buffer[32];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec == std::errc()) out.append(buffer, ptr);
}

template <typename Int>
void append_int(std::string& out, Int value) {
  char buffer[24];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec == std::errc()) out.append(buffer, ptr);
}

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

DbcParseResult parse_dbc(std::string_view text) {
  DbcParseResult result;
  Parser parser(text, result);
  try {
    parser.run();
  } catch (const std::exception&) {
    // Only allocation can throw here; report it instead of letting it escape.
    const Pos p = parser.position();
    try {
      result.errors.push_back(
          DbcError{p.line, p.column, "out of memory while reading the DBC", {}});
    } catch (...) {
    }
  }
  return result;
}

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
      append_number(out, s.layout.factor);
      out += ',';
      append_number(out, s.layout.offset);
      out += ") [";
      append_number(out, s.minimum);
      out += '|';
      append_number(out, s.maximum);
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
