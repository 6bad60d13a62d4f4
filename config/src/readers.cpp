#include "readers.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace tcestd::config::detail {

std::string key_path(const MapView& m, const std::string& key) {
  return m.where() + "." + key;
}

// A bound as a person writes it: 1000 and 100000 in full, 1e-06 and 2.5e+12 in short.
std::string format_bound(double v) {
  char buf[32];
  if (v == std::floor(v) && std::fabs(v) < 1e12)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

namespace {

std::string describe(const Range& r) {
  return std::string("a number in ") + (r.lo_open ? "(" : "[") + format_bound(r.lo) + ", " +
         format_bound(r.hi) + (r.hi_open ? ")" : "]");
}

}  // namespace

// A number under `key` within `range`; false (and an error where appropriate) when absent or
// bad. NaN and infinities are refused whatever the range.
bool number(MapView& m, const std::string& key, double& out, const Range& range, bool required) {
  const YAML::Node n = m.take(key);
  if (!n) {
    if (required) m.ctx().error(m.mark(), "missing required key '" + key_path(m, key) + "'");
    return false;
  }
  double v = 0.0;
  const bool ok = yaml::scalar_number(n, v);
  if (!ok) {
    m.ctx().error(n.Mark(), "expected a number for '" + key_path(m, key) + "'");
    return false;
  }
  std::string why;
  if (!std::isfinite(v))
    why = "a finite number";
  else if (!range.contains(v))
    why = range.below && !range.above(v) ? std::string(range.below) : describe(range);
  if (!why.empty()) {
    m.ctx().error(n.Mark(),
                  "expected " + why + " for '" + key_path(m, key) + "', got " + n.Scalar());
    return false;
  }
  out = v;
  return true;
}

// Integers accept decimal and 0x-prefixed hexadecimal (CAN identifiers are written in hex).
bool integer(MapView& m, const std::string& key, std::uint64_t& out, std::uint64_t max,
             bool required) {
  const YAML::Node n = m.take(key);
  if (!n) {
    if (required) m.ctx().error(m.mark(), "missing required key '" + key_path(m, key) + "'");
    return false;
  }
  std::string s = n.IsScalar() ? n.Scalar() : std::string();
  int base = 10;
  std::size_t skip = 0;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    skip = 2;
  }
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data() + skip, s.data() + s.size(), v, base);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || v > max) {
    m.ctx().error(n.Mark(), "expected an integer 0.." + std::to_string(max) + " for '" +
                                key_path(m, key) + "'" + (s.empty() ? "" : ", got " + s));
    return false;
  }
  out = v;
  return true;
}

bool boolean(MapView& m, const std::string& key, bool& out) {
  const YAML::Node n = m.take(key);
  if (!n) return false;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok) m.ctx().error(n.Mark(), "expected true or false for '" + key_path(m, key) + "'");
  return ok;
}

bool string(MapView& m, const std::string& key, std::string& out, bool required) {
  const YAML::Node n = m.take(key);
  if (!n) {
    if (required) m.ctx().error(m.mark(), "missing required key '" + key_path(m, key) + "'");
    return false;
  }
  if (!n.IsScalar()) {
    m.ctx().error(n.Mark(), "expected a string for '" + key_path(m, key) + "'");
    return false;
  }
  out = n.Scalar();
  return true;
}

// `byte_order` of a hand layout: intel (default) or motorola; false with an error if neither.
bool byte_order(MapView& m, can::ByteOrder& out) {
  std::string order;
  if (!string(m, "byte_order", order)) return true;
  if (order == "intel" || order == "little_endian") {
    out = can::ByteOrder::kIntel;
  } else if (order == "motorola" || order == "big_endian") {
    out = can::ByteOrder::kMotorola;
  } else {
    m.ctx().error(m.node()["byte_order"].Mark(),
                  "expected 'intel' or 'motorola' for '" + key_path(m, "byte_order") + "'");
    return false;
  }
  return true;
}

namespace {

// The kernel's rule for a network interface name (dev_valid_name, net/core/dev.c): 1 to
// IFNAMSIZ - 1 = 15 bytes, not "." or "..", no '/', ':' or whitespace (the kernel's isspace,
// which counts 0xA0 too). A NUL would cut the name short where the socket API reads it.
bool valid_interface_name(const std::string& name) {
  if (name.empty() || name.size() > 15 || name == "." || name == "..") return false;
  return std::none_of(name.begin(), name.end(), [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return c == '/' || c == ':' || c == ' ' || (c >= '\t' && c <= '\r') || c == 0xA0 || c == 0;
  });
}

// A name as a message shows it: control bytes, 0xA0 and a NUL as \xHH, so that a message is
// never cut short or garbled by what it quotes.
std::string printable(const std::string& name) {
  std::string out;
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7F || c == 0xA0) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace

// An interface name under `n`, checked as valid_interface_name; `where` names it in messages.
bool interface_name(const Ctx& ctx, const YAML::Node& n, const std::string& where,
                    std::string& out) {
  if (!n.IsScalar() || !valid_interface_name(n.Scalar())) {
    ctx.error(n.Mark(),
              "expected an interface name of 1 to 15 bytes, not '.' or '..', without "
              "'/', ':' or whitespace, for '" +
                  where + "'" + (n.IsScalar() ? ", got '" + printable(n.Scalar()) + "'" : ""));
    return false;
  }
  out = n.Scalar();
  return true;
}

std::int64_t ms_to_ns(double ms) {
  return static_cast<std::int64_t>(std::llround(ms * 1e6));
}

}  // namespace tcestd::config::detail
