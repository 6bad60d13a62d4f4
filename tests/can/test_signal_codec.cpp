#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "tcestd/can/signal_codec.hpp"

using namespace tcestd::can;

TEST_CASE("Intel signal from a DBC example decodes as the DBC says", "[codec]") {
  // Hyundai WHL_SPD11: SG_ WHL_SPD_FL : 0|14@1+ (0.03125,0.0)
  SignalLayout s{0, 14, ByteOrder::kIntel, false, 0.03125, 0.0};
  std::uint8_t d[8] = {0x40, 0x06, 0, 0, 0, 0, 0, 0};  // raw 0x0640 = 1600 -> 50 km/h
  REQUIRE(decode(s, d, 8).value() == Approx(50.0));
  d[1] |= 0xC0;  // bits 14, 15 belong to the next signal and must not leak in
  REQUIRE(decode(s, d, 8).value() == Approx(50.0));
}

TEST_CASE("Motorola signal uses the sawtooth start bit", "[codec]") {
  // Honda WHEEL_SPEEDS: SG_ WHEEL_SPEED_FL : 7|15@0+ (0.01,0): byte0 bits 7..0, byte1 bits 7..1
  SignalLayout s{7, 15, ByteOrder::kMotorola, false, 0.01, 0.0};
  std::uint8_t d[8] = {};
  // raw 5000 (50.00 kph): 15 bits MSB first: 5000 = 0b001001110001000
  // byte0 = top 8 bits = 0b00100111 = 0x27, byte1 bits 7..1 = 0b0001000 -> 0x10
  d[0] = 0x27;
  d[1] = 0x10;
  REQUIRE(extract_raw(s, d) == 5000u);
  REQUIRE(decode(s, d, 8).value() == Approx(50.0));
  REQUIRE(bytes_needed(s) == 2);
  REQUIRE(covers_bit(s, 7));
  REQUIRE(covers_bit(s, 9));
  REQUIRE_FALSE(covers_bit(s, 8));  // bit 0 of byte 1 is not part of it
}

TEST_CASE("Ford WheelSpeed 6|15@0+ spans two bytes from bit 6", "[codec]") {
  SignalLayout s{6, 15, ByteOrder::kMotorola, false, 0.01, 0.0};
  // MSB at byte0 bit6, 7 bits from byte 0 (6..0), 8 bits of byte 1.
  std::uint8_t d[8] = {};
  REQUIRE(encode(s, d, 8, 123.45));
  REQUIRE(extract_raw(s, d) == 12345u);
  REQUIRE((d[0] & 0x80) == 0);  // bit 7 untouched
  REQUIRE(d[0] == (12345u >> 8));
  REQUIRE(d[1] == (12345u & 0xFF));
}

TEST_CASE("signed values sign-extend and saturate", "[codec]") {
  SignalLayout s{4, 12, ByteOrder::kIntel, true, 0.5, -10.0};
  std::uint8_t d[8] = {};
  REQUIRE(encode(s, d, 8, -20.0));  // raw -20
  REQUIRE(decode(s, d, 8).value() == Approx(-20.0));
  REQUIRE(encode(s, d, 8, 1e9));  // saturates at raw 2047
  REQUIRE(decode(s, d, 8).value() == Approx(2047 * 0.5 - 10.0));
  REQUIRE(encode(s, d, 8, -1e9));  // saturates at raw -2048
  REQUIRE(decode(s, d, 8).value() == Approx(-2048 * 0.5 - 10.0));
  REQUIRE_FALSE(encode(s, d, 8, std::nan("")));
}

TEST_CASE("a payload too short for the signal decodes to nothing", "[codec]") {
  SignalLayout s{16, 16, ByteOrder::kIntel, false, 1.0, 0.0};
  std::uint8_t d[8] = {};
  REQUIRE_FALSE(decode(s, d, 3).has_value());
  REQUIRE(decode(s, d, 4).has_value());
  REQUIRE_FALSE(encode(s, d, 3, 1.0));
}

