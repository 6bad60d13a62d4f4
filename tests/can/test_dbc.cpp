// Tests of the DBC reader and writer: every statement kind on hand-written texts, the position
// and wording of each kind of error, parse(format(db)) == db, and the real opendbc files.
#include "tcestd/can/dbc.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using tcestd::can::ByteOrder;
using tcestd::can::DbcDatabase;
using tcestd::can::DbcError;
using tcestd::can::DbcMessage;
using tcestd::can::DbcParseResult;
using tcestd::can::DbcSignal;
using tcestd::can::format_dbc;
using tcestd::can::parse_dbc;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  INFO("reading " << path);
  REQUIRE(in.good());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string real_dbc(const char* name) {
  return read_text(std::string(TCESTD_SHARED_DIR) + "/data/real/dbc/" + name);
}

std::string describe(const std::vector<DbcError>& errors) {
  std::ostringstream ss;
  for (const DbcError& e : errors) ss << e.line << ':' << e.column << ": " << e.message << '\n';
  return ss.str();
}

// Equality of everything a DBC carries; the line fields are where a statement stood in one
// particular text, so they are left out.
void check_same(const DbcDatabase& a, const DbcDatabase& b) {
  CHECK(a.version == b.version);
  CHECK(a.nodes == b.nodes);
  REQUIRE(a.messages.size() == b.messages.size());
  for (std::size_t i = 0; i < a.messages.size(); ++i) {
    const DbcMessage& x = a.messages[i];
    const DbcMessage& y = b.messages[i];
    INFO("message " << x.name);
    CHECK(x.id == y.id);
    CHECK(x.extended == y.extended);
    CHECK(x.name == y.name);
    CHECK(x.length == y.length);
    CHECK(x.transmitter == y.transmitter);
    CHECK(x.cycle_time_ms == y.cycle_time_ms);
    CHECK(x.comment == y.comment);
    REQUIRE(x.signals.size() == y.signals.size());
    for (std::size_t k = 0; k < x.signals.size(); ++k) {
      const DbcSignal& s = x.signals[k];
      const DbcSignal& t = y.signals[k];
      INFO("signal " << s.name);
      CHECK(s.name == t.name);
      CHECK(s.layout.start_bit == t.layout.start_bit);
      CHECK(s.layout.length == t.layout.length);
      CHECK(s.layout.order == t.layout.order);
      CHECK(s.layout.is_signed == t.layout.is_signed);
      CHECK(s.layout.factor == t.layout.factor);  // exact: the writer must round-trip doubles
      CHECK(s.layout.offset == t.layout.offset);
      CHECK(s.minimum == t.minimum);
      CHECK(s.maximum == t.maximum);
      CHECK(s.unit == t.unit);
      CHECK(s.receivers == t.receivers);
      CHECK(s.is_multiplexor == t.is_multiplexor);
      CHECK(s.is_multiplexed == t.is_multiplexed);
      CHECK(s.multiplex_value == t.multiplex_value);
      CHECK(s.comment == t.comment);
      CHECK(s.value_descriptions == t.value_descriptions);
    }
  }
}

struct ExpectedError {
  int line;
  int column;
  const char* text;  // part of the message
};

void check_errors(const std::string& dbc, const std::vector<ExpectedError>& expected) {
  const DbcParseResult r = parse_dbc(dbc);
  INFO("errors:\n" << describe(r.errors));
  REQUIRE(r.errors.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    CHECK(r.errors[i].line == expected[i].line);
    CHECK(r.errors[i].column == expected[i].column);
    CHECK_THAT(r.errors[i].message, Catch::Matchers::Contains(expected[i].text));
  }
}

// One of each statement kind. Line numbers matter to the checks of `line` below.
const std::string kSample = R"DBC(VERSION "1.2 test"


NS_ :
	NS_DESC_
	CM_
	BA_DEF_
	BA_
	VAL_
	SIG_VALTYPE_

BS_:

BU_: ECU1 ECU2 Vector__XXX GW

VAL_TABLE_ GearTable 3 "Drive" 2 "Neutral" 1 "Reverse" 0 "Park" ;

