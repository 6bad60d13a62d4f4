// The DBC reader's errors: the position and wording of each kind, the reading that goes
// on after a bad statement, and truncated or mangled input.
#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <vector>

#include "dbc_test_helpers.hpp"
#include "tcestd/can/dbc.hpp"

using namespace dbc_test;

TEST_CASE("bad SG_ syntax is reported with line, column and what was expected", "[dbc]") {
  const std::string bo = "BO_ 100 M: 8 ECU\n";  // line 1
  check_errors(bo + " SG_ A : 0 8@1+ (1,0) [0|0] \"\" X\n",
               {{2, 12, "expected '|' after start bit"}});
  check_errors(bo + " SG_ A : 0|8@2+ (1,0) [0|0] \"\" X\n",
               {{2, 14, "expected byte order '0' (Motorola) or '1' (Intel) after '@'"}});
  check_errors(bo + " SG_ A : 0|8@1* (1,0) [0|0] \"\" X\n",
               {{2, 15, "expected '+' (unsigned) or '-' (signed)"}});
  check_errors(bo + " SG_ A : 0|8@1+ (1;0) [0|0] \"\" X\n", {{2, 19, "expected ',' after factor"}});
  check_errors(bo + " SG_ A : 0|8@1+ (1,0) [0|0]\n",
               {{2, 28, "expected unit string in quotes after ']'"}});
  check_errors(bo + " SG_ A X : 0|8@1+ (1,0) [0|0] \"\" X\n",
               {{2, 8, "expected ':' or a multiplexer indicator"}});
  check_errors(bo + " SG_ A : 0|8@1+ (x,0) [0|0] \"\" X\n", {{2, 18, "expected factor after '('"}});
  check_errors(bo + " SG_ A : 0|8@1+ (1,0) [0|0] \"\" X;\n",
               {{2, 33, "expected receiver node name or end of line"}});
  check_errors(bo + " SG_ A : 0|0@1+ (1,0) [0|0] \"\" X\n",
               {{2, 12, "expected signal length 1 to 64 bits"}});
  check_errors(bo + " SG_ A : 0|65@1+ (1,0) [0|0] \"\" X\n",
               {{2, 12, "expected signal length 1 to 64 bits"}});
  check_errors(bo + " SG_ A : 0|8@1+ (0,0) [0|0] \"\" X\n",
               {{2, 18, "expected a finite, non-zero factor"}});
  check_errors(" SG_ A : 0|8@1+ (1,0) [0|0] \"\" X\n",
               {{1, 2, "expected SG_ only in the lines after a BO_ message"}});
}

TEST_CASE("signal bits outside the message are an error at the SG_ line", "[dbc]") {
  const std::string text =
      "BO_ 100 Short: 2 ECU\n"
      " SG_ Fits : 0|16@1+ (1,0) [0|0] \"\" X\n"
      " SG_ IntelOut : 8|9@1+ (1,0) [0|0] \"\" X\n"
      " SG_ MotoOut : 7|17@0+ (1,0) [0|0] \"\" X\n"
      " SG_ MotoFits : 7|16@0+ (1,0) [0|0] \"\" X\n";
  check_errors(text, {{3, 17, "expected the signal's bits inside the 2-byte message"},
                      {4, 16, "expected the signal's bits inside the 2-byte message"}});
  const DbcParseResult r = parse_dbc(text);
  REQUIRE(r.db.messages.size() == 1);
  // The bad signals are left out; the good ones after them are still read.
  REQUIRE(r.db.messages[0].signals.size() == 2);
  CHECK(r.db.messages[0].signals[1].name == "MotoFits");
}

TEST_CASE("CM_, BA_ and VAL_ naming an unknown message or signal are errors", "[dbc]") {
  check_errors(
      "BO_ 100 M: 8 ECU\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" X\n"
      "CM_ BO_ 101 \"x\";\n"
      "CM_ SG_ 100 B \"x\";\n"
      "BA_ \"GenMsgCycleTime\" BO_ 102 10;\n"
      "VAL_ 103 A 1 \"one\";\n"
      "VAL_ 100 C 1 \"one\";\n"
      "BA_ \"X\" SG_ 104 A 1;\n"
      "BA_ \"X\" SG_ 100 D 1;\n"
      "CM_ BO_ 2147483748 \"100 with the extended flag is another message\";\n",
      {{3, 9, "no message has id 101"},
       {4, 13, "it has no signal 'B'"},
       {5, 27, "no message has id 102"},
       {6, 6, "no message has id 103"},
       {7, 10, "it has no signal 'C'"},
       {8, 13, "no message has id 104"},
       {9, 17, "it has no signal 'D'"},
       {10, 9, "no message has id 2147483748"}});
}

