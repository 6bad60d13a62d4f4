#include "sections.hpp"
#include "tcestd/can/frame.hpp"

namespace tcestd::config::detail {

namespace {

using est::Role;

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

}  // namespace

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

}  // namespace tcestd::config::detail
