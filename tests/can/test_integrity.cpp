// The message-integrity checker (can/integrity.hpp): each CRC against its published check
// value and against a bit-by-bit reference written from the algorithm's definition, the
// counter's verdicts, E2E profile 2, and every SPEED frame of the RAV4 log.
#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>
#include <random>
#include <string>

#include "tcestd/can/candump_log.hpp"
#include "tcestd/can/integrity.hpp"

using namespace tcestd::can;

namespace {

const std::uint8_t kCheck[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};

// MSB-first polynomial division, one bit at a time: the definition, independent of Boost's
// tables.
std::uint16_t crc_reference(unsigned width, std::uint16_t poly, std::uint16_t init,
                            std::uint16_t xor_out, const std::uint8_t* data, std::size_t len) {
  const std::uint32_t top = 1u << (width - 1);
  const std::uint32_t mask = (1u << width) - 1u;
  std::uint32_t reg = init;
  for (std::size_t i = 0; i < len; ++i) {
    reg ^= std::uint32_t{data[i]} << (width - 8);
    for (int b = 0; b < 8; ++b) reg = (reg & top) ? ((reg << 1) ^ poly) & mask : (reg << 1) & mask;
  }
  return static_cast<std::uint16_t>((reg ^ xor_out) & mask);
}

SignalLayout byte_field(unsigned byte, std::uint8_t length = 8) {
  SignalLayout l;
  l.start_bit = static_cast<std::uint16_t>(8 * byte);
  l.length = length;
  return l;
}

Frame frame_of(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  Frame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t k = 0;
  for (std::uint8_t b : bytes) f.data[k++] = b;
  return f;
}

// A checksum over the nine bytes of "123456789" and nothing else.
ChecksumSpec over_check_string(ChecksumAlgorithm a) {
  ChecksumSpec s;
  s.algorithm = a;
  s.field = byte_field(9, static_cast<std::uint8_t>(crc_width(a)));
  s.covered_bytes = 0x1FF;
  s.init = default_init(a);
  s.xor_out = default_xor_out(a);
  return s;
}

Frame check_string_frame() {
  Frame f;
  f.fd = true;
  f.len = 12;
  std::memcpy(f.data.data(), kCheck, sizeof kCheck);
  return f;
}

// Toyota's checksum as opendbc's toyota_checksum computes it: (id + length + bytes 0-6) & 0xFF.
IntegritySpec toyota_sum() {
  IntegritySpec s;
  s.checksum.algorithm = ChecksumAlgorithm::kSum;
  s.checksum.field = byte_field(7);
  s.checksum.covered_bytes = default_covered_bytes(s.checksum.field, 8);
  s.checksum.include_id = true;
  s.checksum.include_length = true;
  return s;
}

}  // namespace

TEST_CASE("each CRC gives its published check value for \"123456789\"") {
  // The check values of the CRC catalogue (reveng) and AUTOSAR's SWS CRC Library.
  CHECK(crc_bytes(ChecksumAlgorithm::kCrc8SaeJ1850, kCheck, 9, 0xFF) == (0x4B ^ 0xFF));
  CHECK(crc_bytes(ChecksumAlgorithm::kCrc8H2f, kCheck, 9, 0xFF) == (0xDF ^ 0xFF));
  CHECK(crc_bytes(ChecksumAlgorithm::kCrc16Ccitt, kCheck, 9, 0xFFFF) == 0x29B1);
  const Frame f = check_string_frame();
  CHECK(compute_checksum(over_check_string(ChecksumAlgorithm::kCrc8SaeJ1850), f, 0) == 0x4B);
  CHECK(compute_checksum(over_check_string(ChecksumAlgorithm::kCrc8H2f), f, 0) == 0xDF);
  CHECK(compute_checksum(over_check_string(ChecksumAlgorithm::kCrc16Ccitt), f, 0) == 0x29B1);
}

