#include "sections.hpp"
#include "tcestd/config/protected_layout.hpp"

namespace tcestd::config::detail {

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

}  // namespace tcestd::config::detail