TEST_CASE("CM_, BA_ and VAL_ may come before the BO_ they name", "[dbc]") {
  // The format puts them after the messages, but nothing in the meaning depends on the order.
  const DbcParseResult r = parse_dbc(
      "CM_ SG_ 7 A \"early\";\n"
      "BA_ \"GenMsgCycleTime\" BO_ 7 50;\n"
      "VAL_ 7 A 0 \"off\" 1 \"on\";\n"
      "BO_ 7 M: 1 ECU\n"
      " SG_ A : 0|1@1+ (1,0) [0|1] \"\" X\n");
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  const DbcMessage& m = r.db.messages.at(0);
  CHECK(m.cycle_time_ms == 50);
  CHECK(m.signals.at(0).comment == "early");
  CHECK(m.signals.at(0).value_descriptions.size() == 2);
}

TEST_CASE("a bad cycle time value is an error", "[dbc]") {
  check_errors(
      "BO_ 100 M: 8 ECU\n"
      "BA_ \"GenMsgCycleTime\" BO_ 100 -5;\n"
      "BA_ \"GenMsgCycleTime\" BO_ 100 12.5;\n"
      "BA_ \"GenMsgCycleTime\" BO_ 100 \"10\";\n",
      {{2, 31, "expected a non-negative integer cycle time in ms"},
       {3, 31, "expected a non-negative integer cycle time in ms"},
       {4, 31, "expected a non-negative integer cycle time in ms"}});
}

TEST_CASE("duplicate signal names and message ids are errors", "[dbc]") {
  const std::string text =
      "BO_ 100 M: 8 ECU\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" X\n"
      " SG_ A : 8|8@1+ (1,0) [0|0] \"\" X\n"
      "BO_ 100 N: 8 ECU\n"
      " SG_ Z : 0|8@1+ (1,0) [0|0] \"\" X\n";
  check_errors(text, {{3, 6, "duplicate signal name 'A' in message 'M' (first defined on line 2)"},
                      {4, 5, "duplicate message id 100 (first defined on line 1)"}});
  const DbcParseResult r = parse_dbc(text);
  REQUIRE(r.db.messages.size() == 1);
  REQUIRE(r.db.messages[0].signals.size() == 1);
  CHECK(r.db.messages[0].signals[0].layout.start_bit == 0);  // the first A is kept
}

TEST_CASE("an extended BO_ id carries 29 bits, and VECTOR__INDEPENDENT_SIG_MSG is skipped",
          "[dbc]") {
  const std::string text =
      "BO_ 3221225477 Bits29and30: 8 ECU\n"                          // 1: 0xC0000005
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" X\n"                         // 2
      "BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n"  // 3: 0xC0000000
      " SG_ Orphan : 0|8@1+ (1,0) [0|0] \"\" X\n"                    // 4
      "BO_ 2684354559 LastExtended: 8 ECU\n"                         // 5: 0x9FFFFFFF
      "BO_ 2684354560 Bit29: 8 ECU\n"                                // 6: 0xA0000000
      " SG_ B : 0|8@1+ (1,0) [0|0] \"\" X\n"                         // 7
      "BO_ 2147483648 FirstExtended: 8 ECU\n"                        // 8: 0x80000000
      "BO_ 2047 LastStandard: 8 ECU\n"                               // 9
      "CM_ BO_ 3221225477 \"about the refused message\";\n"          // 10
      "BA_ \"GenMsgCycleTime\" BO_ 2684354560 10;\n"                 // 11
      "CM_ SG_ 3221225472 Orphan \"independent\";\n";                // 12
  check_errors(text, {{1, 5,
                       "expected an extended message id (bit 31 set) of 2147483648 to 2684354559, "
                       "a 29-bit identifier of at most 0x1FFFFFFF, got 3221225477 (0xC0000005)"},
                      {6, 5, "got 2684354560 (0xA0000000)"}});
  const DbcParseResult r = parse_dbc(text);
  REQUIRE(r.db.messages.size() == 3);
  CHECK(r.db.messages[0].name == "LastExtended");
  CHECK(r.db.messages[0].id == 0x1FFFFFFFu);
  CHECK(r.db.messages[0].extended);
  CHECK(r.db.messages[1].id == 0u);
  CHECK(r.db.messages[1].extended);
  CHECK(r.db.messages[2].id == 0x7FFu);
  CHECK_FALSE(r.db.messages[2].extended);
  CHECK(r.db.find_message("VECTOR__INDEPENDENT_SIG_MSG") == nullptr);
  // Skipped by its name, whatever id a tool gave it (FORD_CADS.dbc of opendbc: 0x40000000).
  CHECK(parse_dbc("BO_ 1073741824 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n"
                  " SG_ Orphan : 0|8@1+ (1,0) [0|0] \"\" X\n")
            .ok());
}

