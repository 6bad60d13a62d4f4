#include <algorithm>
#include <iterator>
#include <string_view>

#include "sections.hpp"
#include "tcestd/can/frame.hpp"

namespace tcestd::config::detail {

namespace {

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

}  // namespace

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

}  // namespace tcestd::config::detail