TEST_CASE("layout errors name the problem", "[codec]") {
  REQUIRE(layout_error(SignalLayout{0, 0, ByteOrder::kIntel}, 8) != nullptr);
  REQUIRE(layout_error(SignalLayout{0, 65, ByteOrder::kIntel}, 8) != nullptr);
  REQUIRE(layout_error(SignalLayout{60, 8, ByteOrder::kIntel}, 8) != nullptr);
  REQUIRE(layout_error(SignalLayout{56, 8, ByteOrder::kIntel}, 8) == nullptr);
  SignalLayout zero{0, 8, ByteOrder::kIntel, false, 0.0, 0.0};
  REQUIRE(layout_error(zero, 8) != nullptr);
  // Motorola 7|64 fills a classic frame exactly; 15|64 needs a ninth byte.
  REQUIRE(layout_error(SignalLayout{7, 64, ByteOrder::kMotorola}, 8) == nullptr);
  REQUIRE(layout_error(SignalLayout{15, 64, ByteOrder::kMotorola}, 8) != nullptr);
  REQUIRE(layout_error(SignalLayout{15, 64, ByteOrder::kMotorola}, 12) == nullptr);
}

namespace {

// A random layout that fits in `len` bytes, either byte order.
SignalLayout random_layout(std::mt19937_64& rng, std::uint8_t len) {
  std::uniform_int_distribution<int> length_d(1, 64);
  std::uniform_int_distribution<int> order_d(0, 1);
  for (;;) {
    SignalLayout s;
    s.length = static_cast<std::uint8_t>(length_d(rng));
    s.order = order_d(rng) ? ByteOrder::kMotorola : ByteOrder::kIntel;
    s.is_signed = order_d(rng) == 1;
    std::uniform_int_distribution<int> start_d(0, len * 8 - 1);
    s.start_bit = static_cast<std::uint16_t>(start_d(rng));
    const double factors[] = {1.0, 0.01, 0.03125, -0.5, 1e-4, 3.0};
    s.factor = factors[std::uniform_int_distribution<int>(0, 5)(rng)];
    s.offset = std::uniform_real_distribution<double>(-100.0, 100.0)(rng);
    if (layout_error(s, len) == nullptr) return s;
  }
}

}  // namespace

TEST_CASE("property: raw bits round-trip exactly and leave other bits alone", "[codec][property]") {
  std::mt19937_64 rng(20261214);
  for (std::uint8_t len : {std::uint8_t{8}, std::uint8_t{64}}) {
    for (int trial = 0; trial < 20000; ++trial) {
      const SignalLayout s = random_layout(rng, len);
      std::uint8_t d[64], before[64];
      for (auto& b : d) b = static_cast<std::uint8_t>(rng());
      std::copy(std::begin(d), std::end(d), before);
      const std::uint64_t mask = s.length == 64 ? ~0ull : ((1ull << s.length) - 1);
      const std::uint64_t raw = rng() & mask;
      insert_raw(s, d, raw);
      REQUIRE(extract_raw(s, d) == raw);
      for (unsigned bit = 0; bit < 8u * len; ++bit) {
        if (covers_bit(s, bit)) continue;
        const bool was = (before[bit / 8] >> (bit % 8)) & 1;
        const bool now = (d[bit / 8] >> (bit % 8)) & 1;
        REQUIRE(was == now);
      }
    }
  }
}

