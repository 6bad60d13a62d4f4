#include "tcestd/daemon/output_frames.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "tcestd/can/signal_codec.hpp"

namespace tcestd::daemon {
namespace {

using est::Outputs;
namespace valid = est::valid;

/// What a signal of the integrator's DBC must carry for a quantity (docs/outputs.md,
/// "Outputs on the integrator's DBC").
enum class NeedKind : std::uint8_t {
  kValue,    ///< a physical value: [lo, hi] representable, a step of at most `step`
  kBits,     ///< a bit field of `bits` bits: an unsigned integer, factor 1, offset 0
  kRolling,  ///< a rolling counter: unsigned, factor 1, offset 0, 1 to 8 bits (taken modulo)
  kCount,    ///< a saturating count: unsigned, factor 1, offset 0, any width (saturates)
};

struct Need {
  NeedKind kind = NeedKind::kValue;
  double lo = 0.0, hi = 0.0, step = 0.0;
  unsigned bits = 0;
};

constexpr Need value(double lo, double hi, double step) {
  return {NeedKind::kValue, lo, hi, step, 0};
}
constexpr Need bits(unsigned n) {
  return {NeedKind::kBits, 0, 0, 0, n};
}
constexpr Need kRollingNeed{NeedKind::kRolling, 0, 0, 0, 0};
constexpr Need kCountNeed{NeedKind::kCount, 0, 0, 0, 0};

struct OutputSignal {
  const char* name;
  std::uint8_t frame;  ///< index into the output frames
  can::SignalLayout layout;
  const char* unit;
  double (*get)(const Outputs&, const HealthCounters&);
  std::uint16_t valid_mask;  ///< 0: always valid (bit fields, counters)
  bool has_na;               ///< reserves the not-available raw value
  const char* comment;
  Need need;  ///< what an integrator's signal must carry for it
};

constexpr can::SignalLayout intel(std::uint16_t start, std::uint8_t len, bool is_signed,
                                  double factor, double offset = 0.0) {
  return can::SignalLayout{start, len, can::ByteOrder::kIntel, is_signed, factor, offset};
}

// Signal table in frame order. Layout changes are a compatibility break for consumers: keep
// existing positions and add new signals in free bits.
const OutputSignal kSignals[] = {
    {"TcTorqueFront", 0, intel(0, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_f_nm; }, valid::kFrontTorque, true,
     "Front propeller-shaft (clutch) torque T_f", value(-4000, 4000, 1.0)},
    {"TcTorqueFrontSd", 0, intel(16, 16, false, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_f_sd_nm; }, valid::kFrontTorque, true,
     "Standard deviation of T_f (not available from CTM-1)", value(0, 1000, 1.0)},
    {"TcTorqueRear", 0, intel(32, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_r_nm; }, valid::kRearTorque, true,
     "Rear propeller-shaft torque T_to - T_f", value(-4000, 4000, 1.0)},
    {"TcTorqueTransOut", 0, intel(48, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_to_nm; }, valid::kRearTorque, true,
     "Transmission output torque T_to", value(-4000, 4000, 1.0)},
    {"TcVehicleSpeed", 1, intel(0, 16, false, 0.01), "m/s",
     [](const Outputs& o, const HealthCounters&) { return o.v_mps; }, valid::kVehicleSpeed, true,
     "Vehicle speed from the tire force balance (4.11)", value(0, 70, 0.02)},
    {"TcRadiusFront", 1, intel(16, 16, false, 1e-5), "m",
     [](const Outputs& o, const HealthCounters&) { return o.r_ef_m; }, valid::kTireRadius, true,
     "Effective front tire radius", value(0.2, 0.6, 1e-4)},
    {"TcRadiusRear", 1, intel(32, 16, false, 1e-5), "m",
     [](const Outputs& o, const HealthCounters&) { return o.r_er_m; }, valid::kTireRadius, true,
     "Effective rear tire radius", value(0.2, 0.6, 1e-4)},
    {"TcSlipSpeed", 1, intel(48, 16, true, 0.1), "rpm",
     [](const Outputs& o, const HealthCounters&) { return o.slip_rpm; }, valid::kSlipSpeed, true,
     "Propeller-shaft slip speed rear minus front (4.20)", value(-1000, 1000, 1.0)},
    {"TcTouchpoint", 2, intel(0, 16, false, 0.001), "mm",
     [](const Outputs& o, const HealthCounters&) { return o.x_ct_m * 1e3; }, valid::kTouchpoint,
     true, "Clutch touchpoint x_ct", value(0, 10, 0.002)},
    {"TcTouchpointOffset", 2, intel(16, 16, true, 0.001), "mm",
     [](const Outputs& o, const HealthCounters&) { return o.x_0_m * 1e3; }, valid::kTouchpoint,
     true, "Touchpoint variation x_0", value(-5, 5, 0.002)},
    {"TcFrictionCoeff", 2, intel(32, 16, false, 1e-5), "",
     [](const Outputs& o, const HealthCounters&) { return o.mu_c; }, valid::kMuDirect, true,
     "Clutch friction coefficient (6.3)", value(0, 1, 1e-3)},
    {"TcClutchState", 2, intel(48, 4, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.clutch_state); }, 0, false,
     "0 unknown, 1 open, 2 overtaken, 3 slip", bits(2)},
    {"TcTouchpointFlags", 2, intel(52, 8, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.tp_flags); }, 0, false,
     "Touchpoint: 1 estimating, 2 held, 4 converged, 8 at bound, 16 inputs rejected, "
     "32 prior (not converged yet: TcTouchpoint is the prior)",
     bits(6)},
    {"TcValidBits", 3, intel(0, 16, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.valid_bits); }, 0, false,
     "Validity bit per estimate (docs/outputs.md)", bits(12)},
    {"TcStatusBits", 3, intel(16, 16, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.status_bits); }, 0, false,
     "Estimator status bits (docs/outputs.md)", bits(15)},
    {"TcStaleInputs", 3, intel(32, 16, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.stale_inputs & 0xFFFFu); }, 0,
     false, "Bit per input role configured but not valid", bits(16)},
    {"TcTickCounter", 3, intel(48, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.tick_counter); }, 0, false,
     "Rolling tick counter", kRollingNeed},
    {"TcBadInputFrames", 3, intel(56, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.bad_input_frames); }, 0, false,
     "Input frames rejected (wrong length or out of range), saturating at 255", kCountNeed},
    // BUS (base_id + 4): live health of the interfaces and the loop; zero in replay.
    {"TcBusState", 4, intel(0, 4, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.bus_state); }, 0, false,
     "0 error-active, 1 warning, 2 passive, 3 bus-off, 4 stopped, 5 down, 6 absent", bits(3)},
    {"TcLearnedState", 4, intel(4, 4, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) {
       return double(h.learned) + (h.learned_save_failed ? 4.0 : 0.0);
     },
     0, false,
     "0 none, 1 restored, 2 defaulted, 3 corrupt file kept aside; +4 while the last save failed",
     bits(3)},
    {"TcBusEvents", 4, intel(8, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.bus_events); }, 0, false,
     "Bus-off, interface down or removed events, saturating at 255", kCountNeed},
    {"TcRxDrops", 4, intel(16, 16, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.rx_drops); }, 0, false,
     "Received frames dropped (socket queue and controller), saturating", kCountNeed},
    {"TcTxDrops", 4, intel(32, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.tx_drops); }, 0, false,
     "Output frames dropped (transmit queue full or bus away), saturating at 255", kCountNeed},
    {"TcLatencyMax", 4, intel(40, 8, false, 20.0), "us",
     [](const Outputs&, const HealthCounters& h) { return double(h.latency_max_ns) * 1e-3; }, 0,
     false, "Tick latency, maximum over the last second's ticks (docs/live.md), saturating",
     value(0, 5000, 20.0)},
    {"TcOverruns", 4, intel(48, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.overruns); }, 0, false,
     "Tick periods missed by the loop, saturating at 255", kCountNeed},
    {"TcLatencyP99", 4, intel(56, 8, false, 20.0), "us",
     [](const Outputs&, const HealthCounters& h) { return double(h.latency_p99_ns) * 1e-3; }, 0,
     false, "Tick latency, 99th percentile over the last second's ticks, saturating",
     value(0, 5000, 20.0)},
    // FRICTION (base_id + 5): the adaptive table of Ch. 6 (docs/friction.md).
    {"TcMuTable", 5, intel(0, 16, false, 1e-5), "",
     [](const Outputs& o, const HealthCounters&) { return o.mu_table; }, valid::kMuTable, true,
     "Table friction coefficient at the current slip speed (6.5)", value(0, 1, 1e-3)},
    {"TcMuTableSd", 5, intel(16, 16, false, 1e-6), "",
     [](const Outputs& o, const HealthCounters&) { return o.mu_table_sd; }, valid::kMuTable, true,
     "Standard deviation of TcMuTable from the table's information matrix", value(0, 0.5, 1e-4)},
    {"TcTorqueTable", 5, intel(32, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_c_table_nm; }, valid::kTableTorque,
     true, "Clutch torque n_c mu_table F_N R_ceff (6.1)", value(-4000, 4000, 1.0)},
    {"TcTorqueFused", 5, intel(48, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_c_fused_nm; }, valid::kFusedTorque,
     true, "TcTorqueFront and TcTorqueTable combined by their variances", value(-4000, 4000, 1.0)},
    // COMMAND (outputs.command_id, control mode only): the backstepping law's voltage (3.16).
    {"TcCmdVoltage", 6, intel(0, 16, true, 0.001), "V",
     [](const Outputs& o, const HealthCounters&) { return o.command_v; }, 0, true,
     "Motor voltage command for the next period; not available when refused", value(-30, 30, 0.01)},
    {"TcCmdFlags", 6, intel(16, 8, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.command_flags); }, 0, false,
     "1 issued, 2 saturated, 4 refused: actuator inputs stale, 8 refused: no fresh position "
     "request, 16 refused: not finite, 32 the estimate adapted",
     bits(6)},
    {"TcCmdCounter", 6, intel(24, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.tick_counter); }, 0, false,
     "Rolling tick counter, as TcTickCounter", kRollingNeed},
    {"TcCmdRequest", 6, intel(32, 16, false, 0.001), "mm",
     [](const Outputs& o, const HealthCounters&) { return o.command_request_m * 1e3; }, 0, true,
     "Clutch position request tracked (ball position x_b)", value(0, 10, 0.002)},
    {"TcCmdTouchpoint", 6, intel(48, 16, false, 0.001), "mm",
     [](const Outputs& o, const HealthCounters&) { return o.x_ct_m * 1e3; }, valid::kTouchpoint,
     true, "Touchpoint x_ct of the estimate the law uses", value(0, 10, 0.002)},
    // INTEGRITY (outputs.integrity_id, with message integrity only): docs/outputs.md.
    {"TcIntegrityFaults", 7, intel(0, 24, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.integrity_faults); }, 0, false,
     "Bit per input role whose message refused its last frame (counter or checksum)", bits(24)},
    {"TcIntegrityFailures", 7, intel(24, 16, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.integrity_failures); }, 0, false,
     "Frames refused for checksum, counter value or length, saturating", kCountNeed},
    {"TcCounterRepeats", 7, intel(40, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.counter_repeats); }, 0, false,
     "Frames refused for a repeated counter (a frozen sender), saturating at 255", kCountNeed},
    {"TcCounterJumps", 7, intel(48, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.counter_jumps); }, 0, false,
     "Counter jumps (frames lost before an accepted one), saturating at 255", kCountNeed},
    {"TcLostFrames", 7, intel(56, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.lost_frames); }, 0, false,
     "Frames missing by the counters, saturating at 255", kCountNeed},
};

