// What real files contain (docs/dbc.md): each departure is reported with its position and the
// messages it concerns, and the reader goes on with what it could read: the configuration
// loader decides which of them refuse the file (tests/config/test_config.cpp).
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "dbc_test_helpers.hpp"
#include "tcestd/can/dbc.hpp"

using namespace dbc_test;

TEST_CASE("a problem names the messages it concerns", "[dbc][tolerant]") {
  const DbcParseResult r = parse_dbc(
      "BO_ 100 M: 8 ECU\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" X\n"
      " SG_ Out : 60|8@1+ (1,0) [0|0] \"\" X\n"
      "BO_ 100 Again: 8 ECU\n"
      "CM_ SG_ 100 B \"x\";\n"
      "CM_ SG_ 498 C \"no such message\";\n"
      "FOO_ bar;\n");
  INFO(describe(r.errors));
  REQUIRE(r.errors.size() == 5);
  CHECK(r.errors[0].messages == std::vector<std::string>{"M"});           // Out outside the frame
  CHECK(r.errors[1].messages == std::vector<std::string>{"Again", "M"});  // the same id twice
  CHECK(r.errors[2].messages == std::vector<std::string>{"M"});           // no signal B
  CHECK(r.errors[3].messages.empty());                                    // no message 498
  CHECK(r.errors[4].messages.empty());                                    // an unknown statement
}

TEST_CASE("names that begin with a digit are read as written, with a warning", "[dbc][tolerant]") {
  // mazda_2017.dbc `BO_ 1275 2017_5`, `SG_ 5_SEC_DISABLE_TIMER`; psa_aee2010_r3.dbc `0_COUNTER`.
  const DbcParseResult r = parse_dbc(
      "BO_ 1275 2017_5: 8 XXX\n"
      " SG_ 5_SEC_DISABLE_TIMER : 45|3@0+ (1,0) [0|7] \"\" XXX\n"
      " SG_ OK : 0|8@1+ (1,0) [0|0] \"\" XXX\n"
      "CM_ SG_ 1275 5_SEC_DISABLE_TIMER \"seconds\";\n"
      "VAL_ 1275 5_SEC_DISABLE_TIMER 0 \"off\" 1 \"on\" ;\n");
  check_errors(
      "BO_ 1275 2017_5: 8 XXX\n"
      " SG_ 5_SEC_DISABLE_TIMER : 45|3@0+ (1,0) [0|7] \"\" XXX\n",
      {{1, 10, "'2017_5' begins with a digit (read as written)"},
       {2, 6, "'5_SEC_DISABLE_TIMER' begins with a digit"}});
  REQUIRE(r.errors.size() == 2);
  CHECK(r.errors[0].messages == std::vector<std::string>{"2017_5"});
  const DbcMessage& m = message_named(r, "2017_5");
  CHECK(m.id == 1275);
  const DbcSignal& s = signal_named(m, "5_SEC_DISABLE_TIMER");
  CHECK(s.layout.start_bit == 45);
  CHECK(s.comment == "seconds");
  CHECK(s.value_descriptions.size() == 2);
  CHECK(m.signals.size() == 2);
}

TEST_CASE("a signal whose bits leave its frame is dropped with its warning", "[dbc][tolerant]") {
  // mazda_2017.dbc `SG_ NEW_SIGNAL_4 : 56|5@0+` in an 8-byte message: the Motorola walk from
  // bit 56 down five bits ends in byte 8.
  const std::string text =
      "BO_ 100 M: 8 XXX\n"
      " SG_ NEW_SIGNAL_4 : 56|5@0+ (1,0) [0|255] \"\" XXX\n"
      " SG_ B : 0|8@1+ (1,0) [0|0] \"\" XXX\n"
      "CM_ SG_ 100 NEW_SIGNAL_4 \"about the dropped signal\";\n"
      "VAL_ 100 NEW_SIGNAL_4 0 \"x\" ;\n";
  check_errors(text, {{2, 21,
                       "-byte message: signal bits outside the frame; 'NEW_SIGNAL_4' is "
                       "dropped"}});
  const DbcParseResult r = parse_dbc(text);
  const DbcMessage& m = message_named(r, "M");
  REQUIRE(m.signals.size() == 1);
  CHECK(m.signals[0].name == "B");
  // No signal of a kept message reads past the payload.
  const std::vector<std::uint8_t> payload(m.length, 0xFF);
  for (const DbcSignal& s : m.signals) CHECK(tcestd::can::bytes_needed(s.layout) <= payload.size());
  CHECK(tcestd::can::decode_signal(m, m.signals[0], payload.data(), m.length) == 255.0);
}

