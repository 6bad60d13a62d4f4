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

#include "output_signals.hpp"
#include "tcestd/can/signal_codec.hpp"

namespace tcestd::daemon {
namespace {

using namespace signal_table;
using est::Outputs;
namespace valid = est::output_valid;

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