BO_ 100 IntelFrame: 8 ECU1
 SG_ Speed : 0|16@1+ (0.01,0) [0|655.35] "km/h" ECU2,GW
 SG_ Temp : 16|8@1- (0.5,-40) [-104|23.5] "°C"  ECU2
 SG_ Tiny : 24|8@1+ (1E-005,+0) [-3.4e+38|3.4E+38] "" Vector__XXX
 SG_ Gear : 32|2@1+ (1,0) [0|3] "" GW

BO_ 2147484160 MotorolaFrame: 6 ECU2
 SG_ Whl : 7|15@0+ (0.01,0) [0|327.67] "rad/s" ECU1
 SG_ Torque : 23|12@0- (2,-1.5) [-4096|4094] "Nm" ECU1, GW

BO_ 300 Muxed: 8 Vector__XXX
 SG_ Mode M : 0|8@1+ (1,0) [0|0] "" ECU1
 SG_ A m0 : 8|16@1+ (1,0) [0|0] "" ECU1
 SG_ B m1 : 8|16@1- (1,0) [0|0] "" ECU1
 SG_ Sub m2M : 24|4@1+ (1,0) [0|0] "" ECU1

BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX
 SG_ Orphan : 0|8@1+ (1,0) [0|0] "" Vector__XXX

BO_TX_BU_ 100 : ECU1,GW;

CM_ "Global comment, no field for it";
CM_ BU_ ECU1 "The first ECU";
CM_ BO_ 100 "Intel frame
spanning two lines with \"quotes\" and a \\ backslash";
CM_ SG_ 100 Speed "Vehicle speed";
CM_ SG_ 3221225472 Orphan "independent signal";
BA_DEF_ BO_ "GenMsgCycleTime" INT 0 65535;
BA_DEF_ SG_ "GenSigStartValue" INT 0 100000;
BA_DEF_ "BusType" STRING ;
BA_DEF_ BO_ "VFrameFormat" ENUM "StandardCAN","ExtendedCAN";
BA_DEF_DEF_ "GenMsgCycleTime" 0;
BA_DEF_DEF_ "BusType" "";
BA_ "BusType" "CAN FD";
BA_ "GenMsgCycleTime" BO_ 100 20;
BA_ "GenMsgCycleTime" BO_ 2147484160 10;
BA_ "VFrameFormat" BO_ 2147484160 1;
BA_ "GenSigStartValue" SG_ 100 Speed 5;
BA_ "NodeLayerModules" BU_ ECU1 "x.dll";
BA_ "GenMsgCycleTime" BO_ 3221225472 0;
VAL_ 100 Gear 3 "Drive" 2 "Neutral" 1 "Reverse" 0 "Park" ;
VAL_ 2147484160 Torque -1 "invalid" 0 "zero";
SIG_VALTYPE_ 100 Speed : 0;
EV_ EnvVar: 0 [0|100] "" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;
VAL_ EnvVar 0 "off" 1 "on";
SIG_GROUP_ 100 Grp 1 : Speed Temp;
SG_MUL_VAL_ 300 Sub Mode 2-2;
CAT_DEF_ 1 "cat" 0;
)DBC";

}  // namespace

