// The `inputs` section (docs/configuration.md "Input roles"): per role a DBC signal or a layout
// given by hand, its unit, period and timeout; two roles of one frame must agree on it.
#include <cstdio>

#include "dbc_sources.hpp"
#include "readers.hpp"
#include "sections.hpp"
#include "tcestd/can/frame.hpp"
#include "tcestd/config/units.hpp"

namespace tcestd::config::detail {
namespace {

using est::Role;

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

// What a role's keys say of its timing besides the layout; a DBC's GenMsgCycleTime gives the
// period unless `period_ms` does.
struct RoleTiming {
  double period_ms = 0.0;
  bool have_period = false;
  double timeout_ms = 0.0;
  bool have_timeout = false;
  // A wheel speed some vehicles report as a linear speed (km/h at the ECU's own radius).
  double speed_radius_m = 0.0;
  bool have_speed_radius = false;
};

// The layout of a role named by `message` and `signal` of a DBC. False when the role cannot
// be read further (the error says why).
bool layout_from_dbc(const Ctx& ctx, const YAML::Node& node, MapView& m,
                     const std::vector<LoadedDbc>& dbcs, SignalSource& s, RoleTiming& t) {
  bool ok = true;
  std::string dbc_name;
  string(m, "dbc", dbc_name);
  ok &= string(m, "message", s.message, true);
  ok &= string(m, "signal", s.signal, true);
  for (const char* k : {"id", "extended", "dlc", "start_bit", "length", "byte_order", "signed",
                        "factor", "offset", "min", "max"})
    if (m.take(k))
      ctx.error(node[k].Mark(), std::string("'") + k +
                                    "' cannot be combined with message/signal: the DBC gives it");
  if (!ok) return false;
  const can::DbcMessage* msg = find_message(ctx, dbcs, node["message"], dbc_name, s.message);
  if (!msg || !receivable(ctx, node["message"], *msg)) return false;
  const can::DbcSignal* sig = msg->find_signal(s.signal);
  if (!sig) {
    std::string names;
    for (std::size_t i = 0; i < msg->signals.size() && i < 8; ++i)
      names += (i ? ", " : "") + msg->signals[i].name;
    if (msg->signals.size() > 8) names += ", ...";
    ctx.error(node["signal"].Mark(), "signal '" + s.signal + "' not found in message '" +
                                         s.message + "' (it has: " + names + ")");
    return false;
  }
  if (sig->is_multiplexed || sig->is_multiplexor) {
    ctx.error(node["signal"].Mark(),
              "signal '" + s.signal + "' is multiplexed; multiplexed signals are not supported");
    return false;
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
    t.period_ms = msg->cycle_time_ms;
    t.have_period = true;
  }
  return true;
}

// The layout of a role given by hand: id, dlc, start_bit, length, byte order, sign, scale and
// range. False when a part is missing or wrong (the error says which).
bool layout_by_hand(const Ctx& ctx, const YAML::Node& node, MapView& m, const std::string& name,
                    SignalSource& s) {
  bool ok = true;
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
  return ok;
}

// The keys every role may have, whatever gives its layout; then the role's keys are complete.
void read_unit_and_timing(MapView& m, SignalSource& s, RoleTiming& t) {
  std::string unit;
  if (string(m, "unit", unit)) s.unit = unit;
  if (number(m, "period_ms", t.period_ms, kFramePeriodMs)) t.have_period = true;
  t.have_timeout = number(m, "timeout_ms", t.timeout_ms, kFramePeriodMs);
  t.have_speed_radius = number(m, "speed_radius_m", t.speed_radius_m, kRadiusM);
  m.finish();
}

// False, with an error, when neither the keys nor the DBC give the role a period.
bool period_given(const Ctx& ctx, const YAML::Node& node, const MapView& m, const std::string& name,
                  bool by_dbc, const RoleTiming& t) {
  if (!t.have_period && m.node()["period_ms"].IsDefined() == false) {
    ctx.error(node.Mark(), "missing 'inputs." + name + ".period_ms'" +
                               (by_dbc ? " (the DBC gives no GenMsgCycleTime for this message)"
                                       : std::string()));
    return false;
  }
  return true;
}

// The period and the timeout in nanoseconds; false, with an error, for a timeout below the
// period.
bool set_period(const Ctx& ctx, const YAML::Node& node, const std::string& name,
                const RoleTiming& t, SignalSource& s) {
  s.period_ns = ms_to_ns(t.period_ms);
  // Default timeout: ten periods, as opendbc's message validity does.
  s.timeout_ns = t.have_timeout ? ms_to_ns(t.timeout_ms) : 10 * s.period_ns;
  if (s.timeout_ns < s.period_ns) {
    ctx.error(node["timeout_ms"].Mark(),
              "'inputs." + name + ".timeout_ms' must not be shorter than its period");
    return false;
  }
  return true;
}

// The scale and offset from the role's unit to SI, a linear wheel speed through its radius;
// false, with an error, for a unit that is unknown or not of the role's dimension.
bool set_si_conversion(const Ctx& ctx, const YAML::Node& node, const MapView& m, Role role,
                       const std::string& name, const RoleTiming& t, SignalSource& s) {
  const Dimension dim = role_dimension(role);
  const auto conv = lookup_unit(s.unit);
  const YAML::Mark unit_mark = m.node()["unit"] ? m.node()["unit"].Mark() : node.Mark();
  if (!conv) {
    ctx.error(unit_mark, "unknown unit '" + s.unit + "' for input '" + name + "' (expected " +
                             std::string(dimension_name(dim)) + ")");
    return false;
  }
  const bool linear_wheel_speed =
      dim == Dimension::kAngularVelocity && conv->dimension == Dimension::kSpeed;
  if (linear_wheel_speed && !t.have_speed_radius) {
    ctx.error(unit_mark, "input '" + name + "' is a linear speed (" + s.unit +
                             "): give 'speed_radius_m', the radius it was computed with");
    return false;
  }
  if (conv->dimension != dim && !linear_wheel_speed) {
    ctx.error(unit_mark, "unit '" + s.unit + "' of input '" + name + "' is not " +
                             std::string(dimension_name(dim)));
    return false;
  }
  if (t.have_speed_radius && !linear_wheel_speed) {
    ctx.error(m.node()["speed_radius_m"].Mark(),
              "'speed_radius_m' applies only to a wheel speed given as a linear speed");
    return false;
  }
  s.speed_radius_m = linear_wheel_speed ? t.speed_radius_m : 0.0;
  s.si_scale = conv->scale / (linear_wheel_speed ? t.speed_radius_m : 1.0);
  s.si_offset = conv->offset / (linear_wheel_speed ? t.speed_radius_m : 1.0);
  return true;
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
  RoleTiming t;
  const bool by_dbc = m.has("message") || m.has("signal");
  bool ok = true;
  if (by_dbc) {
    if (!layout_from_dbc(ctx, node, m, dbcs, s, t)) return;
  } else {
    ok = layout_by_hand(ctx, node, m, name, s);
  }
  read_unit_and_timing(m, s, t);
  ok &= period_given(ctx, node, m, name, by_dbc, t);
  if (!ok || !t.have_period) return;
  if (!set_period(ctx, node, name, t, s)) return;
  if (set_si_conversion(ctx, node, m, role, name, t, s)) out.configured = true;
}

// The position of a 1-based line of the document, for the files of its layers.
YAML::Mark line_mark(int line) {
  YAML::Mark m;
  m.line = line - 1;
  return m;
}

// Two roles in one frame must not share bits, and must agree on the frame's length.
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

}  // namespace

void parse_inputs(const Ctx& ctx, const YAML::Node& root, const YAML::Node& inputs,
                  const std::vector<LoadedDbc>& dbcs, Config& c) {
  if (!inputs || !inputs.IsMap()) {
    ctx.error(inputs ? inputs.Mark() : root.Mark(), "expected an 'inputs' mapping of roles");
  } else {
    MapView iv(ctx, inputs, "inputs");
    for (std::size_t r = 0; r < est::kRoleCount; ++r) {
      const std::string name(est::kRoleNames[r]);
      const YAML::Node n = iv.take(name);
      const auto role = static_cast<Role>(r);
      if (!n) {
        if (role_required(role)) ctx.error(inputs.Mark(), "missing required input '" + name + "'");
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
}

}  // namespace tcestd::config::detail