/// Identifier offset of each frame from base_id.
constexpr std::uint32_t kFrameIdOffset[kOutputFrameCount] = {0, 1, 2, 3, 4, 5};

constexpr const char* kMessageNames[kOwnOutputFrames] = {
    "TCESTD_TORQUE", "TCESTD_SPEED",    "TCESTD_CLUTCH",  "TCESTD_HEALTH",
    "TCESTD_BUS",    "TCESTD_FRICTION", "TCESTD_COMMAND", "TCESTD_INTEGRITY"};

// std::nearbyint in the default rounding mode, inline: below 2^51 in magnitude, adding and
// subtracting 1.5 * 2^52 rounds to the nearest integer, ties to even. Larger values are left
// as they are: they saturate every output signal (at most 32 bits, encoder_of) either way.
double round_to_even(double q) {
  constexpr double kShifter = 6755399441055744.0;      // 1.5 * 2^52
  if (!(std::fabs(q) < 2251799813685248.0)) return q;  // 2^51
  return (q + kShifter) - kShifter;  // not folded to q: IEEE arithmetic (no -ffast-math)
}

std::uint64_t na_raw(const can::SignalLayout& l) {
  const std::uint64_t all = l.length >= 64 ? ~0ull : ((1ull << l.length) - 1);
  return l.is_signed ? (1ull << (l.length - 1)) : all;
}