TEST_CASE("reading goes on after a bad statement and reports all errors", "[dbc]") {
  const std::string text =
      "BO_ 100 M: 8 ECU\n"                     // 1
      " SG_ A : 0 8@1+ (1,0) [0|0] \"\" X\n"   // 2: bad
      " SG_ B : 8|8@1+ (1,0) [0|0] \"\" X\n"   // 3
      "BO_ x N: 8 ECU\n"                       // 4: bad
      " SG_ C : 0|8@1+ (1,0) [0|0] \"\" X\n"   // 5: belongs to the bad BO_
      "FOO bar;\n"                             // 6: bad
      "CM_ BO_ 100 \"first line\n"             // 7
      "second \\\"line\\\"\";\n"               // 8
      "CM_ SG_ 100 B \"missing semicolon\"\n"  // 9: read without its ';'
      "VAL_ 100 B 1 \"one\" 2 ;\n"             // 10: bad
      "BA_ \"GenMsgCycleTime\" BO_ 100 25;\n"  // 11
      "BA_DEF_ BO_ \"Forgot\" INT 0 10\n"      // 12: bad
      "BO_ 200 Last: 8 ECU\n"                  // 13
      " SG_ D : 0|8@1+ (1,0) [0|0] \"\" X\n";  // 14
  check_errors(text, {{2, 12, "expected '|' after start bit"},
                      {4, 5, "expected message id"},
                      {6, 1, "expected a DBC keyword"},
                      {9, 34, "expected ';' at the end of the CM_ statement"},
                      {10, 22, "expected description in quotes after value"},
                      {12, 30, "expected ';' at the end of the BA_DEF_ statement"}});
  const DbcParseResult r = parse_dbc(text);
  REQUIRE(r.db.messages.size() == 2);
  const DbcMessage& m = r.db.messages[0];
  REQUIRE(m.signals.size() == 1);
  CHECK(m.signals[0].name == "B");
  CHECK(m.signals[0].comment == "missing semicolon");  // read up to the end of its line
  CHECK(m.signals[0].value_descriptions.empty());
  CHECK(m.comment == "first line\nsecond \"line\"");
  CHECK(m.cycle_time_ms == 25);
  CHECK(r.db.messages[1].name == "Last");
  CHECK(r.db.messages[1].line == 13);
  REQUIRE(r.db.messages[1].signals.size() == 1);
  CHECK(r.db.messages[1].signals[0].line == 14);
}

TEST_CASE("an unterminated string is reported where it opens", "[dbc]") {
  check_errors(
      "BO_ 100 M: 8 ECU\n"
      "BA_ \"GenMsgCycleTime\" BO_ 100 25;\n"
      "CM_ BO_ 100 \"never closed;\n",
      {{3, 13, "expected '\"' to close the string opened here"}});
  check_errors("VERSION \"1\n", {{1, 9, "expected '\"' to close the string"}});
}

TEST_CASE("parse_dbc survives truncated and mangled input", "[dbc]") {
  // What the fuzzer does, in small: every prefix and random byte changes, checking that each
  // reported position lies inside the text.
  auto check_positions = [](const std::string& text) {
    const DbcParseResult r = parse_dbc(text);
    const auto lines = 1 + std::count(text.begin(), text.end(), '\n');
    for (const DbcError& e : r.errors) {
      REQUIRE(e.line >= 1);
      REQUIRE(e.line <= lines);
      REQUIRE(e.column >= 1);
      REQUIRE(!e.message.empty());
    }
    return r.errors.size();
  };
  std::size_t prefixes_with_errors = 0;
  for (std::size_t n = 0; n <= kSample.size(); ++n) {
    if (check_positions(kSample.substr(0, n)) > 0) ++prefixes_with_errors;
  }
  CHECK(prefixes_with_errors > 0);
  std::mt19937 rng(12345);
  std::uniform_int_distribution<std::size_t> where(0, kSample.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 2000; ++i) {
    std::string text = kSample;
    for (int k = 0; k < 4; ++k) text[where(rng)] = static_cast<char>(byte(rng));
    check_positions(text);
  }
}
