// Decoding and encoding of one signal in a frame payload, by DBC's conventions.
//
// Intel (`@1`, little-endian): start_bit is the least significant bit, numbered
// byte * 8 + bit (bit 0 = LSB of the byte); higher bits continue upward.
// Motorola (`@0`, big-endian): start_bit is the most significant bit in DBC's sawtooth
// numbering (7..0 in byte 0, 15..8 in byte 1, ...); lower bits continue down a byte and
// then into the next byte's bit 7.
// Example: `SG_ WHEEL_SPEED_FL : 7|15@0+ (0.01,0)` occupies byte 0 bits 7..0 and byte 1
// bits 7..1; `SG_ WHL_SPD_FL : 0|14@1+` occupies byte 0 and bits 5..0 of byte 1.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace tcestd::can {

enum class ByteOrder : std::uint8_t { kIntel, kMotorola };

/// How the raw bits read: a two's complement or unsigned integer, or (SIG_VALTYPE_ 1 and 2)
/// an IEEE 754 single of 32 bits or double of 64 bits, scaled by factor and offset like an
/// integer.
enum class ValueType : std::uint8_t { kInteger, kFloat32, kFloat64 };

struct SignalLayout {
  std::uint16_t start_bit = 0;  ///< DBC start bit (LSB for Intel, MSB for Motorola)
  std::uint8_t length = 1;      ///< 1..64 bits
  ByteOrder order = ByteOrder::kIntel;
  bool is_signed = false;  ///< two's complement
  double factor = 1.0;     ///< physical = raw * factor + offset
  double offset = 0.0;
  ValueType value_type = ValueType::kInteger;
};

/// Why a layout cannot be used (nullptr when it can): length outside 1..64, factor zero or
/// not finite, bits outside a payload of `frame_len` bytes, or a float that is not 32 bits
/// (a double not 64).
const char* layout_error(const SignalLayout& s, std::uint8_t frame_len);

/// Number of payload bytes a frame must have for the signal to be present
/// (one past the highest byte it touches).
std::uint8_t bytes_needed(const SignalLayout& s);

/// True when bit `bit` (DBC numbering byte*8 + bit-in-byte) belongs to the signal.
/// Used for overlap checks at configuration time, not in the loop.
bool covers_bit(const SignalLayout& s, unsigned bit);

/// Raw bits of the signal, zero-extended. Precondition: len >= bytes_needed(s).
std::uint64_t extract_raw(const SignalLayout& s, const std::uint8_t* data);
/// Write the low `length` bits of raw into the signal's bits, leaving the others untouched.
void insert_raw(const SignalLayout& s, std::uint8_t* data, std::uint64_t raw);

/// Physical value; nullopt when the payload is too short for the signal, or a float signal
/// carries a NaN or an infinity.
std::optional<double> decode(const SignalLayout& s, const std::uint8_t* data, std::uint8_t len);
/// Encode a physical value (rounded to the nearest raw step, saturated at the raw range).
/// Returns false when the payload is too short or the value is not finite (nothing written).
bool encode(const SignalLayout& s, std::uint8_t* data, std::uint8_t len, double value);

/// A layout taken apart once, for decoding in the loop. An integer signal whose bits lie in
/// the payload's first 8 bytes is one shift and mask of those bytes read as a 64-bit word
/// (little-endian for Intel, big-endian for Motorola); any other layout takes decode().
/// Same values as decode() in every case.
class PreparedSignal {
 public:
  PreparedSignal() = default;
  explicit PreparedSignal(const SignalLayout& s);
  std::optional<double> decode(const std::uint8_t* data, std::uint8_t len) const;

 private:
  SignalLayout layout_{};
  bool word_ = false;  ///< the one-word path applies
  bool motorola_ = false;
  std::uint8_t needed_ = 1;  ///< bytes_needed(layout_)
  std::uint8_t shift_ = 0;   ///< the signal's LSB in the word
  std::uint64_t mask_ = 1;   ///< low `length` bits
  std::uint64_t sign_ = 0;   ///< the sign bit of a signed signal, else 0
};

/// Smallest and largest physical value the raw range can carry.
double raw_min_physical(const SignalLayout& s);
double raw_max_physical(const SignalLayout& s);

}  // namespace tcestd::can