const OutputSignal* find_quantity(const std::string& name, std::size_t* index = nullptr) {
  for (std::size_t i = 0; i < std::size(kSignals); ++i)
    if (name == kSignals[i].name) {
      if (index) *index = i;
      return &kSignals[i];
    }
  return nullptr;
}

// The not-available raw value of an integrator's signal: the raw value its DBC describes as
// not available (VAL_ "not available", "SNA", "invalid", "n/a", any case), else all ones
// (unsigned) or the most negative value (signed), as tcestd's own frames use.
std::uint64_t mapped_na(const can::DbcSignal& s) {
  for (const auto& [raw, text] : s.value_descriptions) {
    std::string t;
    for (char ch : text) t += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (t.find("not available") != std::string::npos || t == "sna" ||
        t.find("invalid") != std::string::npos || t == "n/a" || t == "na") {
      const std::uint64_t mask = s.layout.length >= 64 ? ~0ull : ((1ull << s.layout.length) - 1);
      return static_cast<std::uint64_t>(raw) & mask;
    }
  }
  return na_raw(s.layout);
}

std::string need_text(const Need& n) {
  char buf[160];
  switch (n.kind) {
    case NeedKind::kValue:
      std::snprintf(buf, sizeof buf, "%g..%g in steps of at most %g", n.lo, n.hi, n.step);
      return buf;
    case NeedKind::kBits:
      return "an unsigned integer of at least " + std::to_string(n.bits) +
             " bits with factor 1 and offset 0";
    case NeedKind::kRolling:
      return "an unsigned integer of 1 to 8 bits with factor 1 and offset 0 (a rolling counter)";
    case NeedKind::kCount:
      return "an unsigned integer with factor 1 and offset 0 (a saturating count)";
  }
  return {};
}