TEST_CASE("the CRCs agree with a bit-by-bit division on random payloads and inits") {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  struct Case {
    ChecksumAlgorithm a;
    unsigned width;
    std::uint16_t poly;
  };
  for (const Case c :
       {Case{ChecksumAlgorithm::kCrc8SaeJ1850, 8, 0x1D}, Case{ChecksumAlgorithm::kCrc8H2f, 8, 0x2F},
        Case{ChecksumAlgorithm::kCrc16Ccitt, 16, 0x1021}}) {
    for (int trial = 0; trial < 200; ++trial) {
      std::uint8_t data[64];
      const std::size_t len = static_cast<std::size_t>(trial % 65);
      for (std::size_t i = 0; i < len; ++i) data[i] = static_cast<std::uint8_t>(byte(rng));
      const auto init =
          static_cast<std::uint16_t>(c.width == 8 ? byte(rng) : (byte(rng) << 8 | byte(rng)));
      INFO(checksum_algorithm_name(c.a) << " len " << len << " init " << init);
      CHECK(crc_bytes(c.a, data, len, init) == crc_reference(c.width, c.poly, init, 0, data, len));
    }
  }
}

TEST_CASE("a sum and an XOR take the constant, the identifier and the length as specified") {
  IntegritySpec s = toyota_sum();
  // 0B4#000000001D0B7A5E of the RAV4 log: 0xB4 + 0x00 + 8 + 0x1D + 0x0B + 0x7A = 0x15E.
  const Frame f = frame_of(0x0B4, {0x00, 0x00, 0x00, 0x00, 0x1D, 0x0B, 0x7A, 0x5E});
  CHECK(compute_checksum(s.checksum, f, 0) == 0x5E);
  s.checksum.include_id = false;
  CHECK(compute_checksum(s.checksum, f, 0) == ((0x5E - 0xB4) & 0xFF));
  s.checksum.include_length = false;
  s.checksum.init = 0x21;  // a per-message constant
  CHECK(compute_checksum(s.checksum, f, 0) == ((0x1D + 0x0B + 0x7A + 0x21) & 0xFF));
  s.checksum.algorithm = ChecksumAlgorithm::kXor;
  s.checksum.init = 0;
  CHECK(compute_checksum(s.checksum, f, 0) == (0x1D ^ 0x0B ^ 0x7A));
  s.checksum.xor_out = 0xFF;
  CHECK(compute_checksum(s.checksum, f, 0) == ((0x1D ^ 0x0B ^ 0x7A) ^ 0xFF));
  // A 4-bit sum keeps the low nibble of the total.
  s.checksum.algorithm = ChecksumAlgorithm::kSum;
  s.checksum.xor_out = 0;
  s.checksum.field = byte_field(7, 4);
  CHECK(compute_checksum(s.checksum, f, 0) == ((0x1D + 0x0B + 0x7A) & 0xF));
  // An extended identifier enters as four bytes, low byte first.
  IntegritySpec x = toyota_sum();
  Frame e = frame_of(0x18FEF100, {1, 2, 3, 4, 5, 6, 7, 0});
  e.extended = true;
  CHECK(compute_checksum(x.checksum, e, 0) == ((0x00 + 0xF1 + 0xFE + 0x18 + 8 + 28) & 0xFF));
}

TEST_CASE("a counter that follows is accepted, a repeat refused, a jump counts the lost frames") {
  IntegritySpec s;
  s.counter.present = true;
  s.counter.field = byte_field(6, 4);
  s.counter.wrap = 15;
  CounterState st;
  Frame f = frame_of(0x100, {0, 0, 0, 0, 0, 0, 14, 0});
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);  // the first frame
  f.data[6] = 15;
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kRepeated);
  f.data[6] = 0;  // wraps after 15
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);
  f.data[6] = 4;  // 1, 2, 3 lost
  const IntegrityResult j = check_frame(s, f, st);
  CHECK(j.verdict == IntegrityVerdict::kJumped);
  CHECK(j.lost == 3);
  CHECK(accepted(j.verdict));
  CHECK(st.last == 4);
  // A counter of values 0..13 (wrap 13) refuses 14 and leaves its state.
  s.counter.wrap = 13;
  f.data[6] = 14;
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kBadCounter);
  CHECK(st.last == 4);
  // Step 2, counted modulo wrap + 1 = 16: 4 -> 10 lost 6 and 8; 14 -> 0.
  s.counter.step = 2;
  s.counter.wrap = 15;
  f.data[6] = 10;
  const IntegrityResult j2 = check_frame(s, f, st);
  CHECK(j2.verdict == IntegrityVerdict::kJumped);
  CHECK(j2.lost == 2);
  CHECK(next_counter(s.counter, 14) == 0);
  CHECK(next_counter(s.counter, 15) == 1);
}

