// Message integrity: counters and checksums per message (docs/configuration.md "Message
// integrity").
#include "config_test_support.hpp"

namespace {
// The example with an `integrity` list for ENGINE (0x1A0: ENG_TORQUE, TORQUE_RATIO, GEAR in
// bits 0-35), `entry` being the list's text.
std::string with_integrity(const std::string& entry) {
  return example_text() + "\nintegrity:\n" + entry;
}
const std::string kEngineEntry =
    "  - message: ENGINE\n"
    "    counter: {start_bit: 40, length: 4}\n"
    "    checksum: {algorithm: crc8_sae_j1850, start_bit: 56, length: 8, data_id: 0x1A0}\n";
}  // namespace

TEST_CASE("message integrity loads per message with the algorithm's defaults", "[config]") {
  const std::string t = with_integrity(
      kEngineEntry +
      "  - {id: 0x2C0, counter: {start_bit: 40, length: 4, wrap: 14},\n"
      "     checksum: {algorithm: sum, start_bit: 63, length: 8, byte_order: motorola,\n"
      "                init: 0x21, bytes: [0, 5], include_id: true, include_length: true}}\n");
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& in = res.config.integrity;
  REQUIRE(in.size() == 2);
  CHECK(in[0].name == "ENGINE");
  CHECK(in[0].id == 0x1A0);
  CHECK(in[0].spec.counter.present);
  CHECK(in[0].spec.counter.wrap == 15);
  CHECK(in[0].spec.checksum.algorithm == tcestd::can::ChecksumAlgorithm::kCrc8SaeJ1850);
  CHECK(in[0].spec.checksum.init == 0xFF);
  CHECK(in[0].spec.checksum.xor_out == 0xFF);
  CHECK(in[0].spec.checksum.covered_bytes == 0x7F);
  CHECK(in[0].spec.checksum.has_data_id);
  CHECK(in[1].name == "0x2C0");
  CHECK(in[1].spec.counter.wrap == 14);
  CHECK(in[1].spec.checksum.init == 0x21);
  CHECK(in[1].spec.checksum.covered_bytes == 0x3F);
  CHECK(in[1].spec.checksum.include_id);
  CHECK(res.config.outputs.integrity);
  CHECK(res.config.outputs.integrity_id == 0x6A7);
}

TEST_CASE("bad message integrity stops at file:line:col", "[config]") {
  {
    const std::string t = with_integrity(
        "  - message: ENGINE\n"
        "    counter: {start_bit: 56, length: 4}\n"
        "    checksum: {algorithm: crc8_h2f, start_bit: 56, length: 8}\n");
    const auto e = one_error(t, "'integrity[0]' of ENGINE: the counter overlaps the checksum");
    CHECK(e.line == line_of(t, "    counter: {start_bit: 56"));
    CHECK(e.column == 14);
  }
  {
    const std::string t = with_integrity(
        "  - message: ENGINE\n    checksum: {algorithm: crc32, start_bit: 56, length: 8}\n");
    const auto e = one_error(t,
                             "expected one of sum | xor | crc8_sae_j1850 | crc8_h2f | "
                             "crc16_ccitt for 'integrity[0].checksum.algorithm', got 'crc32'");
    CHECK(e.line == line_of(t, "algorithm: crc32"));
  }
  one_error(with_integrity("  - message: ENGINE\n"
                           "    checksum: {algorithm: crc16_ccitt, start_bit: 56, length: 8}\n"),
            "a CRC-16 needs a checksum field of 16 bits (8 bytes)");
  one_error(with_integrity("  - message: ENGINE\n"
                           "    counter: {start_bit: 40, length: 4, wrap: 16}\n"),
            "the counter's wrap does not fit its width");
  {
    const std::string t = with_integrity(
        "  - message: ENGINE\n"
        "    counter: {start_bit: 32, length: 4}\n");
    const auto e = one_error(t, "the counter of ENGINE overlaps input 'gear' at bit 32");
    CHECK(e.line == line_of(t, "    counter: {start_bit: 32"));
  }
  one_error(
      with_integrity("  - message: ENGINE\n"
                     "    checksum: {algorithm: sum, start_bit: 56, length: 8, bytes: [0, 7]}\n"),
      "the covered bytes hold the checksum's own bits");
  one_error(with_integrity("  - message: ENGINE\n"
                           "    counter: {start_bit: 40, length: 4}\n"
                           "    checksum: {algorithm: crc8_h2f, start_bit: 56, length: 8,\n"
                           "               data_id_list: [1, 2, 3]}\n"),
            "expected a list of 16 data IDs");
  one_error(with_integrity("  - message: ENGINE\n"
                           "    counter: {signal: COUNTER}\n"),
            "signal 'COUNTER' not found in message 'ENGINE'");
  one_error(with_integrity("  - {id: 0x2C0, counter: {signal: C}}\n"),
            "needs the entry to name a DBC 'message'");
  one_error(with_integrity("  - {message: ENGINE}\n"), "needs a 'counter', a 'checksum' or both");
  one_error(with_integrity(kEngineEntry + "  - {id: 0x1A0, counter: {start_bit: 44, length: 4}}\n"),
            "frame 0x1A0 is listed twice in 'integrity'");
  one_error(with_integrity("  - {id: 0x1A0, dlc: 6, counter: {start_bit: 40, length: 4}}\n"),
            "frame 0x1A0 has 6 bytes here but 8 for input 'engine_torque'");
  one_error(with_integrity("  - message: ENGINE\n"
                           "    counter: {start_bit: 40, length: 4, colour: red}\n"),
            "colour");
  one_error(
      mutate("outputs:\n", "outputs:\n  integrity_id: 0x6A2\n") + "\nintegrity:\n" + kEngineEntry,
      "'outputs.integrity_id' (default base_id + 7) lies inside the estimate frames");
}