// Why `sig` cannot carry the quantity (empty when it can).
std::string cannot_carry(const OutputSignal& q, bool validity, const can::DbcSignal& sig) {
  const can::SignalLayout& l = sig.layout;
  if (l.value_type != can::ValueType::kInteger) return "a float signal (expected an integer)";
  const bool plain = !l.is_signed && l.factor == 1.0 && l.offset == 0.0;
  if (validity)
    return plain ? std::string()
                 : "expected an unsigned integer with factor 1 and offset 0 "
                   "for a validity (0 or 1)";
  const Need& n = q.need;
  switch (n.kind) {
    case NeedKind::kBits:
      return plain && l.length >= n.bits ? std::string() : "expected " + need_text(n);
    case NeedKind::kRolling:
      return plain && l.length <= 8 ? std::string() : "expected " + need_text(n);
    case NeedKind::kCount:
      return plain ? std::string() : "expected " + need_text(n);
    case NeedKind::kValue:
      break;
  }
  // The raw range less the not-available value where it is an end of the range.
  const double span = std::ldexp(1.0, l.length);
  double rlo = l.is_signed ? -span / 2 : 0.0, rhi = l.is_signed ? span / 2 - 1 : span - 1;
  if (q.has_na) {
    const std::uint64_t na = mapped_na(sig);
    const double na_signed =
        l.is_signed && l.length < 64 && (na >> (l.length - 1)) ? double(na) - span : double(na);
    if (na_signed == rlo) rlo += 1;
    if (na_signed == rhi) rhi -= 1;
  }
  const double a = rlo * l.factor + l.offset, b = rhi * l.factor + l.offset;
  const double lo = std::min(a, b), hi = std::max(a, b);
  const double tol = 1e-9 * std::max(1.0, std::max(std::fabs(n.lo), std::fabs(n.hi)));
  char buf[200];
  if (lo > n.lo + tol || hi < n.hi - tol) {
    std::snprintf(buf, sizeof buf, "carries %g..%g, expected at least %g..%g %s", lo, hi, n.lo,
                  n.hi, q.unit);
    return buf;
  }
  if (std::fabs(l.factor) > n.step * (1 + 1e-9)) {
    std::snprintf(buf, sizeof buf, "has a step of %g, expected at most %g %s", std::fabs(l.factor),
                  n.step, q.unit);
    return buf;
  }
  return {};
}

