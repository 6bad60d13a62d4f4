// JSON of the learned-state file. The reader is written here rather than taken from
// nlohmann-json (Debian 12 has 3.11.2): that library reports a position only for a syntax
// error, and its values carry none (JSON_DIAGNOSTIC_POSITIONS came with 3.12), while an
// unknown key, a wrong type or a value out of range must be reported at its own
// `file:line:col`. The grammar is RFC 8259's, about 200 lines; numbers are kept as their text
// and converted with std::from_chars, so an integer is exact to 64 bits and a double reads
// back to the bits std::to_chars wrote.
#include "tcestd/daemon/state_json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "tcestd/estimators/friction/adaptive_table.hpp"

namespace tcestd::daemon {

std::string hex_string(const std::uint8_t* b, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t k = 0; k < n; ++k) {
    s += digits[b[k] >> 4];
    s += digits[b[k] & 15];
  }
  return s;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += static_cast<char>(ch);
    } else if (ch < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", ch);
      out += b;
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

namespace {

// ---------------------------------------------------------------------------------------
// The document tree, every value with the place it starts at.

struct JValue;
struct JMember;

struct JValue {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = kNull;
  int line = 0, col = 0;
  bool boolean = false;
  std::string text;  ///< a number's token, a string's decoded bytes
  std::vector<JValue> items;
  std::vector<JMember> members;
};

struct JMember {
  std::string key;
  int line = 0, col = 0;
  JValue value;
};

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

// A failure: the first one stops the read.
struct JsonError {
  int line = 0, col = 0;
  std::string what;
};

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

// ---------------------------------------------------------------------------------------
// Reading the layout out of the tree: each getter names the value's path on failure.

class Layout {
 public:
  explicit Layout(JsonError& e) : e_(e) {}

  bool fail(const JValue& v, const std::string& path, const std::string& what) {
    e_ = JsonError{v.line, v.col, path + ": " + what};
    return false;
  }

  /// The object's members are exactly `keys` (in any order): an unknown one is reported at
  /// its key, a missing one at the object.
  bool keys(const JValue& v, const std::string& path, std::initializer_list<const char*> keys) {
    if (v.kind != JValue::kObject)
      return fail(v, path, std::string("expected an object, got ") + kind_name(v.kind));
    std::string all;
    for (const char* k : keys) all += std::string(all.empty() ? "" : ", ") + k;
    for (const JMember& m : v.members) {
      bool known = false;
      for (const char* k : keys) known = known || m.key == k;
      if (!known) {
        e_ = JsonError{m.line, m.col,
                       path + ": unknown key \"" + m.key + "\", expected one of " + all};
        return false;
      }
    }
    for (const char* k : keys)
      if (find(v, k) == nullptr) return fail(v, path, std::string("missing key \"") + k + "\"");
    return true;
  }

  static const JValue* find(const JValue& v, const char* key) {
    for (const JMember& m : v.members)
      if (m.key == key) return &m.value;
    return nullptr;
  }
  const JValue& at(const JValue& obj, const char* key) { return *find(obj, key); }

  bool f64(const JValue& v, const std::string& path, double& out, double lo = -HUGE_VAL,
           double hi = HUGE_VAL, const char* range = nullptr) {
    if (v.kind != JValue::kNumber)
      return fail(v, path, std::string("expected a number, got ") + kind_name(v.kind));
    const char* b = v.text.data();
    const char* end = b + v.text.size();
    const auto r = std::from_chars(b, end, out);
    if (r.ec == std::errc::result_out_of_range || !std::isfinite(out))
      return fail(v, path, "expected a finite number, " + v.text + " is out of a double's range");
    if (r.ec != std::errc() || r.ptr != end)
      return fail(v, path, "expected a number, got " + v.text);
    if (out < lo || out > hi)
      return fail(v, path, std::string("expected ") + range + ", got " + v.text);
    return true;
  }

  bool u64(const JValue& v, const std::string& path, std::uint64_t& out,
           std::uint64_t hi = std::numeric_limits<std::uint64_t>::max()) {
    if (v.kind != JValue::kNumber)
      return fail(v, path, std::string("expected an integer, got ") + kind_name(v.kind));
    const char* b = v.text.data();
    const char* end = b + v.text.size();
    const auto r = std::from_chars(b, end, out);
    if (r.ec != std::errc() || r.ptr != end || v.text[0] == '-' || out > hi)
      return fail(v, path,
                  "expected an integer from 0 to " + std::to_string(hi) + ", got " + v.text);
    return true;
  }
  bool u32(const JValue& v, const std::string& path, std::uint32_t& out) {
    std::uint64_t w = 0;
    if (!u64(v, path, w, std::numeric_limits<std::uint32_t>::max())) return false;
    out = static_cast<std::uint32_t>(w);
    return true;
  }
  bool i64(const JValue& v, const std::string& path, std::int64_t& out) {
    if (v.kind != JValue::kNumber)
      return fail(v, path, std::string("expected an integer, got ") + kind_name(v.kind));
    const char* b = v.text.data();
    const char* end = b + v.text.size();
    const auto r = std::from_chars(b, end, out);
    if (r.ec != std::errc() || r.ptr != end)
      return fail(v, path, "expected an integer of 64 bits (signed), got " + v.text);
    return true;
  }
  bool boolean(const JValue& v, const std::string& path, bool& out) {
    if (v.kind != JValue::kBool)
      return fail(v, path, std::string("expected true or false, got ") + kind_name(v.kind));
    out = v.boolean;
    return true;
  }
  bool str(const JValue& v, const std::string& path, std::string& out) {
    if (v.kind != JValue::kString)
      return fail(v, path, std::string("expected a string, got ") + kind_name(v.kind));
    out = v.text;
    return true;
  }
  /// `digits` lower-case hex digits into bytes, most significant first.
  bool hex(const JValue& v, const std::string& path, std::uint8_t* out, std::size_t bytes) {
    std::string s;
    if (!str(v, path, s)) return false;
    bool ok = s.size() == 2 * bytes;
    for (std::size_t k = 0; ok && k < s.size(); ++k)
      ok = (s[k] >= '0' && s[k] <= '9') || (s[k] >= 'a' && s[k] <= 'f');
    if (!ok)
      return fail(
          v, path,
          "expected " + std::to_string(2 * bytes) + " lower-case hex digits, got \"" + s + "\"");
    for (std::size_t k = 0; k < bytes; ++k) {
      auto nib = [](char c) {
        return static_cast<std::uint8_t>(c <= '9' ? c - '0' : c - 'a' + 10);
      };
      out[k] = static_cast<std::uint8_t>(nib(s[2 * k]) << 4 | nib(s[2 * k + 1]));
    }
    return true;
  }
  bool id64(const JValue& v, const std::string& path, std::uint64_t& out) {
    std::uint8_t b[8];
    if (!hex(v, path, b, 8)) return false;
    out = 0;
    for (std::uint8_t x : b) out = out << 8 | x;
    return true;
  }
  /// An array of exactly `n` items (n 0: any length from 2 to 64, returned in n).
  bool array(const JValue& v, const std::string& path, std::size_t& n) {
    if (v.kind != JValue::kArray)
      return fail(v, path, std::string("expected an array, got ") + kind_name(v.kind));
    if (n == 0) {
      if (v.items.size() < 2 || v.items.size() > est::kMaxTableNodes)
        return fail(v, path, "expected 2 to 64 nodes, got " + std::to_string(v.items.size()));
      n = v.items.size();
    } else if (v.items.size() != n) {
      return fail(v, path,
                  "expected " + std::to_string(n) + " items (one per node of axis_rpm), got " +
                      std::to_string(v.items.size()));
    }
    return true;
  }

 private:
  JsonError& e_;
};

// ---------------------------------------------------------------------------------------
// Writing.

std::string hex64(std::uint64_t v) {
  std::uint8_t b[8];
  for (int k = 0; k < 8; ++k) b[k] = static_cast<std::uint8_t>(v >> (8 * (7 - k)));
  return hex_string(b, 8);
}

class Writer {
 public:
  bool ok = true;
  std::string why;
  std::string out;

  std::string num(double d, const char* name) {
    if (!std::isfinite(d)) {
      if (ok) why = std::string(name) + " is not finite: JSON has no number for it";
      ok = false;
      return "null";
    }
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, d);  // the shortest that reads back
    return std::string(b, r.ptr);
  }
  template <typename T>
  static std::string integer(T v) {
    return std::to_string(v);
  }
  std::string doubles(const double* v, std::size_t n, const char* name) {
    std::string s = "[";
    for (std::size_t k = 0; k < n; ++k) s += (k ? ", " : "") + num(v[k], name);
    return s + "]";
  }
};

const char* writer_names[] = {"unknown", "run", "replay", "reset"};

}  // namespace

