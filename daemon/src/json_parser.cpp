// The JSON parser of the learned-state reader, written here rather than taken from
// nlohmann-json (Debian 12 has 3.11.2): that library reports a position only for a syntax
// error, and its values carry none (JSON_DIAGNOSTIC_POSITIONS came with 3.12), while an
// unknown key, a wrong type or a value out of range must be reported at its own
// `file:line:col`. The grammar is RFC 8259's, about 200 lines; numbers are kept as their text
// and converted with std::from_chars, so an integer is exact to 64 bits and a double reads
// back to the bits std::to_chars wrote.
#include <cstdio>
#include <cstring>
#include <string>

#include "json_tree.hpp"

namespace tcestd::daemon::json {
namespace {

class Parser {
 public:
  explicit Parser(const std::string& t) : t_(t) {}

  bool document(JValue& v, JsonError& e) {
    skip_ws();
    if (!value(v, 0, e)) return false;
    skip_ws();
    if (at_ < t_.size()) return fail(e, "the end of the document after its one value");
    return true;
  }

 private:
  static constexpr int kMaxDepth = 16;  // the layout nests 4 deep

  bool fail(JsonError& e, const std::string& expected) const {
    e = JsonError{line_, col_, "expected " + expected + ", got " + describe_here()};
    return false;
  }
  std::string describe_here() const {
    if (at_ >= t_.size()) return "the end of the file";
    const unsigned char ch = static_cast<unsigned char>(t_[at_]);
    if (ch >= 0x21 && ch < 0x7F) return std::string("'") + static_cast<char>(ch) + "'";
    char b[16];
    std::snprintf(b, sizeof b, "byte 0x%02X", ch);
    return b;
  }
  void advance() {
    if (t_[at_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++at_;
  }
  void skip_ws() {
    while (at_ < t_.size() &&
           (t_[at_] == ' ' || t_[at_] == '\t' || t_[at_] == '\n' || t_[at_] == '\r'))
      advance();
  }
  bool literal(const char* word) {
    const std::size_t n = std::strlen(word);
    if (t_.compare(at_, n, word) != 0) return false;
    for (std::size_t k = 0; k < n; ++k) advance();
    return true;
  }

  bool value(JValue& v, int depth, JsonError& e) {
    v.line = line_;
    v.col = col_;
    if (depth >= kMaxDepth) return fail(e, "at most 16 levels of nesting");
    if (at_ >= t_.size()) return fail(e, "a value");
    const char ch = t_[at_];
    if (ch == '{') return object(v, depth, e);
    if (ch == '[') return array(v, depth, e);
    if (ch == '"') {
      v.kind = JValue::kString;
      return string(v.text, e);
    }
    if (ch == '-' || (ch >= '0' && ch <= '9')) return number(v, e);
    if (literal("true")) {
      v.kind = JValue::kBool;
      v.boolean = true;
      return true;
    }
    if (literal("false")) {
      v.kind = JValue::kBool;
      return true;
    }
    if (literal("null")) return true;
    return fail(e, "a value (an object, array, string, number, true, false or null)");
  }

  bool object(JValue& v, int depth, JsonError& e) {
    v.kind = JValue::kObject;
    advance();  // {
    skip_ws();
    if (at_ < t_.size() && t_[at_] == '}') {
      advance();
      return true;
    }
    for (;;) {
      skip_ws();
      JMember m;
      m.line = line_;
      m.col = col_;
      if (at_ >= t_.size() || t_[at_] != '"') return fail(e, "a key (a string)");
      if (!string(m.key, e)) return false;
      for (const JMember& other : v.members)
        if (other.key == m.key) {
          e = JsonError{m.line, m.col,
                        "key \"" + m.key + "\" given twice (first at " +
                            std::to_string(other.line) + ":" + std::to_string(other.col) + ")"};
          return false;
        }
      skip_ws();
      if (at_ >= t_.size() || t_[at_] != ':') return fail(e, "':' after the key");
      advance();
      skip_ws();
      if (!value(m.value, depth + 1, e)) return false;
      v.members.push_back(std::move(m));
      skip_ws();
      if (at_ < t_.size() && t_[at_] == ',') {
        advance();
        continue;
      }
      if (at_ < t_.size() && t_[at_] == '}') {
        advance();
        return true;
      }
      return fail(e, "',' or '}'");
    }
  }

  bool array(JValue& v, int depth, JsonError& e) {
    v.kind = JValue::kArray;
    advance();  // [
    skip_ws();
    if (at_ < t_.size() && t_[at_] == ']') {
      advance();
      return true;
    }
    for (;;) {
      skip_ws();
      JValue item;
      if (!value(item, depth + 1, e)) return false;
      v.items.push_back(std::move(item));
      skip_ws();
      if (at_ < t_.size() && t_[at_] == ',') {
        advance();
        continue;
      }
      if (at_ < t_.size() && t_[at_] == ']') {
        advance();
        return true;
      }
      return fail(e, "',' or ']'");
    }
  }

  bool hex4(unsigned& u, JsonError& e) {
    u = 0;
    for (int k = 0; k < 4; ++k) {
      if (at_ >= t_.size() || !std::isxdigit(static_cast<unsigned char>(t_[at_])))
        return fail(e, "four hex digits after \\u");
      const char c = t_[at_];
      u = u * 16 + static_cast<unsigned>(c <= '9' ? c - '0' : (c | 0x20) - 'a' + 10);
      advance();
    }
    return true;
  }

  static void put_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  bool string(std::string& out, JsonError& e) {
    advance();  // "
    for (;;) {
      if (at_ >= t_.size()) return fail(e, "the closing '\"' of the string");
      const unsigned char ch = static_cast<unsigned char>(t_[at_]);
      if (ch == '"') {
        advance();
        return true;
      }
      if (ch < 0x20)
        return fail(e, "a character of a string (a control character is written \\uXXXX)");
      if (ch != '\\') {
        out += static_cast<char>(ch);
        advance();
        continue;
      }
      advance();
      if (at_ >= t_.size()) return fail(e, "an escape after '\\'");
      const char esc = t_[at_];
      const char* from = "\"\\/bfnrt";
      const char* to = "\"\\/\b\f\n\r\t";
      if (const char* p = std::strchr(from, esc); p != nullptr && esc != '\0') {
        out += to[p - from];
        advance();
        continue;
      }
      if (esc != 'u') return fail(e, "an escape: one of \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX");
      advance();
      unsigned cp = 0;
      if (!hex4(cp, e)) return false;
      if (cp >= 0xD800 && cp < 0xDC00) {  // a surrogate pair
        unsigned lo = 0;
        if (!literal("\\u")) return fail(e, "the low surrogate (\\uDC00-\\uDFFF) of the pair");
        if (!hex4(lo, e)) return false;
        if (lo < 0xDC00 || lo > 0xDFFF) return fail(e, "a low surrogate (\\uDC00-\\uDFFF)");
        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
      } else if (cp >= 0xDC00 && cp < 0xE000) {
        return fail(e, "a high surrogate before a low one");
      }
      put_utf8(out, cp);
    }
  }

  bool number(JValue& v, JsonError& e) {
    v.kind = JValue::kNumber;
    const std::size_t start = at_;
    auto digit = [this] { return at_ < t_.size() && t_[at_] >= '0' && t_[at_] <= '9'; };
    if (t_[at_] == '-') advance();
    if (!digit()) return fail(e, "a digit");
    if (t_[at_] == '0') {
      advance();
      if (digit()) return fail(e, "no leading zero (JSON numbers are decimal)");
    } else {
      while (digit()) advance();
    }
    if (at_ < t_.size() && t_[at_] == '.') {
      advance();
      if (!digit()) return fail(e, "a digit after the decimal point");
      while (digit()) advance();
    }
    if (at_ < t_.size() && (t_[at_] == 'e' || t_[at_] == 'E')) {
      advance();
      if (at_ < t_.size() && (t_[at_] == '+' || t_[at_] == '-')) advance();
      if (!digit()) return fail(e, "a digit in the exponent");
      while (digit()) advance();
    }
    v.text = t_.substr(start, at_ - start);
    return true;
  }

  const std::string& t_;
  std::size_t at_ = 0;
  int line_ = 1, col_ = 1;
};

}  // namespace

const char* kind_name(JValue::Kind k) {
  switch (k) {
    case JValue::kNull:
      return "null";
    case JValue::kBool:
      return "a boolean";
    case JValue::kNumber:
      return "a number";
    case JValue::kString:
      return "a string";
    case JValue::kArray:
      return "an array";
    case JValue::kObject:
      return "an object";
  }
  return "?";
}

bool parse_document(const std::string& text, JValue& v, JsonError& e) {
  return Parser(text).document(v, e);
}

}  // namespace tcestd::daemon::json