// How tcestd fills a counter or checksum field, as the DBC comment of its signal.
std::string seal_comment(const can::IntegritySpec& s, bool counter) {
  char buf[320];
  if (counter) {
    std::snprintf(buf, sizeof buf,
                  "Rolling counter written by tcestd: 0 in the first frame, +%u per frame "
                  "modulo %u",
                  unsigned{s.counter.step}, unsigned{s.counter.wrap} + 1u);
    return buf;
  }
  const can::ChecksumSpec& k = s.checksum;
  int first = -1, last = -1;
  for (int b = 0; b < 64; ++b)
    if (k.covered_bytes >> b & 1u) {
      if (first < 0) first = b;
      last = b;
    }
  std::string data_id;
  if (k.has_data_id)
    data_id += ", data ID 0x" + [&] {
      char h[8];
      std::snprintf(h, sizeof h, "%X", unsigned{k.data_id});
      return std::string(h);
    }() + " first (low byte first)";
  if (k.data_id_by_counter) data_id += ", the data-ID list's entry of the counter last";
  std::snprintf(buf, sizeof buf,
                "%s written by tcestd over payload bytes %d-%d%s%s%s, init 0x%X, xor-out 0x%X",
                can::checksum_algorithm_name(k.algorithm), first, last,
                k.include_id ? ", the identifier (low byte first)" : "",
                k.include_length ? ", the length" : "", data_id.c_str(), unsigned{k.init},
                unsigned{k.xor_out});
  return buf;
}

}  // namespace

std::vector<config::ConfigError> OutputFrames::check(const config::OutputConfig& c) {
  std::vector<config::ConfigError> errors;
  if (c.mapped.size() > kMaxOutputFrames) {
    const config::OutputMessage& m = c.mapped[kMaxOutputFrames];
    errors.push_back(
        {m.file, m.line, m.column,
         "more than " + std::to_string(kMaxOutputFrames) + " messages in 'outputs.messages'"});
  }
  for (const config::OutputMessage& m : c.mapped)
    for (const config::OutputSignalMap& sm : m.signals) {
      const OutputSignal* q = find_quantity(sm.quantity);
      if (!q) {
        std::string names;
        for (const OutputSignal& k : kSignals)
          names += std::string(names.empty() ? "" : ", ") + k.name;
        errors.push_back({sm.file, sm.line, sm.column,
                          "unknown quantity '" + sm.quantity + "' for signal " + sm.signal.name +
                              " (expected one of " + names + ", or one of them with .valid)"});
        continue;
      }
      if (sm.validity && q->valid_mask == 0 && !q->has_na) {
        errors.push_back({sm.file, sm.line, sm.column,
                          "quantity '" + sm.quantity + "' is always valid: it has no '.valid'"});
        continue;
      }
      const std::string why = cannot_carry(*q, sm.validity, sm.signal);
      if (!why.empty())
        errors.push_back({sm.file, sm.line, sm.column,
                          "signal " + m.message.name + "." + sm.signal.name + " cannot carry '" +
                              sm.quantity + (sm.validity ? ".valid" : "") + "': " + why});
    }
  return errors;
}