bool learned_state_to_json(const LearnedStateFile& f, std::string& out, std::string& why) {
  Writer w;
  const est::PipelineLearnedState& s = f.state;
  const est::AdaptiveTableState& t = s.table;
  const std::size_t n = t.node_count;
  std::string& o = w.out;
  o += "{\n";
  o += "  \"format\": \"tcestd learned state\",\n";
  o += "  \"format_version\": " + std::to_string(kStateJsonVersion) + ",\n";
  o += "  \"schema\": " + std::to_string(f.version) + ",\n";
  o += "  \"sequence\": " + std::to_string(f.sequence) + ",\n";
  o += "  \"vehicle_identity\": \"" + hex64(f.id.vehicle) + "\",\n";
  o += "  \"axis_identity\": \"" + hex64(f.id.axis) + "\",\n";
  if (f.version >= 5) {
    const LearnedStateProvenance& p = f.provenance;
    const auto wi = static_cast<std::size_t>(p.writer);
    o += "  \"provenance\": {\n";
    o += std::string("    \"writer\": \"") + (wi < 4 ? writer_names[wi] : "unknown") + "\",\n";
    o += "    \"learned_until_unix_ns\": " + std::to_string(p.learned_until_unix_ns) + ",\n";
    o += "    \"config_sha256\": \"" + hex_string(p.config_sha256.data(), 32) + "\",\n";
    o += "    \"tcestd_version\": " +
         json_string(std::string(p.tcestd_version.data(),
                                 strnlen(p.tcestd_version.data(), p.tcestd_version.size()))) +
         "\n";
    o += "  },\n";
  } else {
    o += "  \"provenance\": null,\n";
  }
  o += "  \"axis_rpm\": " + w.doubles(t.nodes_rpm.data(), n, "axis_rpm") + ",\n";
  if (s.has_touchpoint) {
    const auto& a = s.touchpoint;
    o += "  \"touchpoint\": {\n";
    o += "    \"adaptive\": {\"theta_nm\": " + w.num(a.theta_nm, "touchpoint.adaptive.theta_nm") +
         ", \"resid_var_nm2\": " + w.num(a.resid_var, "touchpoint.adaptive.resid_var_nm2") +
         ", \"decay\": " + w.num(a.decay, "touchpoint.adaptive.decay") +
         ", \"gain\": " + w.num(a.gain, "touchpoint.adaptive.gain") +
         ", \"samples\": " + std::to_string(a.samples) +
         ", \"valid\": " + (a.valid ? "true" : "false") + "},\n";
    if (s.has_backstepping) {
      const auto& b = s.backstepping;
      o += "    \"backstepping\": {\"theta_nm\": " +
           w.num(b.theta_nm, "touchpoint.backstepping.theta_nm") +
           ", \"p_cov\": " + w.num(b.p_cov, "touchpoint.backstepping.p_cov") +
           ", \"prior_gain\": " + w.num(b.prior_gain, "touchpoint.backstepping.prior_gain") +
           ", \"last_a\": " + w.num(b.last_a, "touchpoint.backstepping.last_a") +
           ",\n      \"coef_sum\": " +
           w.doubles(b.coef_sum.data(), 5, "touchpoint.backstepping.coef_sum") +
           ",\n      \"resid_cov\": " +
           w.doubles(b.resid_cov.data(), 5, "touchpoint.backstepping.resid_cov") +
           ",\n      \"samples\": " + std::to_string(b.samples) +
           ", \"valid\": " + (b.valid ? "true" : "false") + "}\n";
    } else {
      o += "    \"backstepping\": null\n";
    }
    o += "  },\n";
  } else {
    o += "  \"touchpoint\": null,\n";
  }
  if (s.has_table) {
    std::string counts = "[";
    for (std::size_t k = 0; k < n; ++k) counts += (k ? ", " : "") + std::to_string(t.counts[k]);
    counts += "]";
    o += "  \"table\": {\n";
    o += "    \"mu\": " + w.doubles(t.theta.data(), n, "table.mu") + ",\n";
    o += "    \"r_diag\": " + w.doubles(t.r_diag.data(), n, "table.r_diag") + ",\n";
    o += "    \"r_off\": " + w.doubles(t.r_off.data(), n, "table.r_off") + ",\n";
    o += "    \"counts\": " + counts + ",\n";
    o += "    \"residual_var\": " + w.num(t.residual_var, "table.residual_var") + ",\n";
    o += "    \"updates\": " + std::to_string(t.updates) + ",\n";
    o += "    \"engagements\": " + std::to_string(s.engagements) + "\n";
    o += "  },\n";
  } else {
    o += "  \"table\": null,\n";
  }
  if (std::isnan(s.fusion_mean_square_nm2))
    o += "  \"torque\": null\n";
  else
    o += "  \"torque\": {\"fusion_mean_square_nm2\": " +
         w.num(s.fusion_mean_square_nm2, "torque.fusion_mean_square_nm2") + "}\n";
  o += "}\n";
  if (!w.ok) {
    why = w.why;
    return false;
  }
  // What is exported must import to the same bytes, or it is not exported.
  LearnedStateFile back;
  std::string err;
  if (!learned_state_from_json(o, "export", back, err)) {
    why = "the state does not pass the import's checks (" + err + ")";
    return false;
  }
  if (encode_learned_state_file(back) != encode_learned_state_file(f)) {
    why =
        "the state would not import to the same bytes (a value outside what the layout "
        "names, e.g. backstepping values in a file that says it has none)";
    return false;
  }
  out = std::move(o);
  return true;
}

