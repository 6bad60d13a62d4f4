// Message integrity (docs/configuration.md "Message integrity"): per message a counter and/or
// a checksum, each a DBC signal of the message or bits given by hand.
#include <algorithm>
#include <charconv>

#include "sections.hpp"
#include "tcestd/can/frame.hpp"

namespace tcestd::config::detail {

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace tcestd::config::detail