TEST_CASE("a counter that jumps again and again is refused until it follows (opendbc's rule)") {
  IntegritySpec s;
  s.counter.present = true;
  s.counter.field = byte_field(0, 4);
  CounterState st;
  Frame f = frame_of(0x100, {0, 0, 0, 0, 0, 0, 0, 0});
  REQUIRE(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);
  // A sender counting by 2 where 1 is declared: four jumps pass, the fifth is refused.
  for (int c : {2, 4, 6, 8}) {
    f.data[0] = static_cast<std::uint8_t>(c);
    INFO("counter " << c);
    CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kJumped);
  }
  f.data[0] = 10;
  const IntegrityResult r = check_frame(s, f, st);
  CHECK(r.verdict == IntegrityVerdict::kJumpedAgain);
  CHECK(r.lost == 1);
  CHECK_FALSE(accepted(r.verdict));
  CHECK(st.last == 10);  // the next frame is judged against it
  f.data[0] = 11;        // follows: accepted, and one jump repaid
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);
  f.data[0] = 13;
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kJumpedAgain);
  for (int c : {14, 15, 0, 1, 2}) {
    f.data[0] = static_cast<std::uint8_t>(c);
    CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);
  }
  f.data[0] = 4;  // the count has leaked away: one lost frame is a plain jump again
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kJumped);
}

TEST_CASE("a bad checksum is refused before its counter is judged, and leaves the state") {
  IntegritySpec s = toyota_sum();
  s.counter.present = true;
  s.counter.field = byte_field(6, 4);
  CounterState st;
  Frame f = frame_of(0x0B4, {1, 2, 3, 4, 5, 0, 0, 0});
  seal_frame(s, f, 3);
  CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);
  Frame g = f;
  seal_frame(s, g, 4);
  g.data[2] ^= 0x10;
  CHECK(check_frame(s, g, st).verdict == IntegrityVerdict::kBadChecksum);
  CHECK(st.last == 3);
  Frame shortened = g;
  shortened.len = 7;
  CHECK(check_frame(s, shortened, st).verdict == IntegrityVerdict::kBadLength);
}

