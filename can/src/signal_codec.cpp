#include "tcestd/can/signal_codec.hpp"

#include "tcestd/can/frame.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace tcestd::can {
namespace {

constexpr std::uint64_t low_mask(unsigned bits) {
  return bits >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << bits) - 1);
}

// Bit position (byte * 8 + bit-in-byte) of the bit in the highest-numbered byte: for Intel the
// MSB; for Motorola the LSB, where the sawtooth walk from the MSB (down a byte, then bit 7 of
// the next byte) ends: the bits below the MSB in its byte, then whole bytes of 8.
unsigned last_bit_position(const SignalLayout& s) {
  if (s.order == ByteOrder::kIntel) return s.start_bit + s.length - 1u;
  const unsigned byte = s.start_bit / 8u;
  const unsigned bit = s.start_bit % 8u;
  if (s.length <= bit + 1u) return byte * 8u + bit + 1u - s.length;
  const unsigned below = s.length - (bit + 1u);  // bits in the bytes after the MSB's
  const unsigned bytes = (below + 7u) / 8u;
  return (byte + bytes) * 8u + (8u * bytes - below);
}

// The bytes a signal touches as one integer, when they are at most 8: Intel reads them
// little-endian (the signal's LSB at bit `shift` of the word), Motorola big-endian (the
// signal's LSB, in its last byte, at bit `shift`). Signals of 9 bytes (64 bits not on a
// byte boundary) take the bit walk below instead.
struct Span {
  unsigned first = 0;  ///< first byte
  unsigned count = 0;  ///< bytes, 1..9
  unsigned shift = 0;  ///< bit of the signal's LSB in the word
};

Span span_of(const SignalLayout& s) {
  Span w;
  w.first = s.start_bit / 8u;
  const unsigned last = last_bit_position(s);
  w.count = last / 8u - w.first + 1u;
  w.shift = s.order == ByteOrder::kIntel ? s.start_bit % 8u : last % 8u;
  return w;
}

std::uint64_t load_word(const SignalLayout& s, const Span& w, const std::uint8_t* data) {
  std::uint64_t v = 0;
  if (s.order == ByteOrder::kIntel)
    for (unsigned k = w.count; k-- > 0;) v = v << 8 | data[w.first + k];
  else
    for (unsigned k = 0; k < w.count; ++k) v = v << 8 | data[w.first + k];
  return v;
}

void store_word(const SignalLayout& s, const Span& w, std::uint8_t* data, std::uint64_t v) {
  if (s.order == ByteOrder::kIntel) {
    for (unsigned k = 0; k < w.count; ++k, v >>= 8)
      data[w.first + k] = static_cast<std::uint8_t>(v);
  } else {
    for (unsigned k = w.count; k-- > 0; v >>= 8) data[w.first + k] = static_cast<std::uint8_t>(v);
  }
}

}  // namespace

std::uint8_t bytes_needed(const SignalLayout& s) {
  const unsigned last = last_bit_position(s);
  return static_cast<std::uint8_t>(last / 8u + 1u);
}

const char* layout_error(const SignalLayout& s, std::uint8_t frame_len) {
  if (s.length < 1 || s.length > 64) return "signal length must be 1 to 64 bits";
  if (!std::isfinite(s.factor) || s.factor == 0.0) return "factor must be finite and non-zero";
  if (!std::isfinite(s.offset)) return "offset must be finite";
  if (s.start_bit >= 8u * kFdMaxLen) return "start bit outside a 64-byte frame";
  if (bytes_needed(s) > frame_len) return "signal bits outside the frame";
  if (s.value_type == ValueType::kFloat32 && s.length != 32) return "a float signal has 32 bits";
  if (s.value_type == ValueType::kFloat64 && s.length != 64) return "a double signal has 64 bits";
  return nullptr;
}

bool covers_bit(const SignalLayout& s, unsigned bit) {
  if (s.order == ByteOrder::kIntel) return bit >= s.start_bit && bit < s.start_bit + s.length;
  unsigned byte = s.start_bit / 8u;
  unsigned b = s.start_bit % 8u;
  for (unsigned i = 0; i < s.length; ++i) {
    if (byte * 8u + b == bit) return true;
    if (b == 0) {
      ++byte;
      b = 7;
    } else {
      --b;
    }
  }
  return false;
}