TEST_CASE("parse_dbc reads every statement kind of a small database", "[dbc]") {
  const DbcParseResult r = parse_dbc(kSample);
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  const DbcDatabase& db = r.db;
  CHECK(db.version == "1.2 test");
  // Vector__XXX is DBC's "no node", not a node.
  CHECK(db.nodes == std::vector<std::string>{"ECU1", "ECU2", "GW"});
  // The independent-signals pseudo-message is skipped, and so are the statements naming it.
  REQUIRE(db.messages.size() == 3);
  CHECK(db.signal_count() == 10);

  SECTION("Intel frame: sign, factor/offset, min/max, unit, receivers, comments, VAL_") {
    const DbcMessage* m = db.find_message("IntelFrame");
    REQUIRE(m != nullptr);
    CHECK(m->id == 100);
    CHECK_FALSE(m->extended);
    CHECK(m->length == 8);
    CHECK(m->transmitter == "ECU1");
    CHECK(m->line == 18);
    CHECK(m->cycle_time_ms == 20);
    CHECK(m->comment == "Intel frame\nspanning two lines with \"quotes\" and a \\ backslash");

    const DbcSignal* speed = m->find_signal("Speed");
    REQUIRE(speed != nullptr);
    CHECK(speed->line == 19);
    CHECK(speed->layout.start_bit == 0);
    CHECK(speed->layout.length == 16);
    CHECK(speed->layout.order == ByteOrder::kIntel);
    CHECK_FALSE(speed->layout.is_signed);
    CHECK(speed->layout.factor == 0.01);
    CHECK(speed->layout.offset == 0.0);
    CHECK(speed->minimum == 0.0);
    CHECK(speed->maximum == 655.35);
    CHECK(speed->unit == "km/h");
    CHECK(speed->receivers == std::vector<std::string>{"ECU2", "GW"});
    CHECK(speed->comment == "Vehicle speed");
    CHECK_FALSE(speed->is_multiplexor);
    CHECK_FALSE(speed->is_multiplexed);

    const DbcSignal* temp = m->find_signal("Temp");
    REQUIRE(temp != nullptr);
    CHECK(temp->layout.is_signed);
    CHECK(temp->layout.factor == 0.5);
    CHECK(temp->layout.offset == -40.0);
    CHECK(temp->minimum == -104.0);
    CHECK(temp->maximum == 23.5);
    CHECK(temp->unit == "°C");
    CHECK(temp->unit.size() == 3);  // the UTF-8 degree sign is two bytes, kept as they are

    const DbcSignal* tiny = m->find_signal("Tiny");
    REQUIRE(tiny != nullptr);
    CHECK(tiny->layout.factor == 1e-5);
    CHECK(tiny->minimum == -3.4e38);
    CHECK(tiny->maximum == 3.4e38);
    CHECK(tiny->receivers.empty());

    const DbcSignal* gear = m->find_signal("Gear");
    REQUIRE(gear != nullptr);
    CHECK(gear->value_descriptions ==
          std::map<std::int64_t, std::string>{
              {0, "Park"}, {1, "Reverse"}, {2, "Neutral"}, {3, "Drive"}});
    CHECK(m->find_signal("Nope") == nullptr);
  }

  SECTION("Motorola frame with an extended id") {
    const DbcMessage* m = db.find_message(0x200, true);
    REQUIRE(m != nullptr);
    CHECK(m->name == "MotorolaFrame");
    CHECK(m->extended);
    CHECK(m->id == 0x200);  // bit 31 stripped
    CHECK(db.find_message(0x200, false) == nullptr);
    CHECK(m->length == 6);
    CHECK(m->cycle_time_ms == 10);
    const DbcSignal* whl = m->find_signal("Whl");
    REQUIRE(whl != nullptr);
    CHECK(whl->layout.order == ByteOrder::kMotorola);
    CHECK(whl->layout.start_bit == 7);
    CHECK(whl->layout.length == 15);
    const DbcSignal* torque = m->find_signal("Torque");
    REQUIRE(torque != nullptr);
    CHECK(torque->layout.order == ByteOrder::kMotorola);
    CHECK(torque->layout.is_signed);
    CHECK(torque->layout.factor == 2.0);
    CHECK(torque->layout.offset == -1.5);
    CHECK(torque->receivers == std::vector<std::string>{"ECU1", "GW"});
    CHECK(torque->value_descriptions ==
          std::map<std::int64_t, std::string>{{-1, "invalid"}, {0, "zero"}});
  }

  SECTION("multiplexor and multiplexed signals") {
    const DbcMessage* m = db.find_message(300, false);
    REQUIRE(m != nullptr);
    CHECK(m->transmitter.empty());  // Vector__XXX
    CHECK(m->cycle_time_ms == 0);
    const DbcSignal* mode = m->find_signal("Mode");
    const DbcSignal* a = m->find_signal("A");
    const DbcSignal* b = m->find_signal("B");
    const DbcSignal* sub = m->find_signal("Sub");
    REQUIRE((mode && a && b && sub));
    CHECK(mode->is_multiplexor);
    CHECK_FALSE(mode->is_multiplexed);
    CHECK(a->is_multiplexed);
    CHECK(a->multiplex_value == 0);
    CHECK_FALSE(a->is_multiplexor);
    CHECK(b->is_multiplexed);
    CHECK(b->multiplex_value == 1);
    CHECK(sub->is_multiplexed);
    CHECK(sub->is_multiplexor);
    CHECK(sub->multiplex_value == 2);
  }

  SECTION("lookups") {
    CHECK(db.find_message("VECTOR__INDEPENDENT_SIG_MSG") == nullptr);
    CHECK(db.find_message("Missing") == nullptr);
    CHECK(db.find_message(100, true) == nullptr);
  }
}