bool learned_state_from_json(const std::string& text, const std::string& name,
                             LearnedStateFile& out, std::string& error) {
  JsonError e;
  JValue root;
  auto failed = [&] {
    error = name + ":" + std::to_string(e.line) + ":" + std::to_string(e.col) + ": " + e.what;
    return false;
  };
  if (!Parser(text).document(root, e)) return failed();
  Layout L(e);
  if (!L.keys(root, "the document",
              {"format", "format_version", "schema", "sequence", "vehicle_identity",
               "axis_identity", "provenance", "axis_rpm", "touchpoint", "table", "torque"}))
    return failed();
  LearnedStateFile f;
  std::string format;
  if (!L.str(L.at(root, "format"), "format", format)) return failed();
  if (format != "tcestd learned state") {
    L.fail(L.at(root, "format"), "format",
           "expected \"tcestd learned state\", got " + json_string(format));
    return failed();
  }
  std::uint64_t fv = 0;
  if (!L.u64(L.at(root, "format_version"), "format_version", fv)) return failed();
  if (fv != kStateJsonVersion) {
    L.fail(L.at(root, "format_version"), "format_version",
           "expected " + std::to_string(kStateJsonVersion) +
               " (this build reads that version), got " + std::to_string(fv));
    return failed();
  }
  std::uint64_t schema = 0;
  if (!L.u64(L.at(root, "schema"), "schema", schema)) return failed();
  if (schema < kLearnedStateOldestVersion || schema > kLearnedStateVersion) {
    L.fail(L.at(root, "schema"), "schema",
           "expected a learned-state schema from " + std::to_string(kLearnedStateOldestVersion) +
               " to " + std::to_string(kLearnedStateVersion) + ", got " + std::to_string(schema));
    return failed();
  }
  f.version = static_cast<std::uint32_t>(schema);
  if (!L.u64(L.at(root, "sequence"), "sequence", f.sequence) ||
      !L.id64(L.at(root, "vehicle_identity"), "vehicle_identity", f.id.vehicle) ||
      !L.id64(L.at(root, "axis_identity"), "axis_identity", f.id.axis))
    return failed();

  // Provenance: schema 5 has it, older schemas do not.
  const JValue& pv = L.at(root, "provenance");
  if (f.version < 5) {
    if (pv.kind != JValue::kNull) {
      L.fail(pv, "provenance",
             "expected null: schema " + std::to_string(f.version) + " records none");
      return failed();
    }
  } else {
    if (!L.keys(pv, "provenance",
                {"writer", "learned_until_unix_ns", "config_sha256", "tcestd_version"}))
      return failed();
    LearnedStateProvenance& p = f.provenance;
    std::string wname, version;
    if (!L.str(L.at(pv, "writer"), "provenance.writer", wname)) return failed();
    bool known = false;
    for (std::size_t k = 0; k < 4; ++k)
      if (wname == writer_names[k]) {
        p.writer = static_cast<StateWriter>(k);
        known = true;
      }
    if (!known) {
      L.fail(
          L.at(pv, "writer"), "provenance.writer",
          "expected one of \"unknown\", \"run\", \"replay\", \"reset\", got " + json_string(wname));
      return failed();
    }
    if (!L.i64(L.at(pv, "learned_until_unix_ns"), "provenance.learned_until_unix_ns",
               p.learned_until_unix_ns) ||
        !L.hex(L.at(pv, "config_sha256"), "provenance.config_sha256", p.config_sha256.data(), 32) ||
        !L.str(L.at(pv, "tcestd_version"), "provenance.tcestd_version", version))
      return failed();
    bool printable = version.size() < p.tcestd_version.size();
    for (const char ch : version) printable = printable && ch >= 0x20 && ch < 0x7F;
    if (!printable) {
      L.fail(L.at(pv, "tcestd_version"), "provenance.tcestd_version",
             "expected at most 15 printable ASCII characters, got " + json_string(version));
      return failed();
    }
    set_provenance_version(p, version.c_str());
  }

  // The node axis: strictly increasing, 2 to 64 nodes.
  est::PipelineLearnedState& s = f.state;
  est::AdaptiveTableState& t = s.table;
  const JValue& axis = L.at(root, "axis_rpm");
  std::size_t n = 0;
  if (!L.array(axis, "axis_rpm", n)) return failed();
  t.node_count = n;
  for (std::size_t k = 0; k < n; ++k) {
    const std::string path = "axis_rpm[" + std::to_string(k) + "]";
    const double lo = k == 0 ? -HUGE_VAL : std::nextafter(t.nodes_rpm[k - 1], HUGE_VAL);
    if (!L.f64(axis.items[k], path, t.nodes_rpm[k], lo, HUGE_VAL,
               "a node above the one before (the axis increases strictly)"))
      return failed();
  }

  // Touchpoint.
  const JValue& tp = L.at(root, "touchpoint");
  s.has_touchpoint = tp.kind != JValue::kNull;
  if (!s.has_touchpoint && f.version < 5) {
    L.fail(tp, "touchpoint", "expected an object: a part may be absent in schema 5 only");
    return failed();
  }
  if (s.has_touchpoint) {
    if (!L.keys(tp, "touchpoint", {"adaptive", "backstepping"})) return failed();
    const JValue& a = L.at(tp, "adaptive");
    auto& ad = s.touchpoint;
    const std::string pa = "touchpoint.adaptive.";
    if (!L.keys(a, "touchpoint.adaptive",
                {"theta_nm", "resid_var_nm2", "decay", "gain", "samples", "valid"}) ||
        !L.f64(L.at(a, "theta_nm"), pa + "theta_nm", ad.theta_nm) ||
        !L.f64(L.at(a, "resid_var_nm2"), pa + "resid_var_nm2", ad.resid_var, 0.0, HUGE_VAL,
               "a variance, >= 0") ||
        !L.f64(L.at(a, "decay"), pa + "decay", ad.decay, 0.0, 1.0, "a share from 0 to 1") ||
        !L.f64(L.at(a, "gain"), pa + "gain", ad.gain) ||
        !L.u32(L.at(a, "samples"), pa + "samples", ad.samples) ||
        !L.boolean(L.at(a, "valid"), pa + "valid", ad.valid))
      return failed();
    const JValue& b = L.at(tp, "backstepping");
    s.has_backstepping = b.kind != JValue::kNull;
    if (s.has_backstepping && f.version < 3) {
      L.fail(b, "touchpoint.backstepping",
             "expected null: schema " + std::to_string(f.version) + " has no backstepping block");
      return failed();
    }
    if (s.has_backstepping) {
      auto& bs = s.backstepping;
      const std::string pb = "touchpoint.backstepping.";
      if (!L.keys(b, "touchpoint.backstepping",
                  {"theta_nm", "p_cov", "prior_gain", "last_a", "coef_sum", "resid_cov", "samples",
                   "valid"}) ||
          !L.f64(L.at(b, "theta_nm"), pb + "theta_nm", bs.theta_nm) ||
          !L.f64(L.at(b, "p_cov"), pb + "p_cov", bs.p_cov,
                 std::numeric_limits<double>::denorm_min(), HUGE_VAL, "a covariance, > 0") ||
          !L.f64(L.at(b, "prior_gain"), pb + "prior_gain", bs.prior_gain, 0.0, 1.0,
                 "a share from 0 to 1") ||
          !L.f64(L.at(b, "last_a"), pb + "last_a", bs.last_a, 0.0, 1.0, "a from 0 to 1") ||
          !L.u32(L.at(b, "samples"), pb + "samples", bs.samples) ||
          !L.boolean(L.at(b, "valid"), pb + "valid", bs.valid))
        return failed();
      for (const char* key : {"coef_sum", "resid_cov"}) {
        const JValue& arr = L.at(b, key);
        std::size_t five = 5;
        auto& dst = std::strcmp(key, "coef_sum") == 0 ? bs.coef_sum : bs.resid_cov;
        if (!L.array(arr, pb + key, five)) return failed();
        for (std::size_t k = 0; k < 5; ++k)
          if (!L.f64(arr.items[k], pb + key + "[" + std::to_string(k) + "]", dst[k],
                     k == 0 ? 0.0 : -HUGE_VAL, HUGE_VAL, "a sum of squares, >= 0"))
            return failed();
      }
    }
  }

  // Table.
  const JValue& tb = L.at(root, "table");
  s.has_table = tb.kind != JValue::kNull;
  if (!s.has_table && f.version < 5) {
    L.fail(tb, "table", "expected an object: a part may be absent in schema 5 only");
    return failed();
  }
  if (s.has_table) {
    if (!L.keys(tb, "table",
                {"mu", "r_diag", "r_off", "counts", "residual_var", "updates", "engagements"}))
      return failed();
    for (const char* key : {"mu", "r_diag", "r_off"}) {
      const JValue& arr = L.at(tb, key);
      std::size_t m = n;
      if (!L.array(arr, std::string("table.") + key, m)) return failed();
      double* dst = std::strcmp(key, "mu") == 0       ? t.theta.data()
                    : std::strcmp(key, "r_diag") == 0 ? t.r_diag.data()
                                                      : t.r_off.data();
      for (std::size_t k = 0; k < n; ++k)
        if (!L.f64(arr.items[k], std::string("table.") + key + "[" + std::to_string(k) + "]",
                   dst[k]))
          return failed();
    }
    const JValue& counts = L.at(tb, "counts");
    std::size_t m = n;
    if (!L.array(counts, "table.counts", m)) return failed();
    for (std::size_t k = 0; k < n; ++k)
      if (!L.u32(counts.items[k], "table.counts[" + std::to_string(k) + "]", t.counts[k]))
        return failed();
    if (!L.f64(L.at(tb, "residual_var"), "table.residual_var", t.residual_var, 0.0, HUGE_VAL,
               "a variance, >= 0") ||
        !L.u64(L.at(tb, "updates"), "table.updates", t.updates) ||
        !L.u64(L.at(tb, "engagements"), "table.engagements", s.engagements))
      return failed();
    // R (6.11) positive definite, as the table's own check on load.
    std::array<double, est::kMaxTableNodes> ones{}, z{};
    ones.fill(1.0);
    if (!est::AdaptiveTable::solve_tridiagonal(n, t.r_diag.data(), t.r_off.data(), ones.data(),
                                               z.data())) {
      L.fail(L.at(tb, "r_diag"), "table.r_diag",
             "expected R (r_diag, r_off) positive definite, it is not");
      return failed();
    }
  }

  // Torque.
  const JValue& tq = L.at(root, "torque");
  if (tq.kind == JValue::kNull) {
    if (f.version >= 2 && f.version < 5) {
      L.fail(tq, "torque",
             "expected an object: schema " + std::to_string(f.version) +
                 " holds the fused torque's m");
      return failed();
    }
  } else {
    if (f.version < 2) {
      L.fail(tq, "torque", "expected null: schema 1 holds no m");
      return failed();
    }
    if (!L.keys(tq, "torque", {"fusion_mean_square_nm2"}) ||
        !L.f64(L.at(tq, "fusion_mean_square_nm2"), "torque.fusion_mean_square_nm2",
               s.fusion_mean_square_nm2, 0.0, HUGE_VAL, "a mean square, >= 0"))
      return failed();
  }
  if (encode_learned_state_file(f).empty()) {
    L.fail(root, "the document", "does not fit the binary layout");
    return failed();
  }
  out = f;
  return true;
}

}  // namespace tcestd::daemon
