// Message integrity as production ECUs check it: a rolling counter and a checksum or CRC in
// the payload of one message (AUTOSAR E2E profiles 1 and 2, the per-make checksums of
// opendbc, SAE J1850's CRC-8). Pure logic, nothing allocated or thrown: the input table
// checks every frame with it, the output frames are sealed with it, the fuzzer drives it.
//
// What a checksum covers, in this order (docs/configuration.md "Message integrity"):
//   1. the 16-bit data ID, low byte first (E2E profile 1, `data_id`);
//   2. the identifier, low byte first: 2 bytes for a standard frame, 4 for an extended one;
//   3. the payload length as one byte;
//   4. the covered payload bytes in ascending order (by default every byte the checksum's
//      own bits do not touch);
//   5. the entry of the data-ID list at the frame's counter value (E2E profile 2).
// A sum or XOR starts from `init` (the per-message constant) and keeps the checksum's width
// of the result; a CRC starts its register at `init`; `xor_out` is applied last.
//
// Example, Toyota's SPEED (0x0B4) of the RAV4 log, `(id + length + bytes 0-6) & 0xFF` in
// byte 7: 0B4#000000001D0B7A5E: 0xB4 + 0x00 + 8 + 0x1D + 0x0B + 0x7A = 0x15E, & 0xFF = 0x5E.
#pragma once

#include <array>
#include <cstdint>

#include "tcestd/can/frame.hpp"
#include "tcestd/can/signal_codec.hpp"

namespace tcestd::can {

enum class ChecksumAlgorithm : std::uint8_t {
  kNone,
  kSum,           ///< additive: init + bytes, modulo 2^width
  kXor,           ///< init XOR bytes
  kCrc8SaeJ1850,  ///< poly 0x1D, init 0xFF, xor-out 0xFF, not reflected; check 0x4B
  kCrc8H2f,       ///< AUTOSAR CRC8H2F: poly 0x2F, init 0xFF, xor-out 0xFF; check 0xDF
  kCrc16Ccitt,    ///< CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, xor-out 0; check 0x29B1
};

/// The configuration's word for an algorithm ("sum", "xor", "crc8_sae_j1850", "crc8_h2f",
/// "crc16_ccitt"); "none" for kNone.
const char* checksum_algorithm_name(ChecksumAlgorithm a);
/// Register width of a CRC in bits; 0 for sum and XOR, whose width is their field's.
unsigned crc_width(ChecksumAlgorithm a);
/// The published init and xor-out of a CRC; 0 for the others.
std::uint16_t default_init(ChecksumAlgorithm a);
std::uint16_t default_xor_out(ChecksumAlgorithm a);

inline constexpr std::size_t kDataIdListSize = 16;  ///< E2E profile 2: one per counter value

struct CounterSpec {
  bool present = false;
  SignalLayout field;       ///< its bits (start bit, length 1..16, byte order); factor unused
  std::uint16_t step = 1;   ///< increment per frame
  std::uint16_t wrap = 15;  ///< largest value; the value after it is 0
};

struct ChecksumSpec {
  ChecksumAlgorithm algorithm = ChecksumAlgorithm::kNone;
  SignalLayout field;               ///< its bits: 8 for the CRC-8s, 16 for CRC-16, 1..16 sum/XOR
  std::uint64_t covered_bytes = 0;  ///< bit k set: payload byte k enters the checksum
  std::uint16_t init = 0;           ///< start value (a sum's or XOR's constant)
  std::uint16_t xor_out = 0;        ///< applied to the result
  bool include_id = false;          ///< the identifier enters, low byte first
  bool include_length = false;      ///< the payload length enters, as one byte
  bool has_data_id = false;         ///< `data_id` enters first, low byte first (E2E profile 1)
  std::uint16_t data_id = 0;
  /// E2E profile 2: data_id_list[counter] enters last; needs a counter with wrap < 16.
  bool data_id_by_counter = false;
  std::array<std::uint8_t, kDataIdListSize> data_id_list{};
};

struct IntegritySpec {
  CounterSpec counter;
  ChecksumSpec checksum;
  bool any() const { return counter.present || checksum.algorithm != ChecksumAlgorithm::kNone; }
};

/// Why a specification cannot be used on a frame of `frame_len` bytes (nullptr when it can):
/// a width that does not fit the algorithm, bits outside the frame, a counter overlapping
/// the checksum, covered bytes outside the frame or holding the checksum's own bits, a
/// data-ID list without a counter of at most 16 values, a step not below the counter's range.
const char* integrity_error(const IntegritySpec& s, std::uint8_t frame_len);

/// The covered bytes by default: every byte of a `frame_len`-byte payload that the checksum
/// field does not touch.
std::uint64_t default_covered_bytes(const SignalLayout& checksum_field, std::uint8_t frame_len);

/// The checksum of a frame as its specification defines it (the value its field should
/// hold), with `counter` selecting the data-ID list's entry. Precondition: the frame is long
/// enough (integrity_error passed for its length).
std::uint16_t compute_checksum(const ChecksumSpec& s, const Frame& f, std::uint16_t counter);

/// The raw CRC of a byte string with the given init (no xor-out), for the check values.
std::uint16_t crc_bytes(ChecksumAlgorithm a, const std::uint8_t* data, std::size_t len,
                        std::uint16_t init);

enum class IntegrityVerdict : std::uint8_t {
  kOk,           ///< fresh data: the first frame, or its counter follows the last one
  kJumped,       ///< fresh data after lost frames (`lost` says how many); accepted
  kJumpedAgain,  ///< lost frames again before the counter recovered (kMaxRecentJumps); refused
  kRepeated,     ///< the counter did not move: a frozen sender; refused
  kBadCounter,   ///< the counter holds a value above its wrap; refused
  kBadChecksum,  ///< the checksum does not match; refused
  kBadLength,    ///< too short for the counter or the checksum; refused
};

/// True when the frame's signals may be used.
constexpr bool accepted(IntegrityVerdict v) {
  return v == IntegrityVerdict::kOk || v == IntegrityVerdict::kJumped;
}

/// opendbc's leaky bad-counter rule: each jump adds one, each counter that follows takes one
/// away; at this many the message's frames are refused (kJumpedAgain) until it recovers, so a
/// counter that never follows (a wrong step, a sender that does not count) is a fault.
inline constexpr std::uint8_t kMaxRecentJumps = 5;

/// What the receiver remembers of one message's counter.
struct CounterState {
  bool known = false;
  std::uint16_t last = 0;
  std::uint8_t recent_jumps = 0;  ///< the leaky count of kMaxRecentJumps
};

struct IntegrityResult {
  IntegrityVerdict verdict = IntegrityVerdict::kOk;
  std::uint32_t lost = 0;  ///< frames missing before this one (kJumped, kJumpedAgain)
};

/// Check one frame against its specification and, when it is accepted, remember its counter.
/// A refused frame leaves the state as it was, except that a kJumpedAgain frame's counter is
/// the one the next must follow. Allocates nothing.
IntegrityResult check_frame(const IntegritySpec& s, const Frame& f, CounterState& state);

/// The counter value after `c`.
std::uint16_t next_counter(const CounterSpec& s, std::uint16_t c);

/// Write `counter` into the counter field (when there is one), then the checksum into its
/// field (when there is one): a frame a receiver with the same specification accepts.
void seal_frame(const IntegritySpec& s, Frame& f, std::uint16_t counter);

}  // namespace tcestd::can