TEST_CASE("parse_dbc accepts CRLF line endings and a UTF-8 byte order mark", "[dbc]") {
  std::string crlf = "\xEF\xBB\xBF";
  for (const char c : kSample) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const DbcParseResult lf = parse_dbc(kSample);
  const DbcParseResult r = parse_dbc(crlf);
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  check_same(r.db, lf.db);
  // The multi-line comment keeps a plain '\n', not "\r\n".
  CHECK(r.db.messages[0].comment == lf.db.messages[0].comment);
  CHECK(r.db.messages[0].line == 18);

  // Columns on line 1 do not count the byte order mark.
  const DbcParseResult bad = parse_dbc(
      "\xEF\xBB\xBF"
      "BO_ x");
  REQUIRE(bad.errors.size() == 1);
  CHECK(bad.errors[0].line == 1);
  CHECK(bad.errors[0].column == 5);
}

TEST_CASE("parse_dbc keeps units that are not UTF-8", "[dbc]") {
  // Files from Windows tools carry Windows-1252 bytes, e.g. 0xB0 for the degree sign.
  const DbcParseResult r = parse_dbc(
      "BO_ 1 M: 8 X\n"
      " SG_ T : 0|8@1+ (1,0) [0|0] \"\xB0"
      "C\" X\n");
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  CHECK(r.db.messages.at(0).signals.at(0).unit ==
        "\xB0"
        "C");
}

TEST_CASE("parse_dbc reads the number forms real files use", "[dbc]") {
  const DbcParseResult r = parse_dbc(
      "BO_ 1 M: 8 X\n"
      " SG_ A : 0|8@1+ (1E-005,-3.4e+38) [+5|-0.25] \"\" X\n"
      " SG_ B : 8|8@1+ (2.,.5) [-1e3|1.5E2] \"\" X\n"
      "VAL_ 1 A -2 \"minus two\" +3 \"three\" 9223372036854775807 \"max\";\n");
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  const DbcSignal& a = r.db.messages.at(0).signals.at(0);
  CHECK(a.layout.factor == 1e-5);
  CHECK(a.layout.offset == -3.4e38);
  CHECK(a.minimum == 5.0);
  CHECK(a.maximum == -0.25);
  CHECK(a.value_descriptions.at(-2) == "minus two");
  CHECK(a.value_descriptions.at(3) == "three");
  CHECK(a.value_descriptions.at(std::numeric_limits<std::int64_t>::max()) == "max");
  const DbcSignal& b = r.db.messages.at(0).signals.at(1);
  CHECK(b.layout.factor == 2.0);
  CHECK(b.layout.offset == 0.5);
  CHECK(b.minimum == -1000.0);
  CHECK(b.maximum == 150.0);
}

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

TEST_CASE("format_dbc writes text that parse_dbc reads back to the same database", "[dbc]") {
  SECTION("the sample") {
    const DbcParseResult first = parse_dbc(kSample);
    REQUIRE(first.ok());
    const std::string text = format_dbc(first.db);
    const DbcParseResult again = parse_dbc(text);
    INFO(text);
    INFO(describe(again.errors));
    REQUIRE(again.ok());
    check_same(again.db, first.db);
  }

  SECTION("a database built in code, with awkward values") {
    DbcDatabase db;
    db.version = "v \"2\"";
    db.nodes = {"A", "B"};
    DbcMessage m;
    m.id = 0x1FFFFFFF;
    m.extended = true;
    m.name = "Ext";
    m.length = 64;
    m.transmitter = "A";
    m.cycle_time_ms = 100000;  // above the usual 65535 range
    m.comment = "line 1\nline 2 \\ \"quoted\"";
    DbcSignal s;
    s.name = "Third";
    s.layout = {511, 1, ByteOrder::kMotorola, false, 1.0 / 3.0, -0.1};  // last bit of 64 bytes
    s.minimum = -1e-300;
    s.maximum = 1.7976931348623157e308;
    s.unit = "\xC2\xB5s \"x\"";
    s.receivers = {"B"};
    s.comment = "c";
    s.value_descriptions = {{std::numeric_limits<std::int64_t>::min(), "min"},
                            {-1, ""},
                            {std::numeric_limits<std::int64_t>::max(), "max"}};
    s.is_multiplexed = true;
    s.is_multiplexor = true;
    s.multiplex_value = 4294967295u;
    m.signals.push_back(s);
    DbcSignal t;
    t.name = "Mux";
    t.layout = {0, 64, ByteOrder::kIntel, true, 0.1, 0.0};
    t.is_multiplexor = true;
    m.signals.push_back(t);
    db.messages.push_back(m);
    DbcMessage std_msg;
    std_msg.id = 0x7FF;
    std_msg.name = "Std";
    std_msg.length = 0;
    db.messages.push_back(std_msg);

    const std::string text = format_dbc(db);
    const DbcParseResult r = parse_dbc(text);
    INFO(text);
    INFO(describe(r.errors));
    REQUIRE(r.ok());
    check_same(r.db, db);
  }
}

