// The DBC reader's scanner: where the reader stands in the text, the tokens it reads there
// (names, numbers, strings) and the errors it records at their positions. The statements
// (dbc_parser.cpp) are read on top of it.
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "dbc_syntax.hpp"
#include "tcestd/can/dbc.hpp"

namespace tcestd::can::dbc {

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

class Scanner {
 public:
  Scanner(std::string_view text, DbcParseResult& out) : text_(text), out_(out) {}

  // Used when an exception (only std::bad_alloc is possible) stops the pass.
  Pos position() const { return here(); }

 protected:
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
      const bool keyword_line = next_line_is_keyword();
      bump();  // the '\n'
      if (keyword_line) return;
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

  std::string_view text_;
  DbcParseResult& out_;
  Cursor cur_;
  Cursor last_end_;  // just after the last token read: where "expected ';'" belongs
  bool multiline_ = true;
  bool error_recorded_ = false;
  std::string subject_;                      // name of the message the statement concerns
  std::optional<std::uint32_t> subject_id_;  // its raw id, while the name is not known
  std::vector<std::pair<std::size_t, std::uint32_t>> pending_subjects_;  // error, raw id
};

}  // namespace tcestd::can::dbc