OutputFrames::OutputFrames(const config::OutputConfig& c) {
  for (const OutputSignal& s : kSignals) encoders_.push_back(encoder_of(s.layout));
  slot_.fill(-1);
  if (!c.mapped.empty()) {
    if (!check(c).empty()) throw std::invalid_argument("output mapping refused by check()");
    brs_ = c.data_bitrate_bps > 0.0;
    db_.version = "tcestd outputs on " + c.mapped_dbc;
    db_.nodes = {"TCESTD"};
    for (const config::OutputMessage& m : c.mapped) {
      // The message as the DBC declares it, every signal included (a signal no quantity is
      // placed in is sent as raw 0), with the configured period.
      can::DbcMessage msg = m.message;
      msg.transmitter = "TCESTD";
      msg.cycle_time_ms = static_cast<int>(std::lround(m.period_ms));
      // The counter and checksum say in their comments how tcestd fills them, so that a
      // receiver can check them from the printed DBC alone.
      for (can::DbcSignal& sig : msg.signals) {
        for (const std::string& r : sig.receivers)
          if (std::find(db_.nodes.begin(), db_.nodes.end(), r) == db_.nodes.end() &&
              r != "Vector__XXX")
            db_.nodes.push_back(r);
        const auto is = [&](const can::SignalLayout& f) {
          return f.start_bit == sig.layout.start_bit && f.length == sig.layout.length &&
                 f.order == sig.layout.order;
        };
        if (m.integrity.counter.present && is(m.integrity.counter.field))
          sig.comment = seal_comment(m.integrity, true);
        else if (m.integrity.checksum.algorithm != can::ChecksumAlgorithm::kNone &&
                 is(m.integrity.checksum.field))
          sig.comment = seal_comment(m.integrity, false);
      }
      const auto frame = static_cast<std::uint8_t>(db_.messages.size());
      for (const config::OutputSignalMap& sm : m.signals) {
        std::size_t index = 0;
        const OutputSignal* q = find_quantity(sm.quantity, &index);
        MappedSignal ms;
        ms.quantity = static_cast<std::uint16_t>(index);
        ms.frame = frame;
        ms.validity = sm.validity;
        ms.has_na = !sm.validity && q->has_na;
        ms.na = mapped_na(sm.signal);
        ms.layout = sm.signal.layout;
        mapped_.push_back(ms);
      }
      db_.messages.push_back(std::move(msg));
    }
    return;
  }
  db_.version = "tcestd output frames";
  db_.nodes = {"TCESTD"};
  for (std::size_t k = 0; k < kOwnOutputFrames; ++k) {
    const bool command = k == kOutputFrameCount, integrity = k == kOutputFrameCount + 1;
    if ((command && !c.command) || (integrity && !c.integrity)) continue;
    slot_[k] = static_cast<int>(db_.messages.size());
    can::DbcMessage m;
    m.id = command ? c.command_id : integrity ? c.integrity_id : c.base_id + kFrameIdOffset[k];
    m.extended = c.extended;
    m.name = kMessageNames[k];
    m.length = 8;
    m.transmitter = "TCESTD";
    m.cycle_time_ms = 10;
    for (const config::OutputMessage& o : c.own_schedule)
      if (o.message.name == m.name) m.cycle_time_ms = static_cast<int>(std::lround(o.period_ms));
    for (const OutputSignal& s : kSignals) {
      if (s.frame != k) continue;
      can::DbcSignal d;
      d.name = s.name;
      d.layout = s.layout;
      d.minimum = can::raw_min_physical(s.layout);
      d.maximum = can::raw_max_physical(s.layout);
      if (s.has_na) {
        // The reserved raw value is outside the range a consumer should accept.
        if (s.layout.is_signed)
          d.minimum += s.layout.factor;
        else
          d.maximum -= s.layout.factor;
        d.value_descriptions[s.layout.is_signed ? -(1ll << (s.layout.length - 1))
                                                : static_cast<std::int64_t>(na_raw(s.layout))] =
            "not available";
      }
      d.unit = s.unit;
      d.receivers = {"Vector__XXX"};
      d.comment = s.comment;
      m.signals.push_back(std::move(d));
    }
    db_.messages.push_back(std::move(m));
  }
}

