#include "tcestd/can/integrity.hpp"

// Boost.CRC (libboost-dev, header-only): table-driven, its tables are function-local statics
// of fixed size, so a CRC allocates nothing. The final XOR is applied here, because a
// configuration may give its own.
#include <boost/crc.hpp>

namespace tcestd::can {
namespace {

using Crc8SaeJ1850 = boost::crc_optimal<8, 0x1D, 0xFF, 0, false, false>;
using Crc8H2f = boost::crc_optimal<8, 0x2F, 0xFF, 0, false, false>;
using Crc16Ccitt = boost::crc_optimal<16, 0x1021, 0xFFFF, 0, false, false>;

constexpr std::uint64_t low_mask(unsigned bits) {
  return bits >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << bits) - 1);
}

// The bytes a checksum reads, in the order of integrity.hpp, handed to `feed` one by one.
template <typename Feed>
void for_each_checked_byte(const ChecksumSpec& s, const Frame& f, std::uint16_t counter,
                           Feed&& feed) {
  if (s.has_data_id) {
    feed(static_cast<std::uint8_t>(s.data_id & 0xFFu));
    feed(static_cast<std::uint8_t>(s.data_id >> 8));
  }
  if (s.include_id) {
    const unsigned n = f.extended ? 4u : 2u;
    for (unsigned k = 0; k < n; ++k) feed(static_cast<std::uint8_t>(f.id >> (8u * k)));
  }
  if (s.include_length) feed(f.len);
  for (unsigned k = 0; k < kFdMaxLen && k < f.len; ++k)
    if (s.covered_bytes >> k & 1u) feed(f.data[k]);
  if (s.data_id_by_counter) feed(s.data_id_list[counter % kDataIdListSize]);
}

template <typename Crc>
std::uint16_t run_crc(const ChecksumSpec& s, const Frame& f, std::uint16_t counter) {
  Crc crc(static_cast<typename Crc::value_type>(s.init));
  for_each_checked_byte(s, f, counter, [&crc](std::uint8_t b) { crc.process_byte(b); });
  return static_cast<std::uint16_t>(crc.checksum());
}

bool fields_overlap(const SignalLayout& a, const SignalLayout& b) {
  const unsigned end = 8u * (bytes_needed(a) > bytes_needed(b) ? bytes_needed(a) : bytes_needed(b));
  for (unsigned bit = 0; bit < end; ++bit)
    if (covers_bit(a, bit) && covers_bit(b, bit)) return true;
  return false;
}

bool field_touches_byte(const SignalLayout& s, unsigned byte) {
  for (unsigned bit = 8u * byte; bit < 8u * byte + 8u; ++bit)
    if (covers_bit(s, bit)) return true;
  return false;
}

}  // namespace

const char* checksum_algorithm_name(ChecksumAlgorithm a) {
  switch (a) {
    case ChecksumAlgorithm::kNone:
      return "none";
    case ChecksumAlgorithm::kSum:
      return "sum";
    case ChecksumAlgorithm::kXor:
      return "xor";
    case ChecksumAlgorithm::kCrc8SaeJ1850:
      return "crc8_sae_j1850";
    case ChecksumAlgorithm::kCrc8H2f:
      return "crc8_h2f";
    case ChecksumAlgorithm::kCrc16Ccitt:
      return "crc16_ccitt";
  }
  return "none";
}

unsigned crc_width(ChecksumAlgorithm a) {
  switch (a) {
    case ChecksumAlgorithm::kCrc8SaeJ1850:
    case ChecksumAlgorithm::kCrc8H2f:
      return 8;
    case ChecksumAlgorithm::kCrc16Ccitt:
      return 16;
    default:
      return 0;
  }
}

std::uint16_t default_init(ChecksumAlgorithm a) {
  switch (a) {
    case ChecksumAlgorithm::kCrc8SaeJ1850:
    case ChecksumAlgorithm::kCrc8H2f:
      return 0xFF;
    case ChecksumAlgorithm::kCrc16Ccitt:
      return 0xFFFF;
    default:
      return 0;
  }
}

std::uint16_t default_xor_out(ChecksumAlgorithm a) {
  switch (a) {
    case ChecksumAlgorithm::kCrc8SaeJ1850:
    case ChecksumAlgorithm::kCrc8H2f:
      return 0xFF;
    default:
      return 0;
  }
}

std::uint64_t default_covered_bytes(const SignalLayout& checksum_field, std::uint8_t frame_len) {
  std::uint64_t mask = 0;
  for (unsigned k = 0; k < frame_len && k < kFdMaxLen; ++k)
    if (!field_touches_byte(checksum_field, k)) mask |= std::uint64_t{1} << k;
  return mask;
}

