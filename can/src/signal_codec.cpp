#include "tcestd/can/signal_codec.hpp"

#include "tcestd/can/frame.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace tcestd::can {
namespace {

constexpr std::uint64_t low_mask(unsigned bits) {
  return bits >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << bits) - 1);
}

// Bit position (byte * 8 + bit-in-byte) of the bit in the highest-numbered byte: for Intel the
// MSB; for Motorola the LSB, reached by the sawtooth walk from the MSB (down a byte, then bit 7
// of the next byte).
unsigned last_bit_position(const SignalLayout& s) {
  if (s.order == ByteOrder::kIntel) return s.start_bit + s.length - 1u;
  unsigned byte = s.start_bit / 8u;
  unsigned bit = s.start_bit % 8u;
  unsigned remaining = s.length - 1u;
  while (remaining > 0) {
    if (bit == 0) {
      ++byte;
      bit = 7;
    } else {
      --bit;
    }
    --remaining;
  }
  return byte * 8u + bit;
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
  if (bytes_needed(s) > len) return std::nullopt;
  const std::uint64_t raw = extract_raw(s, data);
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
