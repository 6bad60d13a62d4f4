#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "tcestd/can/dbc.hpp"
#include "tcestd/can/frame.hpp"
#include "tcestd/config/bounded_file.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/config/layers.hpp"
#include "tcestd/config/protected_layout.hpp"
#include "tcestd/config/units.hpp"
#include "tcestd/config/yaml_map.hpp"

namespace tcestd::config {

std::string ConfigError::to_string() const {
  std::ostringstream s;
  s << file;
  if (line > 0) s << ':' << line << ':' << column;
  s << ": " << message;
  return s.str();
}

namespace {

using est::Role;

using yaml::MapView;
using Ctx = yaml::ErrorSink;

// The values a number may take: from `lo` to `hi`, each end open or closed. A value below a
// lower end of 0 is described in words ("a positive number", "a number >= 0"); otherwise the
// message states the whole range, e.g. "a number in [0.5, 1000]".
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_open = true;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = true;
  const char* below = nullptr;  ///< words for a value below `lo`; nullptr: the range itself

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  bool above(double v) const { return hi_open ? v >= hi : v > hi; }
};

constexpr double kInf = std::numeric_limits<double>::infinity();

/// (0, hi]
constexpr Range positive(double hi = kInf) {
  return {0.0, true, hi, !(hi < kInf), "a positive number"};
}
/// [0, hi]
constexpr Range non_negative(double hi = kInf) {
  return {0.0, false, hi, !(hi < kInf), "a number >= 0"};
}
/// [lo, hi]
constexpr Range closed(double lo, double hi) {
  return {lo, false, hi, false, nullptr};
}

constexpr Range kAny{};                                         // any finite number
constexpr Range kUnitInterval{0.0, true, 1.0, false, nullptr};  // (0, 1]

// Families of bounds (docs/configuration.md "Value ranges"): loose enough for any road vehicle
// and actuator, tight enough that a slip of the keyboard (1e12 for 10) is refused at start-up
// instead of turning into 0 ticks or a filter that trusts nothing.
constexpr Range kTickPeriodMs = closed(0.5, 1000.0);   // a fixed-period CAN loop: 2 kHz to 1 Hz
constexpr Range kFramePeriodMs = positive(600'000.0);  // periods and timeouts: up to 10 min
constexpr Range kTimeConstantS = non_negative(3600.0);
constexpr Range kPositiveTimeS = positive(3600.0);
constexpr Range kLongTimeS = positive(86'400.0);  // a day: log gaps, state saving
constexpr Range kMassKg = positive(100'000.0);
constexpr Range kInertiaKgm2 = positive(1000.0);
constexpr Range kRadiusM = positive(5.0);
constexpr Range kVehicleLengthM = positive(20.0);
constexpr Range kTravelM = positive(0.1);  // actuator travel: touchpoint, windows, its SD
constexpr Range kSpeedMps = positive(100.0);
// Standard deviations: a floor far below any sensor's noise, so that a denormal (1e-320)
// is refused instead of making a filter trust a measurement without limit.
constexpr Range standard_deviation(double hi) {
  return {1e-6, false, hi, false, "a standard deviation of at least 1e-06"};
}
constexpr Range kSpeedSdMps = standard_deviation(100.0);
constexpr Range kWheelSpeedRadps = positive(1000.0);
constexpr Range kTorqueSdNm = standard_deviation(100'000.0);
constexpr Range kWheelSpeedSdRadps = standard_deviation(1000.0);
constexpr Range kSlipRpm = non_negative(100'000.0);
constexpr Range kRatio = positive(100.0);
constexpr Range kRelative = non_negative(10.0);
constexpr Range kVoltageV = closed(-1000.0, 1000.0);
constexpr Range kSamples = positive(1e9);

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

std::string describe(const Range& r) {
  return std::string("a number in ") + (r.lo_open ? "(" : "[") + format_bound(r.lo) + ", " +
         format_bound(r.hi) + (r.hi_open ? ")" : "]");
}

// A number under `key` within `range`; false (and an error where appropriate) when absent or
// bad. NaN and infinities are refused whatever the range.
bool number(MapView& m, const std::string& key, double& out, const Range& range,
            bool required = false) {
  const YAML::Node n = m.take(key);
  if (!n) {
    if (required) m.ctx().error(m.mark(), "missing required key '" + key_path(m, key) + "'");
    return false;
  }
  double v = 0.0;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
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
             bool required = false) {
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

bool string(MapView& m, const std::string& key, std::string& out, bool required = false) {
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

struct LoadedDbc {
  std::string name;  ///< as written in the configuration
  std::string path;
  can::DbcDatabase db;
  bool failed = false;  ///< unreadable or invalid: its errors are reported, lookups stay quiet
  /// Read tolerantly: the reader's problems, sorted once the messages in use are known.
  std::vector<can::DbcError> problems;
  /// Names looked up in it by an input role or the tick trigger (found or not).
  mutable std::set<std::string> used;
};

std::vector<LoadedDbc> load_dbcs(const Ctx& ctx, const YAML::Node& node, bool strict) {
  std::vector<LoadedDbc> out;
  if (!node) return out;
  std::vector<YAML::Node> items;
  if (node.IsScalar()) {
    items.push_back(node);
  } else if (node.IsSequence()) {
    for (const auto& n : node) items.push_back(n);
  } else {
    ctx.error(node.Mark(), "expected a DBC file name or a list of them for 'dbc'");
    return out;
  }
  for (const auto& n : items) {
    if (!n.IsScalar()) {
      ctx.error(n.Mark(), "expected a DBC file name");
      continue;
    }
    const std::string name = n.Scalar();
    // Relative to the file that names it (a layer's base may lie elsewhere).
    const std::filesystem::path p =
        std::filesystem::path(name).is_absolute()
            ? std::filesystem::path(name)
            : std::filesystem::path(ctx.file_of(n.Mark())).parent_path() / name;
    const FileText file = read_regular_file(p.string(), kMaxDbcBytes);
    if (!file.ok()) {
      ctx.error(n.Mark(), file.failure("DBC file '" + p.string() + "'"));
      // Marked failed: lookups in it stay quiet instead of repeating "message not found".
      out.push_back(LoadedDbc{name, p.string(), {}, true, {}, {}});
      continue;
    }
    can::DbcParseResult parsed = can::parse_dbc(file.text);
    if (!strict) {
      out.push_back(
          LoadedDbc{name, p.string(), std::move(parsed.db), false, std::move(parsed.errors), {}});
      continue;
    }
    for (const auto& e : parsed.errors)
      ctx.errors->push_back({p.string(), e.line, e.column, e.message});
    out.push_back(LoadedDbc{name, p.string(), std::move(parsed.db), !parsed.ok(), {}, {}});
  }
  return out;
}

// The strict core of a tolerant read (docs/dbc.md): a problem that concerns a message the
// configuration uses is an error, any other a warning kept beside the database.
void sort_dbc_problems(const Ctx& ctx, const std::vector<LoadedDbc>& dbcs, LoadResult& res) {
  for (const LoadedDbc& d : dbcs) {
    if (d.failed) continue;
    DbcFileWarnings w{d.name, d.path, {}};
    for (const can::DbcError& e : d.problems) {
      const auto used = std::find_if(e.messages.begin(), e.messages.end(),
                                     [&](const std::string& m) { return d.used.count(m) > 0; });
      if (used != e.messages.end()) {
        ctx.errors->push_back(
            {d.path, e.line, e.column,
             e.message + " (in message '" + *used + "', which the configuration uses)"});
      } else {
        res.warnings.push_back({d.path, e.line, e.column, e.message});
        w.warnings.push_back(e);
      }
    }
    res.config.dbc_warnings.push_back(std::move(w));
  }
}

config::Dimension role_dimension(Role r) {
  switch (r) {
    case Role::kWheelSpeedFl:
    case Role::kWheelSpeedFr:
    case Role::kWheelSpeedRl:
    case Role::kWheelSpeedRr:
    case Role::kYawRate:
    case Role::kEngineSpeed:
    case Role::kTurbineSpeed:
      return Dimension::kAngularVelocity;
    case Role::kAccelX:
      return Dimension::kAcceleration;
    case Role::kMotorVoltage:
    case Role::kCamPosition:
      return Dimension::kVoltage;
    case Role::kEngineTorque:
      return Dimension::kTorque;
    case Role::kTirePressureFront:
    case Role::kTirePressureRear:
    case Role::kTirePressureFl:
    case Role::kTirePressureFr:
    case Role::kTirePressureRl:
    case Role::kTirePressureRr:
      return Dimension::kPressure;
    case Role::kSteeringAngle:
      return Dimension::kAngle;
    case Role::kClutchPositionRequest:
      return Dimension::kLength;
    default:
      return Dimension::kDimensionless;
  }
}

bool role_required(Role r) {
  return r == Role::kWheelSpeedFl || r == Role::kWheelSpeedFr || r == Role::kWheelSpeedRl ||
         r == Role::kWheelSpeedRr || r == Role::kAccelX;
}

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

void parse_role(const Ctx& ctx, const YAML::Node& node, int key_line, Role role,
                const std::vector<LoadedDbc>& dbcs, InputRole& out) {
  const std::string name(est::kRoleNames[static_cast<std::size_t>(role)]);
  if (node.IsScalar() && node.Scalar() == "absent") {
    out.configured = false;
    return;
  }
  if (!node.IsMap()) {
    ctx.error(
        node.Mark(),
        "input '" + name + "' must be 'absent' or a mapping (message/signal, or id/start_bit/...)");
    return;
  }
  MapView m(ctx, node, "inputs." + name);
  SignalSource& s = out.source;
  s.line = key_line;
  bool ok = true;
  double period_ms = 0.0;
  bool have_period = false;
  std::string unit;
  const bool by_dbc = m.has("message") || m.has("signal");
  if (by_dbc) {
    std::string dbc_name;
    string(m, "dbc", dbc_name);
    ok &= string(m, "message", s.message, true);
    ok &= string(m, "signal", s.signal, true);
    for (const char* k : {"id", "extended", "dlc", "start_bit", "length", "byte_order", "signed",
                          "factor", "offset", "min", "max"})
      if (m.take(k))
        ctx.error(node[k].Mark(), std::string("'") + k +
                                      "' cannot be combined with message/signal: the DBC gives it");
    if (!ok) return;
    const can::DbcMessage* msg = find_message(ctx, dbcs, node["message"], dbc_name, s.message);
    if (!msg || !receivable(ctx, node["message"], *msg)) return;
    const can::DbcSignal* sig = msg->find_signal(s.signal);
    if (!sig) {
      std::string names;
      for (std::size_t i = 0; i < msg->signals.size() && i < 8; ++i)
        names += (i ? ", " : "") + msg->signals[i].name;
      if (msg->signals.size() > 8) names += ", ...";
      ctx.error(node["signal"].Mark(), "signal '" + s.signal + "' not found in message '" +
                                           s.message + "' (it has: " + names + ")");
      return;
    }
    if (sig->is_multiplexed || sig->is_multiplexor) {
      ctx.error(node["signal"].Mark(),
                "signal '" + s.signal + "' is multiplexed; multiplexed signals are not supported");
      return;
    }
    s.id = msg->id;
    s.extended = msg->extended;
    s.frame_len = msg->length;
    s.layout = sig->layout;
    s.unit = sig->unit;
    if (sig->minimum != 0.0 || sig->maximum != 0.0) {
      s.has_range = sig->minimum < sig->maximum;
      s.minimum = sig->minimum;
      s.maximum = sig->maximum;
    }
    if (msg->cycle_time_ms > 0) {
      period_ms = msg->cycle_time_ms;
      have_period = true;
    }
  } else {
    std::uint64_t v = 0;
    ok &= integer(m, "id", v, can::kEffMask, true);
    s.id = static_cast<std::uint32_t>(v);
    boolean(m, "extended", s.extended);
    if (ok && !s.extended && s.id > can::kSffMask) {
      ctx.error(node["id"].Mark(), "identifier above 0x7FF needs 'extended: true'");
      ok = false;
    }
    if (integer(m, "dlc", v, can::kFdMaxLen)) s.frame_len = static_cast<std::uint8_t>(v);
    if (integer(m, "start_bit", v, 8u * can::kFdMaxLen - 1u, true))
      s.layout.start_bit = static_cast<std::uint16_t>(v);
    else
      ok = false;
    if (integer(m, "length", v, 64, true))
      s.layout.length = static_cast<std::uint8_t>(v);
    else
      ok = false;
    ok &= byte_order(m, s.layout.order);
    boolean(m, "signed", s.layout.is_signed);
    number(m, "factor", s.layout.factor, kAny);
    number(m, "offset", s.layout.offset, kAny);
    const bool has_min = number(m, "min", s.minimum, kAny);
    const bool has_max = number(m, "max", s.maximum, kAny);
    if (has_min != has_max) {
      ctx.error(node.Mark(), "'inputs." + name + "' needs both 'min' and 'max' or neither");
    } else if (has_min) {
      if (s.minimum >= s.maximum)
        ctx.error(node["min"].Mark(), "'min' must be below 'max' in 'inputs." + name + "'");
      s.has_range = true;
    }
    if (!m.has("unit")) {
      ctx.error(node.Mark(), "missing required key 'inputs." + name + ".unit'");
      ok = false;
    }
    if (ok) {
      if (const char* why = can::layout_error(s.layout, s.frame_len)) {
        ctx.error(node["start_bit"].Mark(),
                  "'inputs." + name + "': " + why + " (" + std::to_string(s.frame_len) + " bytes)");
        ok = false;
      }
    }
  }
  if (string(m, "unit", unit)) s.unit = unit;
  if (number(m, "period_ms", period_ms, kFramePeriodMs)) have_period = true;
  double timeout_ms = 0.0;
  const bool have_timeout = number(m, "timeout_ms", timeout_ms, kFramePeriodMs);
  // A wheel speed some vehicles report as a linear speed (km/h at the ECU's own radius).
  double speed_radius_m = 0.0;
  const bool have_speed_radius = number(m, "speed_radius_m", speed_radius_m, kRadiusM);
  m.finish();
  if (!have_period && m.node()["period_ms"].IsDefined() == false) {
    ctx.error(node.Mark(), "missing 'inputs." + name + ".period_ms'" +
                               (by_dbc ? " (the DBC gives no GenMsgCycleTime for this message)"
                                       : std::string()));
    ok = false;
  }
  if (!ok || !have_period) return;
  s.period_ns = ms_to_ns(period_ms);
  // Default timeout: ten periods, as opendbc's message validity does.
  s.timeout_ns = have_timeout ? ms_to_ns(timeout_ms) : 10 * s.period_ns;
  if (s.timeout_ns < s.period_ns) {
    ctx.error(node["timeout_ms"].Mark(),
              "'inputs." + name + ".timeout_ms' must not be shorter than its period");
    return;
  }
  const Dimension dim = role_dimension(role);
  const auto conv = lookup_unit(s.unit);
  const YAML::Mark unit_mark = m.node()["unit"] ? m.node()["unit"].Mark() : node.Mark();
  if (!conv) {
    ctx.error(unit_mark, "unknown unit '" + s.unit + "' for input '" + name + "' (expected " +
                             std::string(dimension_name(dim)) + ")");
    return;
  }
  const bool linear_wheel_speed =
      dim == Dimension::kAngularVelocity && conv->dimension == Dimension::kSpeed;
  if (linear_wheel_speed && !have_speed_radius) {
    ctx.error(unit_mark, "input '" + name + "' is a linear speed (" + s.unit +
                             "): give 'speed_radius_m', the radius it was computed with");
    return;
  }
  if (conv->dimension != dim && !linear_wheel_speed) {
    ctx.error(unit_mark, "unit '" + s.unit + "' of input '" + name + "' is not " +
                             std::string(dimension_name(dim)));
    return;
  }
  if (have_speed_radius && !linear_wheel_speed) {
    ctx.error(m.node()["speed_radius_m"].Mark(),
              "'speed_radius_m' applies only to a wheel speed given as a linear speed");
    return;
  }
  s.speed_radius_m = linear_wheel_speed ? speed_radius_m : 0.0;
  s.si_scale = conv->scale / (linear_wheel_speed ? speed_radius_m : 1.0);
  s.si_offset = conv->offset / (linear_wheel_speed ? speed_radius_m : 1.0);
  out.configured = true;
}

// Two roles in one frame must not share bits, and must agree on the frame's length.
// The position of a 1-based line of the document, for the files of its layers.
YAML::Mark line_mark(int line) {
  YAML::Mark m;
  m.line = line - 1;
  return m;
}

void check_overlaps(const Ctx& ctx, Config& c) {
  for (std::size_t a = 0; a < est::kRoleCount; ++a) {
    const InputRole& ra = c.inputs[a];
    if (!ra.configured) continue;
    for (std::size_t b = a + 1; b < est::kRoleCount; ++b) {
      const InputRole& rb = c.inputs[b];
      if (!rb.configured || rb.source.id != ra.source.id ||
          rb.source.extended != ra.source.extended)
        continue;
      const std::string na(est::kRoleNames[a]);
      const std::string nb(est::kRoleNames[b]);
      char idbuf[16];
      std::snprintf(idbuf, sizeof idbuf, "0x%X", rb.source.id);
      if (ra.source.frame_len != rb.source.frame_len) {
        ctx.errors->push_back({ctx.file_of(line_mark(rb.source.line)),
                               ctx.line_in_file(line_mark(rb.source.line)) + 1, 1,
                               "frame " + std::string(idbuf) + " has " +
                                   std::to_string(rb.source.frame_len) + " bytes for '" + nb +
                                   "' but " + std::to_string(ra.source.frame_len) + " for '" + na +
                                   "'"});
        continue;
      }
      // Reported at whichever of the two the file declares later.
      const bool b_later = rb.source.line >= ra.source.line;
      const std::string& later = b_later ? nb : na;
      const std::string& earlier = b_later ? na : nb;
      const int line = b_later ? rb.source.line : ra.source.line;
      for (unsigned bit = 0; bit < 8u * ra.source.frame_len; ++bit) {
        if (can::covers_bit(ra.source.layout, bit) && can::covers_bit(rb.source.layout, bit)) {
          ctx.errors->push_back(
              {ctx.file_of(line_mark(line)), ctx.line_in_file(line_mark(line)) + 1, 1,
               "input '" + later + "' overlaps input '" + earlier + "' in frame " +
                   std::string(idbuf) + " at bit " + std::to_string(bit)});
          break;
        }
      }
    }
  }
}

template <typename E, std::size_t N>
bool choice(MapView& m, const std::string& key,
            const std::array<std::pair<const char*, E>, N>& words, E& out);

// vehicle.converter (docs/configuration.md): the converter's TR against SR as its maker
// draws it, 2 to 16 points, SR strictly increasing in [0, 1], TR in [1, 10]; each refusal at
// the key or at the point it concerns.
void parse_converter(MapView& v, est::ConverterParams& out) {
  const YAML::Node node = v.take("converter");
  if (!node) return;
  MapView c(v.ctx(), node, "vehicle.converter");
  const YAML::Node sr = c.take("speed_ratio");
  const YAML::Node tr = c.take("torque_ratio");
  c.finish();
  const std::string n_max = std::to_string(est::kMaxConverterPoints);
  const auto list = [&](const YAML::Node& n, const char* key) {
    if (!n) {
      c.ctx().error(c.mark(), std::string("missing required key 'vehicle.converter.") + key + "'");
      return false;
    }
    if (!n.IsSequence() || n.size() < 2 || n.size() > est::kMaxConverterPoints) {
      c.ctx().error(n.Mark(), "expected a list of 2 to " + n_max +
                                  " numbers for "
                                  "'vehicle.converter." +
                                  key + "'");
      return false;
    }
    return true;
  };
  const bool sr_ok = list(sr, "speed_ratio");
  const bool tr_ok = list(tr, "torque_ratio");
  if (!sr_ok || !tr_ok) return;
  if (sr.size() != tr.size()) {
    c.ctx().error(tr.Mark(), "expected as many torque ratios as speed ratios (" +
                                 std::to_string(sr.size()) + ") in 'vehicle.converter', got " +
                                 std::to_string(tr.size()));
    return;
  }
  est::ConverterParams p = out;
  bool ok = true;
  const auto value = [&](const YAML::Node& n, double& x) {
    try {
      x = n.as<double>();
      return n.IsScalar() && std::isfinite(x);
    } catch (const YAML::Exception&) {
      return false;
    }
  };
  for (std::size_t i = 0; i < sr.size(); ++i) {
    double x = 0.0, y = 0.0;
    if (!value(sr[i], x) || x < 0.0 || x > 1.0) {
      c.ctx().error(sr[i].Mark(),
                    "expected a speed ratio (turbine / engine speed) in [0, 1] "
                    "for 'vehicle.converter.speed_ratio'");
      ok = false;
    } else if (i > 0 && !(x > p.speed_ratio[i - 1])) {
      c.ctx().error(sr[i].Mark(),
                    "expected 'vehicle.converter.speed_ratio' strictly "
                    "increasing: " +
                        format_bound(x) + " follows " + format_bound(p.speed_ratio[i - 1]));
      ok = false;
    }
    if (!value(tr[i], y) || y < 1.0 || y > 10.0) {
      c.ctx().error(tr[i].Mark(),
                    "expected a torque ratio (turbine / pump torque) in [1, 10] "
                    "for 'vehicle.converter.torque_ratio'");
      ok = false;
    }
    p.speed_ratio[i] = x;
    p.torque_ratio[i] = y;
  }
  if (!ok) return;
  p.points = static_cast<std::uint8_t>(sr.size());
  out = p;
}

void parse_vehicle(MapView& v, Config& c) {
  est::PipelineParams& p = c.pipeline;
  string(v, "name", c.vehicle_name);
  double mass = p.tire.mass_kg;
  number(v, "mass_kg", mass, kMassKg);
  p.tire.mass_kg = p.speed.mass_kg = mass;
  number(v, "cg_to_front_axle_m", p.tire.cg_to_front_axle_m, kVehicleLengthM);
  number(v, "cg_to_rear_axle_m", p.tire.cg_to_rear_axle_m, kVehicleLengthM);
  double ifd = p.clutch.front_diff_ratio;
  number(v, "front_diff_ratio", ifd, kRatio);
  p.clutch.front_diff_ratio = p.ctm1.front_diff_ratio = ifd;
  number(v, "rear_diff_ratio", p.clutch.rear_diff_ratio, kRatio);
  number(v, "front_inertia_kgm2", p.ctm1.front_inertia_kgm2, kInertiaKgm2);
  number(v, "rear_inertia_kgm2", p.ekf.model.rear_inertia_kgm2, kInertiaKgm2);
  number(v, "engine_torque_scale", p.driveline.engine_torque_scale, kRatio);
  number(v, "drag_product_kg_per_m", p.speed.drag_product_kg_per_m, non_negative(100.0));
  number(v, "rolling_a", p.speed.rolling_a, non_negative(1.0));
  number(v, "rolling_b_s2_per_m2", p.speed.rolling_b_s2_per_m2, non_negative(1.0));
  constexpr Range kEfficiency = closed(0.5, 1.0);
  number(v, "front_diff_efficiency", p.driveline.front_diff_efficiency, kEfficiency);
  number(v, "rear_diff_efficiency", p.driveline.rear_diff_efficiency, kEfficiency);
  choice(v, "rolling_resistance",
         std::array<std::pair<const char*, bool>, 2>{{{"body", false}, {"wheels", true}}},
         p.driveline.rolling_at_wheels);
  double g = p.speed.gravity_mps2;
  number(v, "gravity_mps2", g, positive(100.0));
  p.speed.gravity_mps2 = p.tire.gravity_mps2 = g;
  const YAML::Node gears = v.take("gear_ratios");
  if (gears) {
    if (!gears.IsSequence() || gears.size() > est::kMaxGears) {
      v.ctx().error(gears.Mark(), "expected a list of at most " + std::to_string(est::kMaxGears) +
                                      " gear ratios for 'vehicle.gear_ratios'");
    } else {
      std::uint8_t n = 0;
      for (const auto& gn : gears) {
        double r = 0.0;
        bool ok = gn.IsScalar();
        if (ok) {
          try {
            r = gn.as<double>();
          } catch (const YAML::Exception&) {
            ok = false;
          }
        }
        if (!ok || !std::isfinite(r) || !kRatio.contains(r)) {
          v.ctx().error(gn.Mark(), "expected a gear ratio in (0, 100]");
          continue;
        }
        p.driveline.gear_ratios[++n] = r;
      }
      p.driveline.gear_count = n;
    }
  }
  parse_converter(v, p.driveline.converter);
  v.finish();
}

void parse_tires(MapView& t, est::PipelineParams& p) {
  number(t, "undeformed_radius_front_m", p.tire.undeformed_radius_front_m, kRadiusM);
  number(t, "undeformed_radius_rear_m", p.tire.undeformed_radius_rear_m, kRadiusM);
  number(t, "lumped_param", p.tire.lumped_tire_param, positive(1e6));
  number(t, "stiffness_a_front", p.tire.stiffness_a_front, kAny);
  number(t, "stiffness_b_front", p.tire.stiffness_b_front, kAny);
  number(t, "stiffness_a_rear", p.tire.stiffness_a_rear, kAny);
  number(t, "stiffness_b_rear", p.tire.stiffness_b_rear, kAny);
  number(t, "stiffness_unit_n_per_m", p.tire.stiffness_unit_n_per_m, positive(1e8));
  double kpa = p.tire.nominal_pressure_front_pa * 1e-3;
  if (number(t, "nominal_pressure_front_kpa", kpa, positive(10'000.0)))
    p.tire.nominal_pressure_front_pa = kpa * 1e3;
  kpa = p.tire.nominal_pressure_rear_pa * 1e-3;
  if (number(t, "nominal_pressure_rear_kpa", kpa, positive(10'000.0)))
    p.tire.nominal_pressure_rear_pa = kpa * 1e3;
  // C_f, C_r of the torque models (4.2), (5.1) and the EKF-UI; the speed (4.10)-(4.11) takes
  // the same pair unless the speed pair is given (docs/torque.md "The speed pair").
  double cf = p.ctm1.stiffness_front_n;
  double cr = p.ekf.model.stiffness_rear_n;
  number(t, "longitudinal_stiffness_front_n", cf, positive(1e8));
  number(t, "longitudinal_stiffness_rear_n", cr, positive(1e8));
  p.ctm1.stiffness_front_n = p.ekf.model.stiffness_front_n = cf;
  p.ekf.model.stiffness_rear_n = cr;
  p.speed.stiffness_front_n = cf;
  p.speed.stiffness_rear_n = cr;
  number(t, "speed_stiffness_front_n", p.speed.stiffness_front_n, positive(1e8));
  number(t, "speed_stiffness_rear_n", p.speed.stiffness_rear_n, positive(1e8));
  t.finish();
}

void parse_actuator(MapView& a, est::ActuatorParams& p) {
  number(a, "motor_inertia_kgm2", p.motor_inertia_kgm2, kInertiaKgm2);
  number(a, "motor_damping_nms", p.motor_damping_nms, non_negative(100.0));
  number(a, "motor_resistance_ohm", p.motor_resistance_ohm, positive(1000.0));
  number(a, "motor_inductance_h", p.motor_inductance_h, positive(10.0));
  number(a, "torque_constant_nm_per_a", p.torque_constant_nm_per_a, positive(100.0));
  number(a, "back_emf_v_s_per_rad", p.back_emf_v_s_per_rad, positive(100.0));
  number(a, "supply_voltage_v", p.supply_voltage_v, positive(1000.0));
  number(a, "reduction_ratio", p.reduction_ratio, positive(10'000.0));
  number(a, "reduction_efficiency", p.reduction_efficiency, kUnitInterval);
  number(a, "lever_ratio", p.lever_ratio, positive(1000.0));
  number(a, "lever_efficiency", p.lever_efficiency, kUnitInterval);
  number(a, "ramp_efficiency", p.ramp_efficiency, kUnitInterval);
  number(a, "cam_slope_m_per_rad", p.cam_slope_m_per_rad, positive(1.0));
  number(a, "cam_intercept_m", p.cam_intercept_m, closed(-1.0, 1.0));
  number(a, "ball_ramp_gain", p.ball_ramp_gain, positive(1000.0));
  number(a, "ball_ramp_offset_m", p.ball_ramp_offset_m, closed(-1.0, 1.0));
  number(a, "ball_orbit_radius_m", p.ball_orbit_radius_m, kRadiusM);
  double deg = p.ramp_angle_rad * 180.0 / std::numbers::pi;
  if (number(a, "ramp_angle_deg", deg, positive())) {
    if (deg >= 90.0)
      a.ctx().error(a.node()["ramp_angle_deg"].Mark(), "expected a ramp angle below 90 degrees");
    p.ramp_angle_rad = deg * std::numbers::pi / 180.0;
  }
  number(a, "clutch_stiffness_n_per_m", p.clutch_stiffness_n_per_m, positive(1e10));
  // Up to +100 % stiffer per mm of compression: beyond, a spring is a stop.
  number(a, "clutch_spring_progression_per_m", p.clutch_spring_progression_per_m,
         non_negative(1e3));
  number(a, "nominal_touchpoint_m", p.nominal_touchpoint_m, kTravelM);
  number(a, "load_stiffness_nm_per_rad", p.load_stiffness_nm_per_rad, non_negative(1e6));
  const YAML::Node poly = a.take("cam_poly_m");
  if (poly) {
    bool ok = poly.IsSequence() && poly.size() == 4;
    for (std::size_t i = 0; ok && i < 4; ++i) {
      try {
        p.cam_poly_m[i] = poly[i].as<double>();
        ok = std::isfinite(p.cam_poly_m[i]);
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (ok && !(p.cam_poly_m[1] > 0.0)) ok = false;
    if (!ok)
      a.ctx().error(poly.Mark(),
                    "expected four finite numbers [h0 (m), h1 (m/rad) > 0, h2 (m/rad^2), "
                    "h3 (m/rad^3)] for 'actuator.cam_poly_m'");
  }
  number(a, "operating_cam_rad", p.operating_cam_rad, positive(100.0));
  number(a, "cam_sensor_offset_v", p.cam_sensor_offset_v, kVoltageV);
  number(a, "cam_sensor_gain_v_per_rad", p.cam_sensor_gain_v_per_rad, closed(-1000.0, 1000.0));
  if (p.cam_sensor_gain_v_per_rad == 0.0)
    a.ctx().error(a.mark(), "'actuator.cam_sensor_gain_v_per_rad' must not be zero");
  a.finish();
}

// One of several words for `key`; false when absent or not one of them (with an error).
template <typename E, std::size_t N>
bool choice(MapView& m, const std::string& key,
            const std::array<std::pair<const char*, E>, N>& words, E& out) {
  std::string w;
  if (!string(m, key, w)) return false;
  std::string list;
  for (const auto& [name, value] : words) {
    if (w == name) {
      out = value;
      return true;
    }
    list += (list.empty() ? "" : " | ") + std::string(name);
  }
  m.ctx().error(m.node()[key].Mark(),
                "expected one of " + list + " for '" + key_path(m, key) + "', got '" + w + "'");
  return false;
}

// Touchpoint estimation, Ch. 2-3 (docs/touchpoint.md): scheme, friction, Table 2.1 trigger,
// and the parameters of each scheme.
void parse_touchpoint(MapView& t, est::TouchpointParams& p) {
  const auto at = [](const MapView& m, const char* key) {
    return m.has(key) ? m.node()[key].Mark() : m.mark();
  };
  using est::FrictionModel;
  using est::TouchpointScheme;
  choice(t, "scheme",
         std::array<std::pair<const char*, TouchpointScheme>, 4>{
             {{"adaptive", TouchpointScheme::kAdaptive},
              {"backstepping", TouchpointScheme::kBackstepping},
              {"direct", TouchpointScheme::kDirect},
              {"off", TouchpointScheme::kOff}}},
         p.scheme);
  const bool has_min = number(t, "touchpoint_min_m", p.touchpoint_min_m, kTravelM);
  const bool has_max = number(t, "touchpoint_max_m", p.touchpoint_max_m, kTravelM);
  if (!(p.touchpoint_min_m < p.touchpoint_max_m))
    t.ctx().error(at(t, has_max ? "touchpoint_max_m" : "touchpoint_min_m"),
                  "'estimators.touchpoint.touchpoint_min_m' must be below 'touchpoint_max_m'");
  (void)has_min;
  if (number(t, "initial_touchpoint_m", p.initial_touchpoint_m, kTravelM) &&
      (p.initial_touchpoint_m < p.touchpoint_min_m || p.initial_touchpoint_m > p.touchpoint_max_m))
    t.ctx().error(t.node()["initial_touchpoint_m"].Mark(),
                  "'estimators.touchpoint.initial_touchpoint_m' must lie within "
                  "[touchpoint_min_m, touchpoint_max_m]");
  number(t, "velocity_filter_tau_s", p.velocity_filter_tau_s, kTimeConstantS);

  MapView f(t.ctx(), t.take("friction"), "estimators.touchpoint.friction");
  est::FrictionParams& fp = p.friction;
  choice(f, "model",
         std::array<std::pair<const char*, FrictionModel>, 4>{{{"none", FrictionModel::kNone},
                                                               {"coulomb", FrictionModel::kCoulomb},
                                                               {"gkf", FrictionModel::kGkf},
                                                               {"mgkf", FrictionModel::kMgkf}}},
         fp.model);
  number(f, "coulomb_n", fp.coulomb_n, non_negative(1e6));
  number(f, "coulomb_per_load", fp.coulomb_per_load, kRelative);
  number(f, "stiction_n", fp.stiction_n, non_negative(1e6));
  number(f, "stiction_per_load", fp.stiction_per_load, kRelative);
  number(f, "viscous_n_s_per_m", fp.viscous_n_s_per_m, non_negative(1e9));
  number(f, "stribeck_velocity_mps", fp.stribeck_velocity_mps, positive(10.0));
  number(f, "stribeck_exponent", fp.stribeck_exponent, positive(100.0));
  number(f, "static_velocity_mps", fp.static_velocity_mps, non_negative(10.0));
  f.finish();

  MapView g(t.ctx(), t.take("trigger"), "estimators.touchpoint.trigger");
  est::TriggerParams& tr = p.trigger;
  choice(
      g, "mode",
      std::array<std::pair<const char*, est::TriggerMode>, 2>{
          {{"table", est::TriggerMode::kTable}, {"release_slip", est::TriggerMode::kReleaseSlip}}},
      tr.mode);
  number(g, "min_vehicle_speed_mps", tr.min_vehicle_speed_mps, non_negative(100.0));
  number(g, "motor_voltage_min_v", tr.motor_voltage_min_v, kVoltageV);
  number(g, "motor_voltage_max_v", tr.motor_voltage_max_v, kVoltageV);
  if (tr.motor_voltage_min_v > tr.motor_voltage_max_v)
    t.ctx().error(at(g, "motor_voltage_max_v"),
                  "'estimators.touchpoint.trigger.motor_voltage_min_v' must not exceed "
                  "'motor_voltage_max_v'");
  number(g, "ball_velocity_min_mps", tr.ball_velocity_min_mps, closed(-10.0, 10.0));
  number(g, "ball_velocity_max_mps", tr.ball_velocity_max_mps, closed(-10.0, 10.0));
  if (tr.ball_velocity_min_mps > tr.ball_velocity_max_mps)
    t.ctx().error(at(g, "ball_velocity_max_mps"),
                  "'estimators.touchpoint.trigger.ball_velocity_min_mps' must not "
                  "exceed 'ball_velocity_max_mps'");
  number(g, "ball_beyond_nominal_m", tr.ball_beyond_nominal_m, closed(-0.1, 0.1));
  number(g, "max_steering_angle_deg", tr.max_steering_angle_deg, positive(360.0));
  number(g, "slip_min_rpm", tr.slip_min_rpm, closed(-100'000.0, 100'000.0));
  number(g, "slip_max_rpm", tr.slip_max_rpm, closed(-100'000.0, 100'000.0));
  if (!(tr.slip_min_rpm < tr.slip_max_rpm))
    t.ctx().error(at(g, "slip_max_rpm"),
                  "'estimators.touchpoint.trigger.slip_min_rpm' must be below 'slip_max_rpm'");
  number(g, "min_dwell_s", tr.min_dwell_s, kTimeConstantS);
  number(g, "min_release_speed_mps", tr.min_release_speed_mps, non_negative(1.0));
  number(g, "ball_beyond_estimate_m", tr.ball_beyond_estimate_m, closed(-5.0e-3, 5.0e-3));
  g.finish();

  MapView a(t.ctx(), t.take("adaptive"), "estimators.touchpoint.adaptive");
  est::AdaptiveParams& ap = p.adaptive;
  if (number(a, "gamma", ap.gamma, positive()) && !(ap.gamma < 2.0))
    t.ctx().error(a.node()["gamma"].Mark(),
                  "expected 'estimators.touchpoint.adaptive.gamma' in (0, 2) (eq. 2.24)");
  number(a, "tau_rad2_per_nm2", ap.tau, positive(1e6));
  number(a, "min_regressor_rad_per_nm", ap.min_regressor_rad_per_nm, non_negative(1e6));
  number(a, "converged_sd_m", ap.converged_sd_m, kTravelM);
  number(a, "settle_tau_s", ap.settle_tau_s, kTimeConstantS);
  std::uint64_t n = 0;
  if (integer(a, "min_samples", n, 1u << 30)) ap.min_samples = static_cast<std::uint32_t>(n);
  a.finish();

  MapView b(t.ctx(), t.take("backstepping"), "estimators.touchpoint.backstepping");
  est::BacksteppingParams& bp = p.backstepping;
  number(b, "kappa_rad2", bp.kappa, positive(1e6));
  number(b, "initial_covariance_nm2", bp.initial_covariance, positive(1e12));
  number(b, "forgetting", bp.forgetting, kUnitInterval);
  number(b, "converged_sd_m", bp.converged_sd_m, kTravelM);
  if (integer(b, "min_samples", n, 1u << 30)) bp.min_samples = static_cast<std::uint32_t>(n);
  number(b, "reference_filter_tau_s", bp.reference_filter_tau_s, kTimeConstantS);
  number(b, "command_limit_v", bp.command_limit_v, positive(1000.0));
  if (boolean(b, "control", p.control) && p.control && p.scheme != TouchpointScheme::kBackstepping)
    t.ctx().error(b.node()["control"].Mark(),
                  "'estimators.touchpoint.backstepping.control: true' needs "
                  "'estimators.touchpoint.scheme: backstepping'");
  const YAML::Node poly = b.take("cam_poly_m");
  if (poly) {
    bool ok = poly.IsSequence() && poly.size() == 4;
    for (std::size_t i = 0; ok && i < 4; ++i) {
      try {
        bp.cam_poly[i] = poly[i].as<double>();
        ok = std::isfinite(bp.cam_poly[i]);
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok)
      t.ctx().error(poly.Mark(),
                    "expected four finite numbers [h0 (m), h1 (m/rad), h2 (m/rad^2), "
                    "h3 (m/rad^3)] for 'estimators.touchpoint.backstepping.cam_poly_m'");
  }
  b.finish();

  MapView d(t.ctx(), t.take("direct"), "estimators.touchpoint.direct");
  est::DirectParams& dp = p.direct;
  number(d, "window_m", dp.window_m, kTravelM);
  number(d, "baseline_tau_s", dp.baseline_tau_s, kPositiveTimeS);
  number(d, "slip_drop_rpm", dp.slip_drop_rpm, positive(100'000.0));
  number(d, "min_ball_velocity_mps", dp.min_ball_velocity_mps, non_negative(10.0));
  number(d, "min_vehicle_speed_mps", dp.min_vehicle_speed_mps, non_negative(100.0));
  number(d, "detection_lag_s", dp.detection_lag_s, kTimeConstantS);
  number(d, "average_gain", dp.average_gain, kUnitInterval);
  d.finish();
  t.finish();
}

// Friction coefficient and the adaptive table, Ch. 6 (docs/friction.md).
void parse_friction(MapView& f, est::ClutchFrictionParams& p) {
  const auto at = [](const MapView& m, const char* key) {
    return m.node()[key] ? m.node()[key].Mark() : m.mark();
  };
  boolean(f, "enabled", p.enabled);
  est::ClutchGeometry& g = p.direct.geometry;
  number(f, "surfaces", g.surfaces, positive(1000.0));
  number(f, "inner_radius_m", g.inner_radius_m, kRadiusM);
  const bool has_outer = number(f, "outer_radius_m", g.outer_radius_m, kRadiusM);
  if (!(g.inner_radius_m < g.outer_radius_m))
    f.ctx().error(at(f, has_outer ? "outer_radius_m" : "inner_radius_m"),
                  "'estimators.friction.inner_radius_m' must be below 'outer_radius_m' (eq. 6.2)");
  number(f, "min_normal_force_n", p.direct.min_normal_force_n, non_negative(1e7));
  number(f, "min_slip_rpm", p.direct.min_slip_rpm, kSlipRpm);
  number(f, "min_mu", p.direct.min_mu, non_negative(10.0));
  const bool has_max_mu = number(f, "max_mu", p.direct.max_mu, positive(10.0));
  if (!(p.direct.min_mu < p.direct.max_mu))
    f.ctx().error(at(f, has_max_mu ? "max_mu" : "min_mu"),
                  "'estimators.friction.min_mu' must be below 'max_mu'");
  boolean(f, "fuse", p.fuse);
  number(f, "normal_force_sd_floor_n", p.normal_force_sd_floor_n, non_negative(1e7));

  MapView fu(f.ctx(), f.take("fusion"), "estimators.friction.fusion");
  est::TorqueFusionParams& fp = p.fusion;
  number(fu, "min_slip_rpm", fp.min_slip_rpm, kSlipRpm);
  number(fu, "initial_bias_sd_nm", fp.initial_bias_sd_nm, non_negative(100'000.0));
  number(fu, "min_bias_sd_nm", fp.min_bias_sd_nm, non_negative(100'000.0));
  number(fu, "bias_time_constant_samples", fp.bias_time_constant_samples, kSamples);
  number(fu, "shared_error_rel", fp.shared_error_rel, kRelative);
  if (fp.bias_time_constant_samples < 1.0)
    fu.ctx().error(at(fu, "bias_time_constant_samples"),
                   "'estimators.friction.fusion.bias_time_constant_samples' must be at least 1");
  fu.finish();

  MapView t(f.ctx(), f.take("table"), "estimators.friction.table");
  est::AdaptiveTableParams& tp = p.table;
  const YAML::Node nodes = t.take("nodes_rpm");
  if (nodes) {
    bool ok = nodes.IsSequence() && nodes.size() >= 2 && nodes.size() <= est::kMaxTableNodes;
    std::array<double, est::kMaxTableNodes> xs{};
    for (std::size_t i = 0; ok && i < nodes.size(); ++i) {
      try {
        xs[i] = nodes[i].as<double>();
        ok = std::isfinite(xs[i]) && kSlipRpm.contains(xs[i]) && (i == 0 || xs[i] > xs[i - 1]);
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok) {
      t.ctx().error(nodes.Mark(),
                    "expected 2 to 64 strictly increasing numbers in [0, 100000] "
                    "(rpm) for 'estimators.friction.table.nodes_rpm'");
    } else {
      tp.nodes_rpm = xs;
      tp.node_count = nodes.size();
    }
  }
  number(t, "initial_value", tp.initial_value, positive(10.0));
  number(t, "forgetting", tp.forgetting, kUnitInterval);
  if (!(tp.forgetting > 0.0))
    t.ctx().error(at(t, "forgetting"),
                  "expected 'estimators.friction.table.forgetting' in (0, 1] (beta of eq. 6.10)");
  number(t, "initial_information", tp.initial_information, positive(1e12));
  number(t, "floor_information", tp.floor_information, non_negative(1e12));
  number(t, "initial_residual_sd", tp.initial_residual_sd, positive(1000.0));
  number(t, "residual_time_constant_samples", tp.residual_time_constant_samples, kSamples);
  if (tp.residual_time_constant_samples < 1.0)
    t.ctx().error(at(t, "residual_time_constant_samples"),
                  "'estimators.friction.table.residual_time_constant_samples' must be at least 1");
  t.finish();
  f.finish();
}

void parse_estimators(MapView& e, est::PipelineParams& p) {
  MapView speed(e.ctx(), e.take("vehicle_speed"), "estimators.vehicle_speed");
  number(speed, "min_tire_speed_mps", p.speed.min_tire_speed_mps, kSpeedMps);
  number(speed, "wheel_speed_lag_s", p.speed.wheel_speed_lag_s, non_negative(0.2));
  speed.finish();
  MapView cs(e.ctx(), e.take("clutch_state"), "estimators.clutch_state");
  number(cs, "slip_threshold_rpm", p.clutch.slip_threshold_rpm, positive(100'000.0));
  number(cs, "hysteresis_rpm", p.clutch.hysteresis_rpm, kSlipRpm);
  number(cs, "open_below_cam_v", p.clutch.open_below_cam_v, kVoltageV);
  boolean(cs, "open_follows_touchpoint", p.clutch.open_follows_touchpoint);
  number(cs, "open_margin_v", p.clutch.open_margin_v, non_negative(1000.0));
  if (p.clutch.hysteresis_rpm >= p.clutch.slip_threshold_rpm)
    e.ctx().error(cs.mark(),
                  "'estimators.clutch_state.hysteresis_rpm' must be below "
                  "'slip_threshold_rpm'");
  cs.finish();
  MapView c1(e.ctx(), e.take("ctm1"), "estimators.ctm1");
  number(c1, "min_speed_mps", p.ctm1.min_speed_mps, kSpeedMps);
  number(c1, "accel_filter_tau_s", p.ctm1.accel_filter_tau_s, kTimeConstantS);
  number(c1, "max_dt_s", p.ctm1.max_dt_s, kPositiveTimeS);
  c1.finish();

  MapView tq(e.ctx(), e.take("torque"), "estimators.torque");
  std::string model;
  if (string(tq, "model", model)) {
    bool found = false;
    std::string names;
    for (std::size_t i = 0; i < est::kTorqueModelNames.size(); ++i) {
      names += (names.empty() ? "" : " | ") + std::string(est::kTorqueModelNames[i]);
      if (model == est::kTorqueModelNames[i]) {
        p.torque.model = static_cast<est::TorqueModel>(i);
        found = true;
      }
    }
    if (!found)
      e.ctx().error(tq.node()["model"].Mark(), "unknown torque model '" + model +
                                                   "' for 'estimators.torque.model' (expected " +
                                                   names + ")");
  }
  number(tq, "ekf_min_speed_mps", p.torque.ekf_min_speed_mps, kSpeedMps);
  tq.finish();

  MapView ap(e.ctx(), e.take("acceleration_phase"), "estimators.acceleration_phase");
  number(ap, "on_mps2", p.accel.on_mps2, closed(-100.0, 100.0));
  number(ap, "off_mps2", p.accel.off_mps2, closed(-100.0, 100.0));
  number(ap, "filter_tau_s", p.accel.filter_tau_s, kTimeConstantS);
  number(ap, "max_dt_s", p.accel.max_dt_s, kPositiveTimeS);
  if (p.accel.off_mps2 > p.accel.on_mps2)
    e.ctx().error(ap.mark(), "'estimators.acceleration_phase.off_mps2' must not exceed 'on_mps2'");
  ap.finish();

  MapView rc(e.ctx(), e.take("radius_compensation"), "estimators.radius_compensation");
  number(rc, "n_f1_s4_per_m", p.radius_comp.n_f1_s4_per_m, kAny);  // free in sign
  number(rc, "n_f2_s2", p.radius_comp.n_f2_s2, kAny);
  number(rc, "n_f3_m", p.radius_comp.n_f3_m, kAny);
  number(rc, "n_r1_s4_per_m", p.radius_comp.n_r1_s4_per_m, kAny);
  number(rc, "n_r2_s2", p.radius_comp.n_r2_s2, kAny);
  number(rc, "n_r3_m", p.radius_comp.n_r3_m, kAny);
  rc.finish();

  MapView sc(e.ctx(), e.take("slip_compensation"), "estimators.slip_compensation");
  number(sc, "slip_speed_factor", p.slip_comp.slip_speed_factor, non_negative(100.0));
  number(sc, "blend_time_s", p.slip_comp.blend_time_s, kTimeConstantS);
  sc.finish();

  MapView ek(e.ctx(), e.take("ekf_ui"), "estimators.ekf_ui");
  est::EkfUiParams& f = p.ekf;
  choice(ek, "input_model",
         std::array<std::pair<const char*, est::EkfInputModel>, 2>{
             {{"unknown_input", est::EkfInputModel::kUnknownInput},
              {"random_walk", est::EkfInputModel::kRandomWalk}}},
         f.input_model);
  number(ek, "process_sd_w_f_radps", f.process_sd_w_f_radps, kWheelSpeedSdRadps);
  number(ek, "process_sd_w_r_radps", f.process_sd_w_r_radps, kWheelSpeedSdRadps);
  number(ek, "process_sd_v_mps", f.process_sd_v_mps, kSpeedSdMps);
  number(ek, "process_sd_t_f_nm", f.process_sd_t_f_nm, kTorqueSdNm);
  number(ek, "initial_sd_t_f_nm", f.initial_sd_t_f_nm, kTorqueSdNm);
  number(ek, "sd_model_error_rel", f.sd_model_error_rel, kRelative);
  number(ek, "meas_sd_w_f_radps", f.meas_sd_w_f_radps, kWheelSpeedSdRadps);
  number(ek, "meas_sd_v_mps", f.meas_sd_v_mps, kSpeedSdMps);
  number(ek, "initial_sd_w_f_radps", f.initial_sd_w_f_radps, kWheelSpeedSdRadps);
  number(ek, "initial_sd_w_r_radps", f.initial_sd_w_r_radps, kWheelSpeedSdRadps);
  number(ek, "initial_sd_v_mps", f.initial_sd_v_mps, kSpeedSdMps);
  number(ek, "initial_torque_nm", f.initial_torque_nm, closed(-100'000.0, 100'000.0));
  boolean(ek, "init_from_measurement", f.init_from_measurement);
  number(ek, "floor_wheel_radps", f.floor_wheel_radps, kWheelSpeedRadps);
  number(ek, "floor_speed_mps", f.floor_speed_mps, kSpeedMps);
  number(ek, "innovation_gate_sd", f.innovation_gate_sd, positive(1000.0));
  double max_rej = f.max_consecutive_rejections;
  if (number(ek, "max_consecutive_rejections", max_rej, positive())) {
    if (max_rej != std::floor(max_rej) || max_rej > 1e6)
      e.ctx().error(ek.node()["max_consecutive_rejections"].Mark(),
                    "expected a whole number from 1 to 1000000 for "
                    "'estimators.ekf_ui.max_consecutive_rejections'");
    else
      f.max_consecutive_rejections = static_cast<int>(max_rej);
  }
  number(ek, "max_gap_s", f.max_gap_s, kLongTimeS);
  ek.finish();
  MapView tp(e.ctx(), e.take("touchpoint"), "estimators.touchpoint");
  parse_touchpoint(tp, p.touchpoint);
  MapView fr(e.ctx(), e.take("friction"), "estimators.friction");
  parse_friction(fr, p.friction);
  e.finish();
}

// Parameters that several estimators share are configured once (vehicle, tires, tick) and
// copied here into each estimator's Params.
void share_parameters(Config& c) {
  est::PipelineParams& p = c.pipeline;
  est::ekf_ui::ModelParams& m = p.ekf.model;
  m.front_inertia_kgm2 = p.ctm1.front_inertia_kgm2;
  m.front_diff_ratio = p.clutch.front_diff_ratio;
  m.rear_diff_ratio = p.clutch.rear_diff_ratio;
  m.mass_kg = p.speed.mass_kg;
  m.drag_product_kg_per_m = p.speed.drag_product_kg_per_m;
  m.rolling_a = p.speed.rolling_a;
  m.rolling_b_s2_per_m2 = p.speed.rolling_b_s2_per_m2;
  m.gravity_mps2 = p.speed.gravity_mps2;
  m.front_diff_efficiency = p.ctm1.front_diff_efficiency = p.driveline.front_diff_efficiency;
  m.rear_diff_efficiency = p.driveline.rear_diff_efficiency;
  if (p.driveline.rolling_at_wheels) {
    // (4.7) per axle at the static loads, as moments at the wheels; none on the body.
    const double l = p.tire.cg_to_front_axle_m + p.tire.cg_to_rear_axle_m;
    const double weight = p.speed.mass_kg * p.speed.gravity_mps2;
    const double fz_f = weight * p.tire.cg_to_rear_axle_m / l, fz_r = weight - fz_f;
    m.front_rolling_a_n = p.ctm1.front_rolling_a_n = p.speed.rolling_a * fz_f;
    m.front_rolling_b_n_s2_per_m2 = p.ctm1.front_rolling_b_n_s2_per_m2 =
        p.speed.rolling_b_s2_per_m2 * fz_f;
    m.rear_rolling_a_n = p.speed.rolling_a * fz_r;
    m.rear_rolling_b_n_s2_per_m2 = p.speed.rolling_b_s2_per_m2 * fz_r;
    m.rolling_a = m.rolling_b_s2_per_m2 = 0.0;
    p.speed.rolling_a = p.speed.rolling_b_s2_per_m2 = 0.0;
  }
  m.slip_speed_factor = p.slip_comp.slip_speed_factor;
  p.slip_comp.front_diff_ratio = p.clutch.front_diff_ratio;
  p.ekf.sample_time_s = static_cast<double>(c.tick.period_ns) * 1e-9;
}

// Message integrity (docs/configuration.md "Message integrity"): per message a counter and/or
// a checksum, each a DBC signal of the message or bits given by hand.

// A scalar of a list as an integer 0..max (decimal or 0x-hex); false with an error if not.
bool list_integer(const Ctx& ctx, const YAML::Node& n, const std::string& where, std::uint64_t max,
                  std::uint64_t& out) {
  const std::string s = n.IsScalar() ? n.Scalar() : std::string();
  const bool hex = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
  std::uint64_t v = 0;
  const char* first = s.data() + (hex ? 2 : 0);
  const auto r = std::from_chars(first, s.data() + s.size(), v, hex ? 16 : 10);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || v > max) {
    ctx.error(n.Mark(), "expected an integer 0.." + std::to_string(max) + " in '" + where + "'" +
                            (s.empty() ? "" : ", got " + s));
    return false;
  }
  out = v;
  return true;
}

// Bits of a counter or checksum: `signal` of the entry's DBC message, or start_bit, length
// and byte_order by hand. False (with an error) when they cannot be had.
bool integrity_field(MapView& m, const can::DbcMessage* msg, can::SignalLayout& out) {
  if (m.has("signal")) {
    std::string name;
    string(m, "signal", name);
    for (const char* k : {"start_bit", "length", "byte_order"})
      if (m.take(k))
        m.ctx().error(
            m.node()[k].Mark(),
            std::string("'") + k + "' cannot be combined with 'signal': the DBC gives it");
    if (!msg) {
      m.ctx().error(m.node()["signal"].Mark(),
                    "'" + key_path(m, "signal") + "' needs the entry to name a DBC 'message'");
      return false;
    }
    const can::DbcSignal* sig = msg->find_signal(name);
    if (!sig) {
      m.ctx().error(m.node()["signal"].Mark(),
                    "signal '" + name + "' not found in message '" + msg->name + "'");
      return false;
    }
    if (sig->is_multiplexed || sig->is_multiplexor) {
      m.ctx().error(m.node()["signal"].Mark(), "signal '" + name + "' is multiplexed");
      return false;
    }
    out = sig->layout;
    out.factor = 1.0;
    out.offset = 0.0;
    return true;
  }
  std::uint64_t v = 0;
  bool ok = integer(m, "start_bit", v, 8u * can::kFdMaxLen - 1u, true);
  out.start_bit = static_cast<std::uint16_t>(v);
  if (integer(m, "length", v, 16, true) && v >= 1)
    out.length = static_cast<std::uint8_t>(v);
  else
    ok = false;
  return byte_order(m, out.order) && ok;
}

void parse_counter(MapView& m, const can::DbcMessage* msg, can::CounterSpec& c) {
  c.present = integrity_field(m, msg, c.field);
  std::uint64_t v = 1;
  if (integer(m, "step", v, 0xFFFF)) c.step = static_cast<std::uint16_t>(v);
  c.wrap = static_cast<std::uint16_t>(c.field.length >= 16 ? 0xFFFF : (1u << c.field.length) - 1u);
  if (integer(m, "wrap", v, 0xFFFF)) c.wrap = static_cast<std::uint16_t>(v);
  m.finish();
}

// A checksum's start value, final XOR, what enters it besides the covered bytes, and its
// data ID or E2E profile 2 data-ID list (init and xor_out up to `max_value`, data_id up to
// `max_data_id`).
void checksum_parameters(MapView& m, std::uint64_t max_value, std::uint64_t max_data_id,
                         can::ChecksumSpec& k) {
  std::uint64_t v = 0;
  if (integer(m, "init", v, max_value)) k.init = static_cast<std::uint16_t>(v);
  if (integer(m, "xor_out", v, max_value)) k.xor_out = static_cast<std::uint16_t>(v);
  boolean(m, "include_id", k.include_id);
  boolean(m, "include_length", k.include_length);
  if (integer(m, "data_id", v, max_data_id)) {
    k.has_data_id = true;
    k.data_id = static_cast<std::uint16_t>(v);
  }
  const std::string list_where = key_path(m, "data_id_list");
  if (const YAML::Node list = m.take("data_id_list")) {
    if (!list.IsSequence() || list.size() != can::kDataIdListSize) {
      m.ctx().error(list.Mark(), "expected a list of " + std::to_string(can::kDataIdListSize) +
                                     " data IDs (one per counter value) for '" + list_where + "'");
    } else {
      k.data_id_by_counter = true;
      for (std::size_t i = 0; i < can::kDataIdListSize; ++i)
        if (list_integer(m.ctx(), list[i], list_where, 0xFF, v))
          k.data_id_list[i] = static_cast<std::uint8_t>(v);
    }
  }
}

void parse_checksum(MapView& m, const can::DbcMessage* msg, std::uint8_t frame_len,
                    can::ChecksumSpec& k) {
  using can::ChecksumAlgorithm;
  if (!choice(m, "algorithm",
              std::array<std::pair<const char*, ChecksumAlgorithm>, 5>{
                  {{"sum", ChecksumAlgorithm::kSum},
                   {"xor", ChecksumAlgorithm::kXor},
                   {"crc8_sae_j1850", ChecksumAlgorithm::kCrc8SaeJ1850},
                   {"crc8_h2f", ChecksumAlgorithm::kCrc8H2f},
                   {"crc16_ccitt", ChecksumAlgorithm::kCrc16Ccitt}}},
              k.algorithm) &&
      !m.has("algorithm"))
    m.ctx().error(m.mark(), "missing required key '" + key_path(m, "algorithm") + "'");
  const bool field_ok = integrity_field(m, msg, k.field);
  k.init = can::default_init(k.algorithm);
  k.xor_out = can::default_xor_out(k.algorithm);
  checksum_parameters(m, 0xFFFF, 0xFFFF, k);
  std::uint64_t v = 0;
  if (field_ok) k.covered_bytes = can::default_covered_bytes(k.field, frame_len);
  const std::string bytes_where = key_path(m, "bytes");
  if (const YAML::Node bytes = m.take("bytes")) {
    std::uint64_t first = 0, last = 0;
    if (!bytes.IsSequence() || bytes.size() != 2) {
      m.ctx().error(bytes.Mark(), "expected [first, last] payload bytes for '" + bytes_where + "'");
    } else if (list_integer(m.ctx(), bytes[0], bytes_where, can::kFdMaxLen - 1u, first) &&
               list_integer(m.ctx(), bytes[1], bytes_where, can::kFdMaxLen - 1u, last)) {
      if (first > last)
        m.ctx().error(bytes.Mark(),
                      "expected the first byte not after the last in '" + bytes_where + "'");
      k.covered_bytes = 0;
      for (std::uint64_t b = first; b <= last; ++b) k.covered_bytes |= std::uint64_t{1} << b;
    }
  }
  if (!field_ok) k.algorithm = ChecksumAlgorithm::kNone;
  m.finish();
}

// A counter or checksum must not take bits of an input role of the same frame, and the frame
// must have one length.
void check_integrity_roles(const Ctx& ctx, const YAML::Node& entry, const MessageIntegrity& mi,
                           const Config& c) {
  for (std::size_t r = 0; r < est::kRoleCount; ++r) {
    const InputRole& role = c.inputs[r];
    if (!role.configured || role.source.id != mi.id || role.source.extended != mi.extended)
      continue;
    const std::string name(est::kRoleNames[r]);
    if (role.source.frame_len != mi.frame_len) {
      ctx.error(entry.Mark(), "frame " + mi.name + " has " + std::to_string(mi.frame_len) +
                                  " bytes here but " + std::to_string(role.source.frame_len) +
                                  " for input '" + name + "'");
      return;
    }
    const struct {
      bool present;
      const can::SignalLayout& field;
      const char* what;
    } fields[] = {{mi.spec.counter.present, mi.spec.counter.field, "counter"},
                  {mi.spec.checksum.algorithm != can::ChecksumAlgorithm::kNone,
                   mi.spec.checksum.field, "checksum"}};
    for (const auto& f : fields) {
      if (!f.present) continue;
      for (unsigned bit = 0; bit < 8u * mi.frame_len; ++bit) {
        if (can::covers_bit(f.field, bit) && can::covers_bit(role.source.layout, bit)) {
          ctx.error(entry[f.what].Mark(), std::string("the ") + f.what + " of " + mi.name +
                                              " overlaps input '" + name + "' at bit " +
                                              std::to_string(bit));
          break;
        }
      }
    }
  }
}

void parse_integrity(const Ctx& ctx, const YAML::Node& node, const std::vector<LoadedDbc>& dbcs,
                     Config& c) {
  if (!node) return;
  if (!node.IsSequence()) {
    ctx.error(node.Mark(), "expected 'integrity' as a list of messages");
    return;
  }
  std::size_t i = 0;
  for (const YAML::Node& item : node) {
    MapView e(ctx, item, "integrity[" + std::to_string(i++) + "]");
    if (!item.IsMap()) continue;
    MessageIntegrity mi;
    mi.line = ctx.line_in_file(item.Mark()) + 1;
    const can::DbcMessage* msg = nullptr;
    if (e.has("message")) {
      std::string dbc_name;
      string(e, "dbc", dbc_name);
      string(e, "message", mi.name, true);
      for (const char* k : {"id", "extended", "dlc"})
        if (e.take(k))
          ctx.error(item[k].Mark(),
                    std::string("'") + k + "' cannot be combined with 'message': the DBC gives it");
      msg = find_message(ctx, dbcs, item["message"], dbc_name, mi.name);
      if (!msg || !receivable(ctx, item["message"], *msg)) continue;
      mi.id = msg->id;
      mi.extended = msg->extended;
      mi.frame_len = msg->length;
    } else {
      std::uint64_t v = 0;
      if (!integer(e, "id", v, can::kEffMask, true)) continue;
      mi.id = static_cast<std::uint32_t>(v);
      mi.name = item["id"].Scalar();
      boolean(e, "extended", mi.extended);
      if (!mi.extended && mi.id > can::kSffMask) {
        ctx.error(item["id"].Mark(), "identifier above 0x7FF needs 'extended: true'");
        continue;
      }
      if (integer(e, "dlc", v, can::kFdMaxLen)) mi.frame_len = static_cast<std::uint8_t>(v);
    }
    const bool has_counter = e.has("counter");
    const bool has_checksum = e.has("checksum");
    MapView cn(ctx, e.take("counter"), e.where() + ".counter");
    if (has_counter) parse_counter(cn, msg, mi.spec.counter);
    MapView ck(ctx, e.take("checksum"), e.where() + ".checksum");
    if (has_checksum) parse_checksum(ck, msg, mi.frame_len, mi.spec.checksum);
    e.finish();
    if (!has_counter && !has_checksum) {
      ctx.error(item.Mark(), "'" + e.where() + "' needs a 'counter', a 'checksum' or both");
      continue;
    }
    if (!mi.spec.any()) continue;  // the field's own error says why
    if (const char* why = can::integrity_error(mi.spec, mi.frame_len)) {
      // At the part the reason concerns: the counter's when it names the counter.
      const bool about_counter = std::string(why).find("counter") != std::string::npos &&
                                 std::string(why).find("data-ID") == std::string::npos;
      const YAML::Node at = about_counter && has_counter ? item["counter"]
                            : has_checksum               ? item["checksum"]
                                                         : item;
      ctx.error(at.Mark(), "'" + e.where() + "' of " + mi.name + ": " + why + " (" +
                               std::to_string(mi.frame_len) + " bytes)");
      continue;
    }
    const auto twice = std::find_if(c.integrity.begin(), c.integrity.end(), [&](const auto& o) {
      return o.id == mi.id && o.extended == mi.extended;
    });
    if (twice != c.integrity.end()) {
      ctx.error(item.Mark(), "frame " + mi.name +
                                 " is listed twice in 'integrity' (first at line " +
                                 std::to_string(twice->line) + ")");
      continue;
    }
    check_integrity_roles(ctx, item, mi, c);
    c.integrity.push_back(std::move(mi));
  }
}

void parse_tick(MapView& t, const std::vector<LoadedDbc>& dbcs, TickConfig& tick) {
  double ms = 10.0;
  if (number(t, "period_ms", ms, kTickPeriodMs)) tick.period_ns = ms_to_ns(ms);
  double gap = 5.0;
  if (number(t, "max_gap_s", gap, kLongTimeS)) tick.max_gap_ns = ms_to_ns(gap * 1e3);
  double tmo = 0.0;
  if (number(t, "trigger_timeout_ms", tmo, kFramePeriodMs)) tick.trigger_timeout_ns = ms_to_ns(tmo);
  const YAML::Node trig = t.take("trigger");
  if (trig) {
    MapView tr(t.ctx(), trig, "tick.trigger");
    std::string msg;
    std::uint64_t id = 0;
    const bool by_name = string(tr, "message", msg);
    const bool by_id = integer(tr, "id", id, can::kEffMask);
    bool ext = false;
    boolean(tr, "extended", ext);
    tr.finish();
    if (by_name == by_id) {
      t.ctx().error(trig.Mark(), "'tick.trigger' needs exactly one of 'message' or 'id'");
    } else if (by_name) {
      const can::DbcMessage* m = find_message(t.ctx(), dbcs, trig["message"], "", msg);
      if (m && receivable(t.ctx(), trig["message"], *m)) {
        tick.triggered = true;
        tick.trigger_id = m->id;
        tick.trigger_extended = m->extended;
      }
    } else {
      if (!ext && id > can::kSffMask) {
        t.ctx().error(trig["id"].Mark(), "identifier above 0x7FF needs 'extended: true'");
      } else {
        tick.triggered = true;
        tick.trigger_id = static_cast<std::uint32_t>(id);
        tick.trigger_extended = ext;
      }
    }
  }
  t.finish();
}

// TCESTD_INTEGRITY's identifier (sent with message integrity): outside the estimate frames,
// not the command's, not a frame the configuration reads.
void check_integrity_id(MapView& o, Config& c) {
  c.outputs.integrity = !c.integrity.empty();
  if (o.has("dbc")) return;  // the integrator's DBC places the quantities
  c.outputs.integrity_id = c.outputs.base_id + kOutputFrameCount + 1;
  const bool given = o.has("integrity_id");
  std::uint64_t id = 0;
  if (integer(o, "integrity_id", id, c.outputs.extended ? can::kEffMask : can::kSffMask))
    c.outputs.integrity_id = static_cast<std::uint32_t>(id);
  if (!c.outputs.integrity) return;
  const YAML::Mark at = given ? o.node()["integrity_id"].Mark() : o.mark();
  const std::uint32_t iid = c.outputs.integrity_id;
  const std::string what =
      "'outputs.integrity_id' (default base_id + " + std::to_string(kOutputFrameCount + 1) + ")";
  if (!c.outputs.extended && iid > can::kSffMask) {
    o.ctx().error(at, what + " must fit in 11 bits, or set 'extended: true'");
    return;
  }
  if (iid >= c.outputs.base_id && iid < c.outputs.base_id + kOutputFrameCount)
    o.ctx().error(at, what + " lies inside the estimate frames");
  else if (c.outputs.command && iid == c.outputs.command_id)
    o.ctx().error(at, what + " is the identifier of TCESTD_COMMAND");
  for (std::size_t r = 0; r < est::kRoleCount; ++r) {
    const InputRole& in = c.inputs[r];
    if (in.configured && in.source.extended == c.outputs.extended && in.source.id == iid) {
      o.ctx().error(
          at, what + " collides with the frame of input '" + std::string(est::kRoleNames[r]) + "'");
      return;
    }
  }
  for (const MessageIntegrity& m : c.integrity)
    if (m.extended == c.outputs.extended && m.id == iid)
      o.ctx().error(at, what + " collides with the checked message " + m.name);
}

// Names of tcestd's own output frames, for `outputs.messages` without `outputs.dbc`.
constexpr const char* kOwnOutputMessages[] = {
    "TCESTD_TORQUE", "TCESTD_SPEED",    "TCESTD_CLUTCH",  "TCESTD_HEALTH",
    "TCESTD_BUS",    "TCESTD_FRICTION", "TCESTD_COMMAND", "TCESTD_INTEGRITY"};

// A period in ms as a whole number of ticks (>= 1); false with an error otherwise.
bool ticks_of(const Ctx& ctx, const YAML::Mark& at, const std::string& what, double ms,
              std::int64_t tick_ns, std::int64_t& out) {
  const std::int64_t ns = ms_to_ns(ms);
  if (ns <= 0 || ns % tick_ns != 0) {
    ctx.error(at, "expected " + what + " as a whole number of ticks (tick.period_ms " +
                      format_bound(static_cast<double>(tick_ns) * 1e-6) + "), got " +
                      format_bound(ms) + " ms");
    return false;
  }
  out = ns / tick_ns;
  return true;
}

// A field the output writes (counter, checksum) must not take a mapped signal's bits.
void check_output_field(const Ctx& ctx, const YAML::Node& at, const OutputMessage& om,
                        const can::SignalLayout& field, const char* what) {
  for (const OutputSignalMap& m : om.signals)
    for (unsigned bit = 0; bit < 8u * om.message.length; ++bit)
      if (can::covers_bit(field, bit) && can::covers_bit(m.signal.layout, bit)) {
        ctx.error(at.Mark(), std::string("the ") + what + " of " + om.message.name +
                                 " overlaps signal '" + m.signal.name + "' at bit " +
                                 std::to_string(bit));
        return;
      }
}

// `outputs.messages`: per message its period and mode and, on the integrator's DBC
// (`outputs.dbc`), the quantity of each signal and the counter and checksum tcestd writes.
void parse_output_messages(MapView& o, const std::vector<LoadedDbc>& dbcs, Config& c) {
  const Ctx& ctx = o.ctx();
  OutputConfig& out = c.outputs;
  const bool mapped = o.has("dbc");
  if (mapped) {
    string(o, "dbc", out.mapped_dbc, true);
    if (std::none_of(dbcs.begin(), dbcs.end(),
                     [&](const LoadedDbc& d) { return d.name == out.mapped_dbc; }))
      ctx.error(o.node()["dbc"].Mark(),
                "DBC file '" + out.mapped_dbc + "' of 'outputs.dbc' is not in the 'dbc' list");
    // The DBC's messages give the identifiers: tcestd's own are not used (a base file may
    // still name them).
    o.take("integrity_id");
  }
  const YAML::Node list = o.take("messages");
  if (mapped && (!list || !list.IsSequence() || list.size() == 0)) {
    ctx.error(list ? list.Mark() : o.mark(),
              "'outputs.dbc' needs 'outputs.messages': a list of the DBC's messages to send");
    return;
  }
  if (!list) return;
  if (!list.IsSequence()) {
    ctx.error(list.Mark(), "expected 'outputs.messages' as a list of messages");
    return;
  }
  const std::int64_t tick_ns = c.tick.period_ns;
  std::size_t i = 0;
  for (const YAML::Node& item : list) {
    MapView e(ctx, item, "outputs.messages[" + std::to_string(i++) + "]");
    if (!item.IsMap()) continue;
    OutputMessage om;
    om.file = ctx.file_of(item.Mark());
    om.line = ctx.line_in_file(item.Mark()) + 1;
    om.column = item.Mark().column + 1;
    std::string name;
    if (!string(e, "message", name, true)) continue;
    const can::DbcMessage* msg = nullptr;
    if (mapped) {
      msg = find_message(ctx, dbcs, item["message"], out.mapped_dbc, name);
      if (!msg || !receivable(ctx, item["message"], *msg)) continue;
      om.message = *msg;
      if (msg->length > can::kClassicMaxLen && !c.can_fd)
        ctx.error(item["message"].Mark(), "message " + name + " has " +
                                              std::to_string(msg->length) +
                                              " bytes: sending it needs 'can.fd: true'");
    } else if (std::find_if(std::begin(kOwnOutputMessages), std::end(kOwnOutputMessages),
                            [&](const char* n) { return name == n; }) ==
               std::end(kOwnOutputMessages)) {
      std::string names;
      for (const char* n : kOwnOutputMessages) names += std::string(names.empty() ? "" : ", ") + n;
      ctx.error(item["message"].Mark(), "message '" + name + "' is not one of tcestd's own (" +
                                            names +
                                            "); name the integrator's DBC with "
                                            "'outputs.dbc' to send its messages");
      continue;
    } else {
      om.message.name = name;
      if ((name == "TCESTD_COMMAND" && !out.command) ||
          (name == "TCESTD_INTEGRITY" && !out.integrity))
        ctx.error(item["message"].Mark(),
                  "message " + name + " is not sent by this configuration (" +
                      (name == "TCESTD_COMMAND" ? "control mode is off" : "no 'integrity' list") +
                      ")");
    }
    // The period: given, else the DBC's GenMsgCycleTime, else every tick.
    double ms = 0.0;
    const bool has_period = e.has("period_ms");
    if (number(e, "period_ms", ms, kFramePeriodMs)) {
      ticks_of(ctx, item["period_ms"].Mark(), "'" + e.where() + ".period_ms'", ms, tick_ns,
               om.period_ticks);
    } else if (!has_period && msg && msg->cycle_time_ms > 0) {
      ticks_of(ctx, item["message"].Mark(),
               "the GenMsgCycleTime of " + name + " (or set 'period_ms')", msg->cycle_time_ms,
               tick_ns, om.period_ticks);
    }
    boolean(e, "on_change", om.on_change);
    // On change without a period: at least once a second.
    if (om.on_change && !has_period && !(msg && msg->cycle_time_ms > 0))
      om.period_ticks = std::max<std::int64_t>(1, 1'000'000'000 / tick_ns);

    if (e.has("min_interval_ms")) {
      if (!om.on_change)
        ctx.error(item["min_interval_ms"].Mark(),
                  "'" + e.where() + ".min_interval_ms' needs 'on_change: true'");
      if (number(e, "min_interval_ms", ms, kFramePeriodMs))
        ticks_of(ctx, item["min_interval_ms"].Mark(), "'" + e.where() + ".min_interval_ms'", ms,
                 tick_ns, om.min_interval_ticks);
    }
    // On change, the period is the heartbeat: never shorter than the minimum interval, or
    // the message would go out more often than that interval allows.
    if (om.on_change && om.period_ticks < om.min_interval_ticks) {
      if (has_period)
        ctx.error(item["period_ms"].Mark(),
                  "'" + e.where() +
                      ".period_ms' (the heartbeat of a message sent on change) "
                      "must not be below its 'min_interval_ms'");
      else
        om.period_ticks = om.min_interval_ticks;
    }
    om.period_ms = static_cast<double>(om.period_ticks * tick_ns) * 1e-6;
    if (!mapped) {
      for (const char* k : {"signals", "counter", "checksum"})
        if (e.take(k))
          ctx.error(item[k].Mark(), std::string("'") + k +
                                        "' needs 'outputs.dbc': tcestd's own frames have a "
                                        "fixed layout with no free bits");
    } else {
      const YAML::Node sigs = e.take("signals");
      if (!sigs || !sigs.IsMap() || sigs.size() == 0) {
        ctx.error(sigs ? sigs.Mark() : item.Mark(),
                  "expected '" + e.where() +
                      ".signals' as a mapping of the message's signals "
                      "to quantities (TcTorqueFront, TcTorqueFront.valid, ...)");
      } else {
        for (const auto& kv : sigs) {
          const std::string sname = kv.first.Scalar();
          const can::DbcSignal* sig = msg->find_signal(sname);
          if (!sig) {
            std::string have;
            for (const can::DbcSignal& s2 : msg->signals)
              have += (have.empty() ? "" : ", ") + s2.name;
            ctx.error(kv.first.Mark(), "signal '" + sname + "' not found in message '" + name +
                                           "' (it has " + have + ")");
            continue;
          }
          if (sig->is_multiplexed || sig->is_multiplexor) {
            ctx.error(kv.first.Mark(), "signal '" + sname + "' is multiplexed");
            continue;
          }
          if (!kv.second.IsScalar() || kv.second.Scalar().empty()) {
            ctx.error(kv.second.Mark(), "expected a quantity name for signal '" + sname + "'");
            continue;
          }
          OutputSignalMap m;
          m.quantity = kv.second.Scalar();
          constexpr std::string_view kValid = ".valid";
          if (m.quantity.size() > kValid.size() &&
              m.quantity.compare(m.quantity.size() - kValid.size(), kValid.size(), kValid) == 0) {
            m.validity = true;
            m.quantity.resize(m.quantity.size() - kValid.size());
          }
          m.signal = *sig;
          m.file = ctx.file_of(kv.second.Mark());
          m.line = ctx.line_in_file(kv.second.Mark()) + 1;
          m.column = kv.second.Mark().column + 1;
          om.signals.push_back(std::move(m));
        }
      }
      const bool has_counter = e.has("counter"), has_checksum = e.has("checksum");
      MapView cn(ctx, e.take("counter"), e.where() + ".counter");
      if (has_counter) parse_counter(cn, msg, om.integrity.counter);
      MapView ck(ctx, e.take("checksum"), e.where() + ".checksum");
      if (has_checksum) parse_checksum(ck, msg, msg->length, om.integrity.checksum);
      if (om.integrity.any()) {
        if (const char* why = can::integrity_error(om.integrity, msg->length))
          ctx.error((has_checksum ? item["checksum"] : item["counter"]).Mark(),
                    "'" + e.where() + "' of " + name + ": " + why + " (" +
                        std::to_string(msg->length) + " bytes)");
        if (om.integrity.counter.present)
          check_output_field(ctx, item["counter"], om, om.integrity.counter.field, "counter");
        if (om.integrity.checksum.algorithm != can::ChecksumAlgorithm::kNone)
          check_output_field(ctx, item["checksum"], om, om.integrity.checksum.field, "checksum");
      }
    }
    e.finish();
    auto& into = mapped ? out.mapped : out.own_schedule;
    const auto twice = std::find_if(into.begin(), into.end(), [&](const OutputMessage& m) {
      return m.message.name == om.message.name ||
             (mapped && m.message.id == om.message.id && m.message.extended == om.message.extended);
    });
    if (twice != into.end()) {
      ctx.error(item.Mark(), "message " + name +
                                 " is listed twice in 'outputs.messages' (first at "
                                 "line " +
                                 std::to_string(twice->line) + ")");
      continue;
    }
    if (mapped) {
      for (std::size_t r = 0; r < est::kRoleCount; ++r) {
        const InputRole& in = c.inputs[r];
        if (in.configured && in.source.extended == om.message.extended &&
            in.source.id == om.message.id)
          ctx.error(item["message"].Mark(), "output message " + name +
                                                " collides with the frame of input '" +
                                                std::string(est::kRoleNames[r]) + "'");
      }
      for (const MessageIntegrity& m : c.integrity)
        if (m.extended == om.message.extended && m.id == om.message.id)
          ctx.error(item["message"].Mark(),
                    "output message " + name + " collides with the checked message " + m.name);
    }
    into.push_back(std::move(om));
  }
}

// `outputs.protection`: the checksum (and counter wrap) of tcestd's protected frames
// (config/protected_layout.hpp). False, with an error, when it cannot be used.
bool parse_protection(MapView& p, can::ChecksumSpec& k, std::uint16_t& wrap) {
  using can::ChecksumAlgorithm;
  const bool chose = choice(p, "algorithm",
                            std::array<std::pair<const char*, ChecksumAlgorithm>, 4>{
                                {{"sum", ChecksumAlgorithm::kSum},
                                 {"xor", ChecksumAlgorithm::kXor},
                                 {"crc8_sae_j1850", ChecksumAlgorithm::kCrc8SaeJ1850},
                                 {"crc8_h2f", ChecksumAlgorithm::kCrc8H2f}}},
                            k.algorithm);
  if (!chose && !p.has("algorithm"))
    p.ctx().error(p.mark(), "missing required key '" + key_path(p, "algorithm") +
                                "' (sum, xor, crc8_sae_j1850, crc8_h2f: the protected frames "
                                "have 8 bits for it)");
  k.field = can::SignalLayout{56, 8};
  k.covered_bytes = 0x7F;  // bytes 0-6
  k.init = can::default_init(k.algorithm);
  k.xor_out = can::default_xor_out(k.algorithm);
  checksum_parameters(p, 0xFF, 0xFFFF - 7, k);  // frame k adds k to the data ID
  std::uint64_t v = 0;
  wrap = 15;
  if (integer(p, "wrap", v, 15)) {
    if (v == 0)
      p.ctx().error(p.node()["wrap"].Mark(),
                    "expected a counter wrap of 1..15 for '" + key_path(p, "wrap") + "'");
    else
      wrap = static_cast<std::uint16_t>(v);
  }
  p.finish();
  return chose;
}

// The protected frames as messages of `outputs.mapped`: tcestd's own identifiers, every
// signal carrying the quantity it is named after, the counter and the checksum sealed in,
// periods and modes from `outputs.messages` by name.
void protect_own_frames(const Ctx& ctx, const YAML::Mark& at, const can::ChecksumSpec& k,
                        std::uint16_t wrap, Config& c) {
  OutputConfig& out = c.outputs;
  const can::DbcDatabase& layout = protected_layout();
  for (std::size_t i = 0; i < layout.messages.size(); ++i) {
    const bool command = i == kOutputFrameCount, integrity = i == kOutputFrameCount + 1;
    if ((command && !out.command) || (integrity && !out.integrity)) continue;
    OutputMessage om;
    om.message = layout.messages[i];
    om.message.id = command     ? out.command_id
                    : integrity ? out.integrity_id
                                : out.base_id + static_cast<std::uint32_t>(i);
    om.message.extended = out.extended;
    om.file = ctx.file_of(at);
    om.line = ctx.line_in_file(at) + 1;
    om.column = at.column + 1;
    for (const can::DbcSignal& sig : om.message.signals) {
      if (sig.name == kFrameCounterSignal) {
        om.integrity.counter = {true, sig.layout, 1, wrap};
        om.integrity.counter.field.factor = 1.0;
      } else if (sig.name == kFrameCrcSignal) {
        om.integrity.checksum = k;
        if (k.has_data_id)
          om.integrity.checksum.data_id = static_cast<std::uint16_t>(k.data_id + i);
      } else {
        OutputSignalMap m;
        m.quantity = sig.name;
        m.signal = sig;
        m.file = om.file;
        m.line = om.line;
        m.column = om.column;
        om.signals.push_back(std::move(m));
      }
    }
    om.period_ms = out.tick_period_ms;
    for (const OutputMessage& s : out.own_schedule)
      if (s.message.name == om.message.name) {
        om.period_ticks = s.period_ticks;
        om.period_ms = s.period_ms;
        om.on_change = s.on_change;
        om.min_interval_ticks = s.min_interval_ticks;
      }
    if (const char* why = can::integrity_error(om.integrity, om.message.length)) {
      ctx.error(at, std::string("'outputs.protection': ") + why);
      return;
    }
    out.mapped.push_back(std::move(om));
  }
  out.mapped_dbc = "tcestd's protected layout";
  out.own_schedule.clear();
}

void parse_outputs(MapView& o, const std::vector<LoadedDbc>& dbcs, Config& c) {
  if (const YAML::Node n = o.take("interface"))
    interface_name(o.ctx(), n, "outputs.interface", c.outputs.interface);
  std::uint64_t id = c.outputs.base_id;
  boolean(o, "extended", c.outputs.extended);
  if (integer(o, "base_id", id, can::kEffMask)) {
    constexpr std::uint64_t last = kOutputFrameCount - 1;
    if ((!c.outputs.extended && id + last > can::kSffMask) || id + last > can::kEffMask)
      o.ctx().error(o.node()["base_id"].Mark(),
                    c.outputs.extended
                        ? "'outputs.base_id' + " + std::to_string(last) + " must fit in 29 bits"
                        : "'outputs.base_id' + " + std::to_string(last) +
                              " must fit in 11 bits, or set 'extended: true'");
    c.outputs.base_id = static_cast<std::uint32_t>(id);
  }
  c.outputs.command_id = c.outputs.base_id + kOutputFrameCount;
  const bool has_command_id = o.has("command_id");
  if (integer(o, "command_id", id, c.outputs.extended ? can::kEffMask : can::kSffMask))
    c.outputs.command_id = static_cast<std::uint32_t>(id);
  const bool control = c.pipeline.touchpoint.control;
  c.outputs.command = control;
  const YAML::Mark command_mark = has_command_id ? o.node()["command_id"].Mark() : o.mark();
  check_integrity_id(o, c);
  c.outputs.tick_period_ms = static_cast<double>(c.tick.period_ns) * 1e-6;
  c.outputs.file = o.ctx().file_of(o.mark());
  c.outputs.line = o.node() ? o.ctx().line_in_file(o.mark()) + 1 : 0;
  c.outputs.column = o.node() ? o.mark().column + 1 : 0;
  parse_output_messages(o, dbcs, c);
  boolean(o, "listen_only", c.outputs.listen_only);
  number(o, "bitrate", c.outputs.bitrate_bps, closed(5'000.0, 1'000'000.0));
  number(o, "data_bitrate", c.outputs.data_bitrate_bps, closed(5'000.0, 15'000'000.0));
  // A load above the limit is refused at the first of the keys that set it (a layer may give
  // only one of them), else at `outputs`.
  for (const char* k :
       {"bitrate", "data_bitrate", "bus_load_limit_percent", "messages", "protection"})
    if (o.has(k)) {
      const YAML::Mark at = o.node()[k].Mark();
      c.outputs.file = o.ctx().file_of(at);
      c.outputs.line = o.ctx().line_in_file(at) + 1;
      c.outputs.column = at.column + 1;
      break;
    }
  if (o.has("data_bitrate") && c.outputs.data_bitrate_bps > 0.0 &&
      c.outputs.data_bitrate_bps < c.outputs.bitrate_bps)
    o.ctx().error(o.node()["data_bitrate"].Mark(),
                  "expected 'outputs.data_bitrate' not below 'outputs.bitrate'");
  number(o, "bus_load_limit_percent", c.outputs.bus_load_limit_percent, positive(100.0));
  const bool has_protection = o.has("protection");
  const YAML::Mark protection_at = has_protection ? o.node()["protection"].Mark() : o.mark();
  can::ChecksumSpec protection;
  std::uint16_t protection_wrap = 15;
  MapView pv(o.ctx(), o.take("protection"), "outputs.protection");
  bool protect = has_protection && parse_protection(pv, protection, protection_wrap);
  if (has_protection && o.has("dbc")) {
    o.ctx().error(protection_at,
                  "'outputs.protection' protects tcestd's own frames; with "
                  "'outputs.dbc' give each message its counter and checksum");
    protect = false;
  }
  o.finish();
  const bool own = c.outputs.mapped.empty();  // else the DBC's identifiers, checked per message
  // The first input whose frame an output identifier would collide with, for each check.
  std::size_t block_role = est::kRoleCount, command_role = est::kRoleCount;
  for (std::size_t r = 0; r < est::kRoleCount; ++r) {
    const InputRole& in = c.inputs[r];
    if (!own || !in.configured || in.source.extended != c.outputs.extended) continue;
    if (block_role == est::kRoleCount && in.source.id >= c.outputs.base_id &&
        in.source.id <= c.outputs.base_id + (kOutputFrameCount - 1))
      block_role = r;
    if (command_role == est::kRoleCount && in.source.id == c.outputs.command_id) command_role = r;
  }
  if (control) {
    // Control mode publishes TCESTD_COMMAND; it needs what the law reads (docs/touchpoint.md).
    for (Role need : {Role::kMotorVoltage, Role::kCamPosition, Role::kClutchPositionRequest})
      if (!c.inputs[static_cast<std::size_t>(need)].configured)
        o.ctx().error(o.mark(),
                      "control mode ('estimators.touchpoint.backstepping.control') "
                      "needs input '" +
                          std::string(est::kRoleNames[static_cast<std::size_t>(need)]) + "'");
    if (own && !c.outputs.extended && c.outputs.command_id > can::kSffMask)
      o.ctx().error(command_mark, "'outputs.command_id' (default base_id + " +
                                      std::to_string(kOutputFrameCount) +
                                      ") must fit in 11 bits, or set 'extended: true'");
    if (own && c.outputs.command_id >= c.outputs.base_id &&
        c.outputs.command_id < c.outputs.base_id + kOutputFrameCount)
      o.ctx().error(command_mark,
                    "'outputs.command_id' lies inside the estimate frames "
                    "'outputs.base_id'..+" +
                        std::to_string(kOutputFrameCount - 1));
    if (command_role < est::kRoleCount)
      o.ctx().error(command_mark, "'outputs.command_id' collides with the frame of input '" +
                                      std::string(est::kRoleNames[command_role]) + "'");
  }
  if (block_role < est::kRoleCount)
    o.ctx().error(o.mark(), "output frames 'outputs.base_id'..+" +
                                std::to_string(kOutputFrameCount - 1) +
                                " collide with the frame of input '" +
                                std::string(est::kRoleNames[block_role]) + "'");
  if (protect) protect_own_frames(o.ctx(), protection_at, protection, protection_wrap, c);
}

void parse_live(MapView& l, LiveConfig& live) {
  boolean(l, "lock_memory", live.lock_memory);
  std::uint64_t prio = 0;
  if (integer(l, "realtime_priority", prio, 99)) live.realtime_priority = static_cast<int>(prio);
  boolean(l, "restart_bus_off", live.restart_bus_off);
  number(l, "state_save_period_s", live.state_save_period_s, kLongTimeS);
  std::uint64_t rx = 0;
  if (integer(l, "rx_buffer_bytes", rx, 256u << 20))
    live.rx_buffer_bytes = static_cast<std::uint32_t>(rx);
  l.finish();
}

}  // namespace

LoadResult load_config_text(const std::string& text, const std::string& path,
                            const LoadOptions& options) {
  LoadResult res;
  res.config.path = path;
  Ctx ctx{path, &res.errors};
  res.errors.reserve(1);
  if (text.size() > kMaxConfigBytes) {
    ctx.error(YAML::Mark::null_mark(), "is " + std::to_string(text.size()) + " bytes, above the " +
                                           format_byte_limit(kMaxConfigBytes) +
                                           " limit for a configuration file");
    return res;
  }
  try {
    LayeredDocument doc = read_layers(text, path, ctx);
    res.config.layers = std::move(doc.layers);
    const YAML::Node root = doc.root;
    if (!root.IsDefined()) return res;
    Config& c = res.config;
    MapView top(ctx, root, "configuration");
    bool strict_key = false;
    boolean(top, "strict_dbc", strict_key);
    c.strict_dbc = options.strict_dbc || strict_key;
    const std::vector<LoadedDbc> dbcs = load_dbcs(ctx, top.take("dbc"), c.strict_dbc);

    MapView can_view(ctx, top.take("can"), "can");
    const YAML::Node ifs = can_view.take("interfaces");
    if (ifs && ifs.IsSequence() && ifs.size() > 0) {
      std::vector<YAML::Mark> marks;  // of c.interfaces, for the second of a pair
      std::size_t i = 0;
      for (const auto& n : ifs) {
        std::string name;
        const std::string where = "can.interfaces[" + std::to_string(i++) + "]";
        if (!interface_name(ctx, n, where, name)) continue;
        const auto first = std::find(c.interfaces.begin(), c.interfaces.end(), name);
        if (first != c.interfaces.end()) {
          const YAML::Mark& m = marks[static_cast<std::size_t>(first - c.interfaces.begin())];
          ctx.error(n.Mark(), "interface '" + name + "' is listed twice in 'can.interfaces' " +
                                  "(first at line " + std::to_string(ctx.line_in_file(m) + 1) +
                                  ", column " + std::to_string(m.column + 1) + ")");
          continue;
        }
        c.interfaces.push_back(name);
        marks.push_back(n.Mark());
      }
    } else {
      ctx.error(ifs ? ifs.Mark() : can_view.mark(),
                "expected 'can.interfaces' as a non-empty list of interface names");
    }
    boolean(can_view, "fd", c.can_fd);
    can_view.finish();

    MapView tick(ctx, top.take("tick"), "tick");
    parse_tick(tick, dbcs, c.tick);

    const YAML::Node inputs = top.take("inputs");
    if (!inputs || !inputs.IsMap()) {
      ctx.error(inputs ? inputs.Mark() : root.Mark(), "expected an 'inputs' mapping of roles");
    } else {
      MapView iv(ctx, inputs, "inputs");
      for (std::size_t r = 0; r < est::kRoleCount; ++r) {
        const std::string name(est::kRoleNames[r]);
        const YAML::Node n = iv.take(name);
        const auto role = static_cast<Role>(r);
        if (!n) {
          if (role_required(role))
            ctx.error(inputs.Mark(), "missing required input '" + name + "'");
          continue;
        }
        int key_line = n.Mark().line + 1;
        for (const auto& kv : inputs)
          if (kv.first.IsScalar() && kv.first.Scalar() == name) key_line = kv.first.Mark().line + 1;
        parse_role(ctx, n, key_line, role, dbcs, c.inputs[r]);
        if (role_required(role) && n.IsScalar() && n.Scalar() == "absent")
          ctx.error(n.Mark(), "input '" + name + "' is required and cannot be absent");
      }
      iv.finish();
    }
    check_overlaps(ctx, c);
    parse_integrity(ctx, top.take("integrity"), dbcs, c);

    MapView vehicle(ctx, top.take("vehicle"), "vehicle");
    parse_vehicle(vehicle, c);
    MapView tires(ctx, top.take("tires"), "tires");
    parse_tires(tires, c.pipeline);
    MapView actuator(ctx, top.take("actuator"), "actuator");
    parse_actuator(actuator, c.actuator);
    MapView estimators(ctx, top.take("estimators"), "estimators");
    parse_estimators(estimators, c.pipeline);
    MapView outputs(ctx, top.take("outputs"), "outputs");
    parse_outputs(outputs, dbcs, c);
    MapView live(ctx, top.take("live"), "live");
    parse_live(live, c.live);
    top.finish();

    for (std::size_t r = 0; r < est::kRoleCount; ++r)
      if (c.inputs[r].configured) c.pipeline.configured_inputs |= 1u << r;
    sort_dbc_problems(ctx, dbcs, res);
    for (const LoadedDbc& d : dbcs) {
      if (!d.failed) c.dbcs.push_back(d.db);
      c.dbc_paths.push_back(d.path);
    }
    share_parameters(c);
    // The touchpoint stage works on the actuator and the tick of this configuration.
    est::TouchpointParams& tpp = c.pipeline.touchpoint;
    tpp.actuator = c.actuator;
    tpp.period_s = static_cast<double>(c.tick.period_ns) * 1e-9;
    if (!std::isfinite(tpp.initial_touchpoint_m) && tpp.touchpoint_min_m < tpp.touchpoint_max_m &&
        (c.actuator.nominal_touchpoint_m < tpp.touchpoint_min_m ||
         c.actuator.nominal_touchpoint_m > tpp.touchpoint_max_m))
      ctx.error(actuator.mark(),
                "'actuator.nominal_touchpoint_m' lies outside "
                "[estimators.touchpoint.touchpoint_min_m, touchpoint_max_m]; "
                "widen the bounds or set 'initial_touchpoint_m'");
  } catch (const YAML::Exception& e) {
    // yaml-cpp throws on shapes the walk above did not anticipate; report, never crash.
    ctx.error(e.mark, std::string("unexpected structure: ") + e.what());
  } catch (const std::exception& e) {
    // std::bad_alloc above all (a document of many nodes): an error, and the partial
    // configuration is never used because errors is not empty.
    try {
      res.errors.push_back({path, 0, 0, std::string("cannot load the configuration: ") + e.what()});
    } catch (...) {
      // The slot reserved at the start takes an empty error without allocating: ok() stays
      // false.
      if (res.errors.empty()) res.errors.emplace_back();
    }
  }
  return res;
}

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

std::vector<std::string> dbc_warning_summary(const Config& c) {
  std::vector<std::string> lines;
  for (const DbcFileWarnings& w : c.dbc_warnings) {
    if (w.warnings.empty()) continue;
    lines.push_back(w.name + ": " + std::to_string(w.warnings.size()) + " DBC warning" +
                    (w.warnings.size() == 1 ? "" : "s") + " (check-config lists them)");
  }
  return lines;
}

LoadResult load_config(const std::string& path, const LoadOptions& options) {
  const FileText file = read_regular_file(path, kMaxConfigBytes);
  if (!file.ok()) {
    using Outcome = FileText::Outcome;
    const bool system_reason =
        file.outcome == Outcome::kCannotOpen || file.outcome == Outcome::kCannotRead;
    LoadResult res;
    res.config.path = path;
    res.errors.push_back({path, 0, 0,
                          system_reason ? "cannot read configuration: " + file.why
                                        : file.why + (file.outcome == Outcome::kTooLarge
                                                          ? " for a configuration file"
                                                          : std::string())});
    return res;
  }
  return load_config_text(file.text, path, options);
}

}  // namespace tcestd::config