TEST_CASE("property: encode then decode is within half a quantum", "[codec][property]") {
  std::mt19937_64 rng(42);
  for (std::uint8_t len : {std::uint8_t{8}, std::uint8_t{64}}) {
    for (int trial = 0; trial < 20000; ++trial) {
      const SignalLayout s = random_layout(rng, len);
      const double lo = raw_min_physical(s);
      const double hi = raw_max_physical(s);
      const double v = std::uniform_real_distribution<double>(lo, hi)(rng);
      std::uint8_t d[64] = {};
      REQUIRE(encode(s, d, len, v));
      const double back = decode(s, d, len).value();
      // Half a quantum, plus the double rounding of values far beyond 2^53.
      const double tol = 0.5 * std::fabs(s.factor) + 8 * std::fabs(v) * 1e-16 + 1e-9;
      INFO("len " << int(s.length) << " start " << s.start_bit << " factor " << s.factor << " v "
                  << v << " back " << back);
      REQUIRE(std::fabs(back - v) <= tol);
    }
  }
}

TEST_CASE("covers_bit counts exactly length bits", "[codec][property]") {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    const SignalLayout s = random_layout(rng, 64);
    unsigned n = 0;
    for (unsigned bit = 0; bit < 512; ++bit) n += covers_bit(s, bit) ? 1u : 0u;
    REQUIRE(n == s.length);
  }
}

namespace {

// The signal's bits walked one at a time by their DBC numbering, independent of the codec:
// Intel upward from the LSB, Motorola from the MSB down the sawtooth (bit 0 of a byte is
// followed by bit 7 of the next).
std::uint64_t bitwise_raw(const SignalLayout& s, const std::uint8_t* d) {
  std::uint64_t raw = 0;
  unsigned pos = s.start_bit;
  for (unsigned k = 0; k < s.length; ++k) {
    const std::uint64_t bit = d[pos / 8] >> (pos % 8) & 1u;
    if (s.order == ByteOrder::kIntel) {
      raw |= bit << k;
      ++pos;
    } else {
      raw = raw << 1 | bit;
      pos = pos % 8 == 0 ? pos + 15 : pos - 1;
    }
  }
  return raw;
}

}  // namespace

TEST_CASE("extract, insert and prepared decode agree with a bit-by-bit walk for every layout",
          "[codec]") {
  std::mt19937_64 rng(11);
  int layouts = 0;
  for (ByteOrder order : {ByteOrder::kIntel, ByteOrder::kMotorola}) {
    for (unsigned start = 0; start < 80; ++start) {
      for (unsigned length = 1; length <= 64; ++length) {
        for (bool is_signed : {false, true}) {
          SignalLayout s{static_cast<std::uint16_t>(start),
                         static_cast<std::uint8_t>(length),
                         order,
                         is_signed,
                         0.5,
                         -3.0};
          if (layout_error(s, 16) != nullptr) continue;
          ++layouts;
          const PreparedSignal prepared(s);
          for (int trial = 0; trial < 4; ++trial) {
            std::uint8_t d[16];
            for (std::uint8_t& b : d) b = static_cast<std::uint8_t>(rng());
            const std::uint64_t raw = bitwise_raw(s, d);
            REQUIRE(extract_raw(s, d) == raw);
            for (std::uint8_t len : {std::uint8_t(8), std::uint8_t(16), bytes_needed(s)}) {
              const auto a = decode(s, d, len);
              const auto b = prepared.decode(d, len);
              REQUIRE(a.has_value() == b.has_value());
              if (a) REQUIRE(*a == *b);
            }
            // Insert writes exactly the signal's bits.
            std::uint8_t e[16];
            std::memcpy(e, d, sizeof e);
            const std::uint64_t v = rng();
            insert_raw(s, e, v);
            const std::uint64_t mask = length == 64 ? ~0ull : (1ull << length) - 1;
            REQUIRE(bitwise_raw(s, e) == (v & mask));
            bool others_kept = true;
            for (unsigned bit = 0; bit < 128; ++bit)
              if (!covers_bit(s, bit) &&
                  (e[bit / 8] >> (bit % 8) & 1) != (d[bit / 8] >> (bit % 8) & 1))
                others_kept = false;
            REQUIRE(others_kept);
          }
        }
      }
    }
  }
  CHECK(layouts > 9000);
}