OutputFrames::Encoder OutputFrames::encoder_of(const can::SignalLayout& l) {
  // What can::encode and can::insert_raw do for an Intel integer signal inside 8 bytes,
  // taken apart so that a tick's frames are built as one 64-bit word each.
  if (l.order != can::ByteOrder::kIntel || l.value_type != can::ValueType::kInteger ||
      l.start_bit + l.length > 64 || l.length > 32)
    throw std::logic_error("output signal outside the 64-bit Intel word encode() builds");
  Encoder e;
  e.start = static_cast<std::uint8_t>(l.start_bit);
  e.mask = l.length >= 64 ? ~0ull : ((1ull << l.length) - 1);
  e.factor = l.factor;
  e.inverse = 1.0 / l.factor;
  // A power-of-two factor has an exact reciprocal: multiplying by it is the division.
  int exp = 0;
  e.exact_inverse = std::fabs(std::frexp(l.factor, &exp)) == 0.5;
  e.offset = l.offset;
  e.is_signed = l.is_signed;
  e.raw_lo = l.is_signed ? -std::ldexp(1.0, l.length - 1) : 0.0;
  e.raw_hi = l.is_signed ? std::ldexp(1.0, l.length - 1) - 1.0 : std::ldexp(1.0, l.length) - 1.0;
  e.lowest = l.is_signed ? 1ull << (l.length - 1) : 0;
  e.highest = l.is_signed ? e.mask >> 1 : e.mask;
  e.na = na_raw(l);
  return e;
}

std::uint64_t OutputFrames::Encoder::raw(double v) const {
  // Rounded to the nearest step, saturated at the raw range: the integer can::encode takes,
  // nearbyint((v - offset) / factor). The product with the reciprocal is within a few ulps of
  // the quotient, so it rounds to the same integer unless it lies that close to a half; only
  // then is the division done.
  const double x = v - offset;
  const double q = x * inverse;
  double r = round_to_even(q);
  if (!exact_inverse && std::fabs(std::fabs(q - r) - 0.5) <= 1e-12 * (1.0 + std::fabs(q)))
    r = round_to_even(x / factor);
  return r <= raw_lo   ? lowest
         : r >= raw_hi ? highest
                       : static_cast<std::uint64_t>(static_cast<std::int64_t>(r)) & mask;
}