TEST_CASE("CM_ and VAL_ about a message or signal the file lacks are warnings that name it",
          "[dbc][tolerant]") {
  // chrysler_cusw.dbc `CM_ SG_ 1492 LEAD_CAR` (no BO_ 1492); vw_mqb.dbc comments signals of
  // LDW_02 it does not define.
  const DbcParseResult r = parse_dbc(
      "BO_ 100 LDW_02: 8 XXX\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\n"
      "CM_ SG_ 1492 LEAD_CAR \"lead car present = 4\";\n"
      "CM_ SG_ 100 LDW_Direction \"not in this file\";\n"
      "VAL_ 100 Alert 1 \"x\" ;\n"
      "CM_ SG_ 100 A \"kept\";\n");
  INFO(describe(r.errors));
  REQUIRE(r.errors.size() == 3);
  CHECK(r.errors[0].messages.empty());
  CHECK(r.errors[1].messages == std::vector<std::string>{"LDW_02"});
  CHECK(r.errors[2].messages == std::vector<std::string>{"LDW_02"});
  CHECK(signal_named(message_named(r, "LDW_02"), "A").comment == "kept");
}

TEST_CASE("a CM_ without its ';' is read to the end of its line, with a warning",
          "[dbc][tolerant]") {
  const std::string text =
      "BO_ 100 M: 8 XXX\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\n"
      "CM_ SG_ 100 A \"no semicolon\"\n"
      "CM_ BO_ 100 \"multi\n"
      "line, none either\"\n"
      "BA_ \"GenMsgCycleTime\" BO_ 100 20;\n"
      "CM_ \"last statement of the file\"";
  check_errors(text, {{3, 29, "expected ';' at the end of the CM_ statement"},
                      {5, 19, "expected ';' at the end of the CM_ statement"},
                      {7, 33, "expected ';' at the end of the CM_ statement"}});
  const DbcParseResult r = parse_dbc(text);
  const DbcMessage& m = message_named(r, "M");
  CHECK(m.comment == "multi\nline, none either");
  CHECK(m.signals.at(0).comment == "no semicolon");
  CHECK(m.cycle_time_ms == 20);
  CHECK(r.errors[0].messages == std::vector<std::string>{"M"});
}

TEST_CASE("VAL_ without its ';' and with whole real values is read, with warnings",
          "[dbc][tolerant]") {
  // mazda_2017.dbc ends two VAL_ lines without ';'.
  const std::string text =
      "BO_ 1143 BSM: 8 XXX\n"
      " SG_ LEFT_BS_STATUS : 0|2@1+ (1,0) [0|3] \"\" XXX\n"
      " SG_ RIGHT_BS_STATUS : 2|2@1+ (1,0) [0|3] \"\" XXX\n"
      "VAL_ 1143 LEFT_BS_STATUS 0 \"No object\" 1 \"Object detected\"\n"
      "VAL_ 1143 RIGHT_BS_STATUS 0.0 \"No object\" 2 \"warning\" ;\n";
  check_errors(text, {{4, 59, "expected ';' at the end of the VAL_ statement"},
                      {5, 27, "a whole real number is read as that integer"}});
  const DbcParseResult r = parse_dbc(text);
  const DbcMessage& m = message_named(r, "BSM");
  CHECK(signal_named(m, "LEFT_BS_STATUS").value_descriptions.at(1) == "Object detected");
  CHECK(signal_named(m, "RIGHT_BS_STATUS").value_descriptions.at(0) == "No object");
  CHECK(signal_named(m, "RIGHT_BS_STATUS").value_descriptions.at(2) == "warning");
}

TEST_CASE("a statement of an unknown keyword is skipped with a warning; the rest is read",
          "[dbc][tolerant]") {
  const std::string text =
      "BO_ 100 M: 8 XXX\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\n"
      "FOO_ 100 \"something a tool wrote\";\n"
      "BAR\n"
      "BO_ 200 N: 8 XXX\n"
      " SG_ B : 0|8@1+ (1,0) [0|0] \"\" XXX\n";
  check_errors(text, {{3, 1, "expected a DBC keyword"}});
  const DbcParseResult r = parse_dbc(text);
  CHECK(r.db.messages.size() == 2);
  CHECK(r.errors.at(0).messages.empty());
}