TEST_CASE("the Ford DBC from opendbc loads completely", "[dbc][real]") {
  const std::string text = real_dbc("ford_lincoln_base_pt.dbc");
  const DbcParseResult r = parse_dbc(text);
  INFO(describe(r.errors));
  REQUIRE(r.ok());
  // The file defines 331 BO_ lines and 2150 SG_ lines (grep -c '^BO_ ', grep -c '^ SG_ ');
  // shared/data/real/README.md says 368 and 7,770, which matches no count of definitions in it.
  CHECK(r.db.messages.size() == 331);
  CHECK(r.db.signal_count() == 2150);

  const DbcMessage* wheels = r.db.find_message(535, false);
  REQUIRE(wheels != nullptr);
  CHECK(wheels->name == "WheelSpeed");
  CHECK(wheels->length == 8);
  CHECK(wheels->transmitter == "ABS_ESC");
  CHECK(wheels->cycle_time_ms == 10);  // BA_ "GenMsgCycleTime" BO_ 535 10;
  const DbcSignal* fl = wheels->find_signal("WhlFl_W_Meas");
  REQUIRE(fl != nullptr);
  CHECK(fl->layout.start_bit == 6);
  CHECK(fl->layout.length == 15);
  CHECK(fl->layout.order == ByteOrder::kMotorola);
  CHECK_FALSE(fl->layout.is_signed);
  CHECK(fl->layout.factor == 0.01);
  CHECK(fl->layout.offset == 0.0);
  CHECK(fl->maximum == 327.65);
  CHECK(fl->unit == "rad/s");
  CHECK(fl->receivers.size() == 9);

  const DbcMessage* brake = r.db.find_message("BrakeSysFeatures");
  REQUIRE(brake != nullptr);
  CHECK(brake->id == 1045);
  CHECK(brake->cycle_time_ms == 20);  // BA_ "GenMsgCycleTime" BO_ 1045 20;
  const DbcSignal* fluid = brake->find_signal("BrkFluidLvl_D_Stat");
  REQUIRE(fluid != nullptr);
  CHECK(fluid->value_descriptions.size() == 4);
  CHECK(fluid->value_descriptions.at(1) == "Low");

  // BO_ 2612224016 = 0x9BB36010: an extended id.
  const DbcMessage* ext = r.db.find_message("PARSEDPushPCMtoGWM_ECG");
  REQUIRE(ext != nullptr);
  CHECK(ext->extended);
  CHECK(ext->id == 0x1BB36010u);

  const DbcMessage* edge = r.db.find_message(133, false);
  REQUIRE(edge != nullptr);
  CHECK(edge->comment == "Seen on Ford Edge MK2");

  std::size_t with_cycle_time = 0;
  for (const DbcMessage& m : r.db.messages) with_cycle_time += m.cycle_time_ms > 0 ? 1 : 0;
  CHECK(with_cycle_time > 100);

  SECTION("and survives format_dbc unchanged") {
    const DbcParseResult again = parse_dbc(format_dbc(r.db));
    INFO(describe(again.errors));
    REQUIRE(again.ok());
    check_same(again.db, r.db);
  }
}