const char* integrity_error(const IntegritySpec& s, std::uint8_t frame_len) {
  const CounterSpec& c = s.counter;
  const ChecksumSpec& k = s.checksum;
  if (c.present) {
    if (c.field.length < 1 || c.field.length > 16) return "a counter has 1 to 16 bits";
    if (bytes_needed(c.field) > frame_len) return "counter bits outside the frame";
    if (c.wrap > low_mask(c.field.length)) return "the counter's wrap does not fit its width";
    if (c.step < 1 || c.step > c.wrap) return "the counter's step must be 1 to its wrap";
  }
  if (k.algorithm == ChecksumAlgorithm::kNone) return nullptr;
  const unsigned width = crc_width(k.algorithm);
  if (width != 0 && k.field.length != width)
    return width == 8 ? "a CRC-8 needs a checksum field of 8 bits"
                      : "a CRC-16 needs a checksum field of 16 bits";
  if (width == 0 && (k.field.length < 1 || k.field.length > 16))
    return "a sum or XOR checksum has 1 to 16 bits";
  if (bytes_needed(k.field) > frame_len) return "checksum bits outside the frame";
  const std::uint64_t field_max = low_mask(k.field.length);
  if (k.init > field_max || k.xor_out > field_max)
    return "init or xor_out does not fit the checksum's width";
  if (c.present && fields_overlap(c.field, k.field)) return "the counter overlaps the checksum";
  if (frame_len < kFdMaxLen && (k.covered_bytes >> frame_len) != 0)
    return "covered bytes outside the frame";
  for (unsigned b = 0; b < kFdMaxLen; ++b)
    if ((k.covered_bytes >> b & 1u) && field_touches_byte(k.field, b))
      return "the covered bytes hold the checksum's own bits";
  if (k.data_id_by_counter && (!c.present || c.wrap >= kDataIdListSize))
    return "a data-ID list needs a counter of at most 16 values (wrap <= 15)";
  if (k.data_id_by_counter && k.has_data_id) return "give either data_id or data_id_list";
  return nullptr;
}

std::uint16_t crc_bytes(ChecksumAlgorithm a, const std::uint8_t* data, std::size_t len,
                        std::uint16_t init) {
  switch (a) {
    case ChecksumAlgorithm::kCrc8SaeJ1850: {
      Crc8SaeJ1850 crc(static_cast<std::uint8_t>(init));
      crc.process_bytes(data, len);
      return crc.checksum();
    }
    case ChecksumAlgorithm::kCrc8H2f: {
      Crc8H2f crc(static_cast<std::uint8_t>(init));
      crc.process_bytes(data, len);
      return crc.checksum();
    }
    case ChecksumAlgorithm::kCrc16Ccitt: {
      Crc16Ccitt crc(init);
      crc.process_bytes(data, len);
      return static_cast<std::uint16_t>(crc.checksum());
    }
    default:
      return 0;
  }
}

std::uint16_t compute_checksum(const ChecksumSpec& s, const Frame& f, std::uint16_t counter) {
  const std::uint64_t mask = low_mask(s.field.length);
  std::uint32_t v = 0;
  switch (s.algorithm) {
    case ChecksumAlgorithm::kNone:
      return 0;
    case ChecksumAlgorithm::kSum:
      v = s.init;
      for_each_checked_byte(s, f, counter, [&v](std::uint8_t b) { v += b; });
      break;
    case ChecksumAlgorithm::kXor:
      v = s.init;
      for_each_checked_byte(s, f, counter, [&v](std::uint8_t b) { v ^= b; });
      break;
    case ChecksumAlgorithm::kCrc8SaeJ1850:
      v = run_crc<Crc8SaeJ1850>(s, f, counter);
      break;
    case ChecksumAlgorithm::kCrc8H2f:
      v = run_crc<Crc8H2f>(s, f, counter);
      break;
    case ChecksumAlgorithm::kCrc16Ccitt:
      v = run_crc<Crc16Ccitt>(s, f, counter);
      break;
  }
  return static_cast<std::uint16_t>((v ^ s.xor_out) & mask);
}

std::uint16_t next_counter(const CounterSpec& s, std::uint16_t c) {
  const std::uint32_t modulus = std::uint32_t{s.wrap} + 1u;
  return static_cast<std::uint16_t>((std::uint32_t{c} + s.step) % modulus);
}

IntegrityResult check_frame(const IntegritySpec& s, const Frame& f, CounterState& state) {
  IntegrityResult r;
  const bool has_checksum = s.checksum.algorithm != ChecksumAlgorithm::kNone;
  if ((s.counter.present && f.len < bytes_needed(s.counter.field)) ||
      (has_checksum && f.len < bytes_needed(s.checksum.field))) {
    r.verdict = IntegrityVerdict::kBadLength;
    return r;
  }
  std::uint16_t counter = 0;
  if (s.counter.present) {
    counter = static_cast<std::uint16_t>(extract_raw(s.counter.field, f.data.data()));
    if (counter > s.counter.wrap) {
      r.verdict = IntegrityVerdict::kBadCounter;
      return r;
    }
  }
  if (has_checksum &&
      extract_raw(s.checksum.field, f.data.data()) != compute_checksum(s.checksum, f, counter)) {
    r.verdict = IntegrityVerdict::kBadChecksum;
    return r;
  }
  if (!s.counter.present) return r;
  if (state.known) {
    if (counter == state.last) {
      r.verdict = IntegrityVerdict::kRepeated;
      return r;
    }
    if (counter != next_counter(s.counter, state.last)) {
      // Frames missing between the last counter and this one, in steps.
      const std::uint32_t modulus = std::uint32_t{s.counter.wrap} + 1u;
      const std::uint32_t distance = (counter + modulus - state.last) % modulus;
      r.lost = distance % s.counter.step == 0 ? distance / s.counter.step - 1u
                                              : distance / s.counter.step;
      if (state.recent_jumps < kMaxRecentJumps) ++state.recent_jumps;
      r.verdict = state.recent_jumps >= kMaxRecentJumps ? IntegrityVerdict::kJumpedAgain
                                                        : IntegrityVerdict::kJumped;
    } else if (state.recent_jumps > 0) {
      --state.recent_jumps;
    }
  }
  state.known = true;
  state.last = counter;
  return r;
}

void seal_frame(const IntegritySpec& s, Frame& f, std::uint16_t counter) {
  if (s.counter.present) insert_raw(s.counter.field, f.data.data(), counter);
  if (s.checksum.algorithm != ChecksumAlgorithm::kNone)
    insert_raw(s.checksum.field, f.data.data(), compute_checksum(s.checksum, f, counter));
}

}  // namespace tcestd::can