std::uint64_t extract_raw(const SignalLayout& s, const std::uint8_t* data) {
  const Span w = span_of(s);
  if (w.count <= 8u) return load_word(s, w, data) >> w.shift & low_mask(s.length);
  std::uint64_t raw = 0;
  unsigned remaining = s.length;
  if (s.order == ByteOrder::kIntel) {
    // Walk upward from the LSB, taking as many bits of each byte as belong to the signal.
    unsigned pos = s.start_bit;
    unsigned got = 0;
    while (remaining > 0) {
      const unsigned bit = pos % 8u;
      const unsigned take = (8u - bit) < remaining ? (8u - bit) : remaining;
      const std::uint64_t chunk = (std::uint64_t{data[pos / 8u]} >> bit) & low_mask(take);
      raw |= chunk << got;
      got += take;
      pos += take;
      remaining -= take;
    }
  } else {
    // Walk downward from the MSB: bits `bit`..0 of this byte, then bit 7 of the next.
    unsigned byte = s.start_bit / 8u;
    unsigned bit = s.start_bit % 8u;
    while (remaining > 0) {
      const unsigned take = (bit + 1u) < remaining ? (bit + 1u) : remaining;
      const std::uint64_t chunk = (std::uint64_t{data[byte]} >> (bit + 1u - take)) & low_mask(take);
      raw = (raw << take) | chunk;  // take <= 8, so nothing of value is shifted out
      remaining -= take;
      ++byte;
      bit = 7;
    }
  }
  return raw;
}

void insert_raw(const SignalLayout& s, std::uint8_t* data, std::uint64_t raw) {
  raw &= low_mask(s.length);
  const Span w = span_of(s);
  if (w.count <= 8u) {
    const std::uint64_t mask = low_mask(s.length) << w.shift;
    store_word(s, w, data, (load_word(s, w, data) & ~mask) | raw << w.shift);
    return;
  }
  unsigned remaining = s.length;
  if (s.order == ByteOrder::kIntel) {
    unsigned pos = s.start_bit;
    while (remaining > 0) {
      const unsigned bit = pos % 8u;
      const unsigned take = (8u - bit) < remaining ? (8u - bit) : remaining;
      const auto mask = static_cast<std::uint8_t>(low_mask(take) << bit);
      const auto chunk = static_cast<std::uint8_t>((raw & low_mask(take)) << bit);
      std::uint8_t& d = data[pos / 8u];
      d = static_cast<std::uint8_t>((d & ~mask) | chunk);
      raw >>= take;
      pos += take;
      remaining -= take;
    }
  } else {
    unsigned byte = s.start_bit / 8u;
    unsigned bit = s.start_bit % 8u;
    while (remaining > 0) {
      const unsigned take = (bit + 1u) < remaining ? (bit + 1u) : remaining;
      const unsigned shift = bit + 1u - take;
      // The most significant of the remaining bits go into this byte.
      const std::uint64_t chunk_bits = (raw >> (remaining - take)) & low_mask(take);
      const auto mask = static_cast<std::uint8_t>(low_mask(take) << shift);
      std::uint8_t& d = data[byte];
      d = static_cast<std::uint8_t>((d & ~mask) | static_cast<std::uint8_t>(chunk_bits << shift));
      remaining -= take;
      ++byte;
      bit = 7;
    }
  }
}

namespace {

// Raw integer range as doubles; the signed range is two's complement of `length` bits.
// 2^bits as a double, exact for 0..64 (a shift, not ldexp: this runs per encoded signal).
double pow2(unsigned bits) {
  return bits >= 64 ? 18446744073709551616.0 : static_cast<double>(std::uint64_t{1} << bits);
}
double raw_lo(const SignalLayout& s) {
  if (s.value_type == ValueType::kFloat32) return -std::numeric_limits<float>::max();
  if (s.value_type == ValueType::kFloat64) return -std::numeric_limits<double>::max();
  return s.is_signed ? -pow2(s.length - 1u) : 0.0;
}
double raw_hi(const SignalLayout& s) {
  if (s.value_type == ValueType::kFloat32) return std::numeric_limits<float>::max();
  if (s.value_type == ValueType::kFloat64) return std::numeric_limits<double>::max();
  return s.is_signed ? pow2(s.length - 1u) - 1.0 : pow2(s.length) - 1.0;
}

}  // namespace

std::optional<double> decode(const SignalLayout& s, const std::uint8_t* data, std::uint8_t len) {
  const Span w = span_of(s);
  if (w.first + w.count > len) return std::nullopt;  // bytes_needed(s) > len
  const std::uint64_t raw =
      w.count <= 8u ? load_word(s, w, data) >> w.shift & low_mask(s.length) : extract_raw(s, data);
  double value;
  if (s.value_type == ValueType::kFloat32) {
    const auto bits = static_cast<std::uint32_t>(raw);
    float f;
    std::memcpy(&f, &bits, sizeof f);
    value = f;
    // A NaN or an infinity on the bus carries no measurement: it stops here, not downstream.
    if (!std::isfinite(value)) return std::nullopt;
  } else if (s.value_type == ValueType::kFloat64) {
    std::memcpy(&value, &raw, sizeof value);
    if (!std::isfinite(value)) return std::nullopt;
  } else if (s.is_signed) {
    // Sign-extend from `length` bits.
    const std::uint64_t sign = std::uint64_t{1} << (s.length - 1);
    const auto sraw = static_cast<std::int64_t>((raw ^ sign) - sign);
    value = static_cast<double>(sraw);
  } else {
    value = static_cast<double>(raw);
  }
  return value * s.factor + s.offset;
}