TEST_CASE("the Toyota DBCs from opendbc load without errors", "[dbc][real]") {
  struct Expected {
    const char* file;
    std::size_t messages;
    std::size_t signals;
  };
  for (const Expected& e :
       {Expected{"_toyota_2017.dbc", 50, 310}, Expected{"_toyota_adas_standard.dbc", 5, 36},
        Expected{"toyota_new_mc_pt.dbc", 3, 7}, Expected{"toyota_2017_ref_pt.dbc", 143, 1315}}) {
    INFO(e.file);
    const DbcParseResult r = parse_dbc(real_dbc(e.file));
    INFO(describe(r.errors));
    CHECK(r.ok());
    CHECK(r.db.messages.size() == e.messages);
    CHECK(r.db.signal_count() == e.signals);
    const DbcParseResult again = parse_dbc(format_dbc(r.db));
    CHECK(again.ok());
    check_same(again.db, r.db);
  }

  const DbcParseResult toyota = parse_dbc(real_dbc("_toyota_2017.dbc"));
  const DbcMessage* wheels = toyota.db.find_message("WHEEL_SPEEDS");
  REQUIRE(wheels != nullptr);
  CHECK(wheels->id == 170);
  const DbcSignal* fr = wheels->find_signal("WHEEL_SPEED_FR");
  REQUIRE(fr != nullptr);
  CHECK(fr->layout.start_bit == 6);
  CHECK(fr->layout.length == 15);
  CHECK(fr->layout.order == ByteOrder::kMotorola);
  CHECK(fr->layout.factor == 0.01);
  CHECK(fr->layout.offset == -67.67);
  CHECK(fr->unit == "km/h");

  // Ids above 0x7FF without the extended flag (0x4014xxxx, Toyota's gateway frames) are kept as
  // written, as opendbc and cantools do.
  const DbcParseResult ref = parse_dbc(real_dbc("toyota_2017_ref_pt.dbc"));
  const DbcMessage* gateway = ref.db.find_message("BDB1F01_14");
  REQUIRE(gateway != nullptr);
  CHECK(gateway->id == 1075054137u);
  CHECK_FALSE(gateway->extended);
  const DbcMessage* engine = ref.db.find_message(705, false);
  REQUIRE(engine != nullptr);
  const DbcSignal* torque = engine->find_signal("ETQREAL");
  REQUIRE(torque != nullptr);
  CHECK(torque->layout.is_signed);
  CHECK(torque->layout.factor == 0.03125);
  CHECK(torque->unit == "Nm");
}

// ---- what real files contain (docs/dbc.md) ------------------------------------------------------
// Each departure is reported with its position and the messages it concerns, and the reader
// goes on with what it could read: the configuration loader decides which of them refuse the
// file (tests/config/test_config.cpp).

namespace {

const DbcMessage& message_named(const DbcParseResult& r, const char* name) {
  const DbcMessage* m = r.db.find_message(name);
  INFO("message " << name << "; errors:\n" << describe(r.errors));
  REQUIRE(m != nullptr);
  return *m;
}

const DbcSignal& signal_named(const DbcMessage& m, const char* name) {
  const DbcSignal* s = m.find_signal(name);
  INFO("signal " << name << " of " << m.name);
  REQUIRE(s != nullptr);
  return *s;
}

}  // namespace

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

TEST_CASE("every DBC of the corpus and of the real data loads with its counted warnings",
          "[dbc][real]") {
  // tests/dbc/corpus_warnings.txt: the committed count per file; a file of the corpus missing
  // from it fails too.
  std::ifstream table(std::string(TCESTD_SOURCE_DIR) + "/tests/dbc/corpus_warnings.txt");
  REQUIRE(table.good());
  std::map<std::string, std::size_t> expected;
  std::string line;
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string file;
    std::size_t count = 0;
    REQUIRE(ss >> file >> count);
    expected[file] = count;
  }
  std::size_t corpus_files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(TCESTD_SHARED_DIR) + "/data/dbc-corpus")) {
    if (entry.path().extension() != ".dbc") continue;
    ++corpus_files;
    CHECK(expected.count("dbc-corpus/" + entry.path().filename().string()) == 1);
  }
  CHECK(corpus_files == 42);
  for (const auto& [file, count] : expected) {
    const DbcParseResult r = parse_dbc(read_text(std::string(TCESTD_SHARED_DIR) + "/data/" + file));
    INFO(file << ":\n" << describe(r.errors));
    CHECK(r.errors.size() == count);
    CHECK(!r.db.messages.empty());
    // What was kept never reads past its frame.
    for (const DbcMessage& m : r.db.messages)
      for (const DbcSignal& s : m.signals)
        CHECK(tcestd::can::layout_error(s.layout, m.length) == nullptr);
  }
}