TEST_CASE("a BU_ node list may go on over indented lines", "[dbc][tolerant]") {
  // tesla_can.dbc: `BU_:` and then one node a line, indented.
  const DbcParseResult r = parse_dbc(
      "BU_:\n"
      "\tNEO\n"
      "\tMCU\n"
      "  GTW EPAS\n"
      "\n"
      "BO_ 100 M: 8 NEO\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" MCU\n");
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  CHECK(r.db.nodes == std::vector<std::string>{"NEO", "MCU", "GTW", "EPAS"});
  CHECK(r.db.messages.size() == 1);
}

TEST_CASE("a multiplexor written as a lowercase 'm' is read as 'M', with a warning",
          "[dbc][tolerant]") {
  // vw_pq.dbc `SG_ MO2_Mp_Code m : 6|2@1+`, whose m<k> signals follow.
  const std::string text =
      "BO_ 648 Motor_2: 8 Motor\n"
      " SG_ MO2_Mp_Code m : 6|2@1+ (1,0) [0|3] \"\" Gateway\n"
      " SG_ MO2_Getr_Code m2 : 0|6@1+ (1,0) [0|63] \"\" Gateway\n";
  check_errors(text, {{2, 18, "a lowercase 'm' without a value is read as 'M'"}});
  const DbcParseResult r = parse_dbc(text);
  const DbcMessage& m = message_named(r, "Motor_2");
  CHECK(signal_named(m, "MO2_Mp_Code").is_multiplexor);
  CHECK_FALSE(signal_named(m, "MO2_Mp_Code").is_multiplexed);
  std::uint8_t data[8] = {0x80 | 5, 0, 0, 0, 0, 0, 0, 0};  // multiplexor 2, Getr_Code 5
  CHECK(tcestd::can::decode_signal(m, signal_named(m, "MO2_Getr_Code"), data, 8) == 5.0);
  data[0] = 0x40 | 5;  // multiplexor 1
  CHECK_FALSE(tcestd::can::decode_signal(m, signal_named(m, "MO2_Getr_Code"), data, 8));
}

TEST_CASE("SG_MUL_VAL_ is read: a multiplexed signal is present only in its ranges",
          "[dbc][tolerant]") {
  const std::string text =
      "BO_ 416 Bremse_1: 8 ABS\n"
      " SG_ Mode M : 0|2@1+ (1,0) [0|3] \"\" X\n"
      " SG_ Sub m1M : 2|2@1+ (1,0) [0|3] \"\" X\n"
      " SG_ Deep m2 : 8|8@1+ (1,0) [0|255] \"\" X\n"
      " SG_ Wide m0 : 16|8@1+ (1,0) [0|255] \"\" X\n"
      " SG_ Plain m3 : 24|8@1+ (1,0) [0|255] \"\" X\n"
      "SG_MUL_VAL_ 416 Sub Mode 1-1;\n"
      "SG_MUL_VAL_ 416 Deep Sub 2-2;\n"
      "SG_MUL_VAL_ 416 Wide Mode 0-0, 2-3;\n";
  const DbcParseResult r = parse_dbc(text);
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  const DbcMessage& m = message_named(r, "Bremse_1");
  const DbcSignal& sub = signal_named(m, "Sub");
  const DbcSignal& deep = signal_named(m, "Deep");
  const DbcSignal& wide = signal_named(m, "Wide");
  const DbcSignal& plain = signal_named(m, "Plain");
  CHECK(deep.multiplexor == "Sub");
  CHECK(wide.multiplex_ranges ==
        std::vector<std::pair<std::uint32_t, std::uint32_t>>{{0, 0}, {2, 3}});
  using tcestd::can::decode_signal;
  using tcestd::can::signal_present;
  std::uint8_t data[8] = {0, 11, 22, 33, 0, 0, 0, 0};
  // Mode 1, Sub 2: Sub and Deep present, Wide (0, 2-3) absent.
  data[0] = 0x1 | (0x2 << 2);
  CHECK(signal_present(m, sub, data, 8));
  CHECK(decode_signal(m, deep, data, 8) == 11.0);
  CHECK_FALSE(decode_signal(m, wide, data, 8));
  // Mode 3: Wide (in 2-3) and Plain (m3, no SG_MUL_VAL_) present; Sub and so Deep absent.
  data[0] = 0x3 | (0x2 << 2);
  CHECK(decode_signal(m, wide, data, 8) == 22.0);
  CHECK(decode_signal(m, plain, data, 8) == 33.0);
  CHECK_FALSE(signal_present(m, sub, data, 8));
  CHECK_FALSE(decode_signal(m, deep, data, 8));
  // Mode 0: Wide present.
  data[0] = 0;
  CHECK(decode_signal(m, wide, data, 8) == 22.0);
  // The writer keeps the ranges.
  const DbcParseResult again = parse_dbc(format_dbc(r.db));
  INFO(format_dbc(r.db));
  REQUIRE(again.ok());
  CHECK(signal_named(message_named(again, "Bremse_1"), "Wide").multiplex_ranges ==
        wide.multiplex_ranges);
}

TEST_CASE("a bad SG_MUL_VAL_ is a warning and leaves the signal as m<k> says", "[dbc][tolerant]") {
  check_errors(
      "BO_ 416 B: 8 ABS\n"
      " SG_ Mode M : 0|2@1+ (1,0) [0|3] \"\" X\n"
      " SG_ A m1 : 8|8@1+ (1,0) [0|255] \"\" X\n"
      "SG_MUL_VAL_ 416 A Nobody 1-1;\n"
      "SG_MUL_VAL_ 416 Mode A 1-1;\n"
      "SG_MUL_VAL_ 416 A Mode 3-1;\n"
      "SG_MUL_VAL_ 417 A Mode 1-1;\n",
      {{4, 19, "it has no signal 'Nobody'"},
       {5, 22, "expected SG_MUL_VAL_ to name a multiplexed signal"},
       {6, 26, "expected the last value of the range"},
       {7, 13, "no message has id 417"}});
}

TEST_CASE("SIG_VALTYPE_ signals decode as IEEE floats", "[dbc][tolerant]") {
  const std::string text =
      "BO_ 100 F: 8 X\n"
      " SG_ Single : 0|32@1- (1,0) [0|0] \"\" X\n"
      " SG_ Scaled : 32|32@1+ (2,1) [0|0] \"\" X\n"
      "BO_ 101 D: 8 X\n"
      " SG_ Double : 0|64@1- (1,0) [0|0] \"\" X\n"
      "BO_ 102 Bad: 8 X\n"
      " SG_ Short : 0|16@1- (1,0) [0|0] \"\" X\n"
      " SG_ Kept : 16|16@1- (1,0) [0|0] \"\" X\n"
      "SIG_VALTYPE_ 100 Single : 1;\n"
      "SIG_VALTYPE_ 100 Scaled : 1;\n"
      "SIG_VALTYPE_ 101 Double : 2;\n"
      "SIG_VALTYPE_ 102 Short : 1;\n";
  check_errors(text, {{12, 26,
                       "expected a 32-bit signal for value type 1: 'Short' has 16 bits "
                       "and is dropped"}});
  const DbcParseResult r = parse_dbc(text);
  using tcestd::can::ValueType;
  const DbcMessage& f = message_named(r, "F");
  CHECK(signal_named(f, "Single").layout.value_type == ValueType::kFloat32);
  std::uint8_t data[8];
  const float a = -1.5f, b = 3.25f;
  std::memcpy(data, &a, 4);  // little-endian host, as the Intel layout
  std::memcpy(data + 4, &b, 4);
  CHECK(tcestd::can::decode_signal(f, signal_named(f, "Single"), data, 8) == -1.5);
  CHECK(tcestd::can::decode_signal(f, signal_named(f, "Scaled"), data, 8) == 7.5);
  const DbcMessage& d = message_named(r, "D");
  const double c = 1234.5678;
  std::memcpy(data, &c, 8);
  CHECK(tcestd::can::decode_signal(d, signal_named(d, "Double"), data, 8) == c);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(data, &nan, 4);
  CHECK_FALSE(tcestd::can::decode_signal(f, signal_named(f, "Single"), data, 8));
  const DbcMessage& bad = message_named(r, "Bad");
  CHECK(bad.find_signal("Short") == nullptr);
  CHECK(bad.find_signal("Kept") != nullptr);
  // Encoding writes the IEEE bits back.
  std::uint8_t out[8] = {};
  REQUIRE(tcestd::can::encode(signal_named(f, "Scaled").layout, out, 8, 7.5));
  CHECK(std::memcmp(out + 4, &b, 4) == 0);
  const DbcParseResult again = parse_dbc(format_dbc(r.db));
  REQUIRE(again.ok());
  CHECK(signal_named(message_named(again, "D"), "Double").layout.value_type == ValueType::kFloat64);
}

TEST_CASE("BA_DEF_REL_, BA_REL_ and signal groups are skipped cleanly", "[dbc][tolerant]") {
  const DbcParseResult r = parse_dbc(
      "BU_: ECU GW\n"
      "BO_ 100 M: 8 ECU\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ B : 8|8@1+ (1,0) [0|0] \"\" GW\n"
      "BA_DEF_REL_ BU_SG_REL_ \"GenSigTimeoutTime\" INT 0 65535;\n"
      "BA_DEF_DEF_REL_ \"GenSigTimeoutTime\" 0;\n"
      "BA_REL_ \"GenSigTimeoutTime\" BU_SG_REL_ GW SG_ 100 A 500;\n"
      "SIG_GROUP_ 100 Group_AB 1 : A B;\n"
      "BO_TX_BU_ 100 : ECU,GW;\n"
      "CM_ SG_ 100 B \"after them\";\n");
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  CHECK(signal_named(message_named(r, "M"), "B").comment == "after them");
}