bool encode(const SignalLayout& s, std::uint8_t* data, std::uint8_t len, double value) {
  if (bytes_needed(s) > len || !std::isfinite(value)) return false;
  if (s.value_type != ValueType::kInteger) {
    // The physical value's raw counterpart is written as IEEE bits, without rounding to a step.
    const double r = (value - s.offset) / s.factor;
    std::uint64_t raw = 0;
    if (s.value_type == ValueType::kFloat32) {
      const float f = static_cast<float>(std::fmax(
          -std::numeric_limits<float>::max(), std::fmin(std::numeric_limits<float>::max(), r)));
      std::uint32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      raw = bits;
    } else {
      std::memcpy(&raw, &r, sizeof raw);
    }
    insert_raw(s, data, raw);
    return true;
  }
  double r = std::nearbyint((value - s.offset) / s.factor);
  const double lo = raw_lo(s);
  const double hi = raw_hi(s);
  std::uint64_t raw;
  if (r <= lo) {
    raw = s.is_signed ? (std::uint64_t{1} << (s.length - 1)) : 0;  // most negative
  } else if (r >= hi) {
    raw = s.is_signed ? low_mask(s.length - 1u) : low_mask(s.length);
  } else if (s.is_signed) {
    raw = static_cast<std::uint64_t>(static_cast<std::int64_t>(r));
  } else {
    // Above 2^63 a double holds an integer exactly; convert through the signed range.
    raw = r >= 9223372036854775808.0
              ? static_cast<std::uint64_t>(static_cast<std::int64_t>(r - 9223372036854775808.0)) +
                    (std::uint64_t{1} << 63)
              : static_cast<std::uint64_t>(static_cast<std::int64_t>(r));
  }
  insert_raw(s, data, raw);
  return true;
}

PreparedSignal::PreparedSignal(const SignalLayout& s) : layout_(s) {
  needed_ = bytes_needed(s);
  const unsigned last = last_bit_position(s);
  motorola_ = s.order == ByteOrder::kMotorola;
  word_ = s.value_type == ValueType::kInteger && needed_ <= 8u && s.length <= 64u;
  // Intel: byte k at bits 8k.. of the word; Motorola: byte k at bits 8(7-k).., so the LSB
  // (bit last % 8 of byte last / 8) sits at 8 (7 - last / 8) + last % 8.
  shift_ = static_cast<std::uint8_t>(motorola_ ? 8u * (7u - last / 8u) + last % 8u : s.start_bit);
  mask_ = low_mask(s.length);
  sign_ = s.is_signed ? std::uint64_t{1} << (s.length - 1u) : 0;
}

std::optional<double> PreparedSignal::decode(const std::uint8_t* data, std::uint8_t len) const {
  if (!word_) return can::decode(layout_, data, len);
  if (needed_ > len) return std::nullopt;
  std::uint64_t w = 0;
  if (len >= 8 && std::endian::native == std::endian::little) {
    // A full classic payload: one load (bits beyond the signal are masked off below).
    std::memcpy(&w, data, 8);
    if (motorola_) w = __builtin_bswap64(w);
  } else if (motorola_) {
    for (unsigned k = 0; k < needed_; ++k) w |= std::uint64_t{data[k]} << (8u * (7u - k));
  } else {
    for (unsigned k = 0; k < needed_; ++k) w |= std::uint64_t{data[k]} << (8u * k);
  }
  const std::uint64_t raw = w >> shift_ & mask_;
  // As decode(): sign-extended from `length` bits, then scaled.
  const double value = sign_ ? static_cast<double>(static_cast<std::int64_t>((raw ^ sign_) - sign_))
                             : static_cast<double>(raw);
  return value * layout_.factor + layout_.offset;
}

double raw_min_physical(const SignalLayout& s) {
  const double a = raw_lo(s) * s.factor + s.offset;
  const double b = raw_hi(s) * s.factor + s.offset;
  return a < b ? a : b;
}

double raw_max_physical(const SignalLayout& s) {
  const double a = raw_lo(s) * s.factor + s.offset;
  const double b = raw_hi(s) * s.factor + s.offset;
  return a > b ? a : b;
}

}  // namespace tcestd::can