void OutputFrames::encode_mapped(const est::Outputs& out, const HealthCounters& health,
                                 OutputFrameSet& frames) const {
  frames.count = db_.messages.size();
  for (std::size_t k = 0; k < frames.count; ++k) {
    can::Frame& f = frames[k];
    f = can::Frame{};
    f.id = db_.messages[k].id;
    f.extended = db_.messages[k].extended;
    f.len = db_.messages[k].length;
    f.fd = f.len > can::kClassicMaxLen;
    if (f.fd) f.fd_flags = brs_ ? can::kFdBrs : 0;  // the data phase at data_bitrate
  }
  for (const MappedSignal& m : mapped_) {
    const OutputSignal& s = kSignals[m.quantity];
    can::Frame& f = frames[m.frame];
    const double v = s.get(out, health);
    const bool ok = std::isfinite(v) && (s.valid_mask == 0 || (out.valid_bits & s.valid_mask));
    if (m.validity) {
      can::insert_raw(m.layout, f.data.data(), ok ? 1 : 0);
    } else if (!ok) {
      if (m.has_na) can::insert_raw(m.layout, f.data.data(), m.na);
    } else if (s.need.kind == NeedKind::kRolling) {
      // The tick counter modulo the signal's range (its width is at most 8 bits).
      can::insert_raw(m.layout, f.data.data(), static_cast<std::uint64_t>(v));
    } else {
      can::encode(m.layout, f.data.data(), f.len, v);
      // A valid value never reads as not-available: one step inside.
      if (m.has_na && can::extract_raw(m.layout, f.data.data()) == m.na) {
        const std::uint64_t mask = m.layout.length >= 64 ? ~0ull : ((1ull << m.layout.length) - 1);
        const std::uint64_t top = m.layout.is_signed ? mask >> 1 : mask;
        can::insert_raw(m.layout, f.data.data(), m.na == top ? m.na - 1 : (m.na + 1) & mask);
      }
    }
  }
}

void OutputFrames::encode(const est::Outputs& out, const HealthCounters& health,
                          OutputFrameSet& frames) const {
  if (!mapped_.empty()) {
    encode_mapped(out, health, frames);
    return;
  }
  frames.count = db_.messages.size();
  std::array<std::uint64_t, kOwnOutputFrames> words{};
  for (std::size_t i = 0; i < std::size(kSignals); ++i) {
    const OutputSignal& s = kSignals[i];
    const int slot = slot_[s.frame];
    if (slot < 0) continue;  // a frame the configuration does not send
    const Encoder& e = encoders_[i];
    const double v = s.get(out, health);
    const bool ok = std::isfinite(v) && (s.valid_mask == 0 || (out.valid_bits & s.valid_mask));
    std::uint64_t raw = e.na;
    if (ok) {
      raw = e.raw(v);
      // Saturated valid values stay one step inside the range: never read as not-available.
      if (s.has_na && raw == e.na) raw = e.is_signed ? e.na + 1 : e.na - 1;
    }
    words[static_cast<std::size_t>(slot)] |= raw << e.start;
  }
  for (std::size_t k = 0; k < frames.count; ++k) {
    can::Frame& f = frames[k];
    f = can::Frame{};
    f.id = db_.messages[k].id;
    f.extended = db_.messages[k].extended;
    f.len = 8;
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(f.data.data(), &words[k], 8);
    } else {
      for (std::size_t b = 0; b < 8; ++b)
        f.data[b] = static_cast<std::uint8_t>(words[k] >> (8 * b));
    }
  }
}

double OutputFrames::decode(const OutputFrameSet& frames, const std::string& signal) const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (const can::DbcMessage& m : db_.messages) {
    for (const can::DbcSignal& s : m.signals) {
      if (s.name != signal) continue;
      const can::Frame* f = nullptr;
      for (const can::Frame& g : frames)
        if (g.id == m.id && g.extended == m.extended) f = &g;
      if (!f) return kNaN;
      const std::uint8_t* data = f->data.data();
      // tcestd's own signals reserve their not-available value where the DBC describes it;
      // an integrator's signal wherever its quantity has one.
      bool reserves = !s.value_descriptions.empty();
      std::uint64_t na = na_raw(s.layout);
      if (!mapped_.empty()) {
        const auto frame = static_cast<std::size_t>(&m - db_.messages.data());
        reserves = std::any_of(mapped_.begin(), mapped_.end(), [&](const MappedSignal& x) {
          return x.frame == frame && x.has_na && x.layout.start_bit == s.layout.start_bit &&
                 x.layout.length == s.layout.length;
        });
        na = mapped_na(s);
      }
      if (reserves && can::extract_raw(s.layout, data) == na) return kNaN;
      return can::decode(s.layout, data, f->len).value_or(kNaN);
    }
  }
  return kNaN;
}

}  // namespace tcestd::daemon