TEST_CASE("every single-bit flip of a sealed frame is caught by each algorithm") {
  for (const ChecksumAlgorithm a :
       {ChecksumAlgorithm::kSum, ChecksumAlgorithm::kXor, ChecksumAlgorithm::kCrc8SaeJ1850,
        ChecksumAlgorithm::kCrc8H2f, ChecksumAlgorithm::kCrc16Ccitt}) {
    IntegritySpec s;
    s.checksum.algorithm = a;
    const unsigned width = crc_width(a) ? crc_width(a) : 8;
    s.checksum.field = byte_field(width == 16 ? 6 : 7, static_cast<std::uint8_t>(width));
    s.checksum.covered_bytes = default_covered_bytes(s.checksum.field, 8);
    s.checksum.init = default_init(a);
    s.checksum.xor_out = default_xor_out(a);
    s.counter.present = true;
    s.counter.field = byte_field(0, 4);
    REQUIRE(integrity_error(s, 8) == nullptr);
    Frame f = frame_of(0x1A0, {0, 0x55, 0xAA, 0x12, 0x34, 0x56, 0, 0});
    seal_frame(s, f, 9);
    CounterState st;
    REQUIRE(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);
    for (unsigned bit = 0; bit < 64; ++bit) {
      Frame g = f;
      g.data[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      CounterState fresh;
      const IntegrityVerdict v = check_frame(s, g, fresh).verdict;
      INFO(checksum_algorithm_name(a) << " bit " << bit);
      CHECK_FALSE(accepted(v));
    }
  }
}

TEST_CASE("E2E profile 2: CRC8H2F over bytes 1-7 and the data ID of the counter") {
  IntegritySpec s;
  s.counter.present = true;
  s.counter.field = byte_field(1, 4);
  s.checksum.algorithm = ChecksumAlgorithm::kCrc8H2f;
  s.checksum.field = byte_field(0);
  s.checksum.covered_bytes = default_covered_bytes(s.checksum.field, 8);
  s.checksum.init = 0xFF;
  s.checksum.xor_out = 0xFF;
  s.checksum.data_id_by_counter = true;
  for (std::size_t k = 0; k < kDataIdListSize; ++k)
    s.checksum.data_id_list[k] = static_cast<std::uint8_t>(0x10 + 3 * k);
  REQUIRE(integrity_error(s, 8) == nullptr);
  CounterState st;
  for (std::uint16_t c = 0; c < 40; ++c) {
    Frame f = frame_of(0x120, {0, 0, 0x11, 0x22, 0x33, 0x44, 0x55, static_cast<std::uint8_t>(c)});
    seal_frame(s, f, c % 16);
    // The CRC as E2E_P02 writes it: data bytes 1..7, then DataIDList[counter].
    std::uint8_t chain[8];
    std::memcpy(chain, f.data.data() + 1, 7);
    chain[7] = s.checksum.data_id_list[c % 16];
    CHECK(f.data[0] == crc_reference(8, 0x2F, 0xFF, 0xFF, chain, 8));
    CHECK(check_frame(s, f, st).verdict == IntegrityVerdict::kOk);
  }
  // The same payload under another counter value needs another data ID: a frame whose
  // counter nibble is rewritten fails.
  Frame f = frame_of(0x120, {0, 0, 1, 2, 3, 4, 5, 6});
  seal_frame(s, f, 8);
  f.data[1] = (f.data[1] & 0xF0) | 9;
  CounterState fresh;
  CHECK(check_frame(s, f, fresh).verdict == IntegrityVerdict::kBadChecksum);
}

TEST_CASE("specifications that cannot work are refused with a reason") {
  IntegritySpec s;
  s.checksum.algorithm = ChecksumAlgorithm::kCrc8SaeJ1850;
  s.checksum.field = byte_field(7, 4);
  CHECK(std::string(integrity_error(s, 8)) == "a CRC-8 needs a checksum field of 8 bits");
  s.checksum.field = byte_field(7);
  s.counter.present = true;
  s.counter.field = byte_field(7, 4);
  CHECK(std::string(integrity_error(s, 8)) == "the counter overlaps the checksum");
  s.counter.field = byte_field(6, 4);
  s.counter.wrap = 16;
  CHECK(std::string(integrity_error(s, 8)) == "the counter's wrap does not fit its width");
  s.counter.wrap = 15;
  s.checksum.covered_bytes = 0xFF;
  CHECK(std::string(integrity_error(s, 8)) == "the covered bytes hold the checksum's own bits");
  s.checksum.covered_bytes = 0x1FF;
  CHECK(std::string(integrity_error(s, 8)) == "covered bytes outside the frame");
  s.checksum.covered_bytes = 0x7F;
  CHECK(integrity_error(s, 8) == nullptr);
  CHECK(std::string(integrity_error(s, 7)) == "checksum bits outside the frame");
  s.counter.field = byte_field(6, 8);
  s.counter.wrap = 255;
  s.checksum.data_id_by_counter = true;
  CHECK(std::string(integrity_error(s, 8)) ==
        "a data-ID list needs a counter of at most 16 values (wrap <= 15)");
}

TEST_CASE("every SPEED frame (0x0B4) of the RAV4 log checks with Toyota's sum") {
  std::ifstream in(TCESTD_SHARED_DIR "/data/real/toyota_rav4_comma2k19/rav4_seg40.log");
  REQUIRE(in);
  const IntegritySpec s = toyota_sum();
  REQUIRE(integrity_error(s, 8) == nullptr);
  std::string line;
  int checked = 0, failed = 0, flipped_caught = 0;
  CounterState st;
  while (std::getline(in, line)) {
    LogRecord r;
    if (parse_log_line(line, r).status != LineStatus::kFrame) continue;
    if (r.frame.id != 0x0B4 || r.frame.extended || std::string(r.iface) != "can0") continue;
    ++checked;
    if (!accepted(check_frame(s, r.frame, st).verdict)) ++failed;
    Frame g = r.frame;
    g.data[static_cast<std::size_t>(checked % 7)] ^= static_cast<std::uint8_t>(1u << (checked % 8));
    if (check_frame(s, g, st).verdict == IntegrityVerdict::kBadChecksum) ++flipped_caught;
  }
  CHECK(checked == 2487);
  CHECK(failed == 0);
  CHECK(flipped_caught == checked);
}
