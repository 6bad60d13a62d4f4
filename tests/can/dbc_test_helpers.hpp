// What the DBC tests share: reading a file of the real data, the errors as text, the
// comparison of two databases, the check of expected errors, lookups that require their
// message or signal, and a sample text with one of each statement kind.
#pragma once

#include <catch2/catch.hpp>

#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tcestd/can/dbc.hpp"

namespace dbc_test {

using tcestd::can::ByteOrder;
using tcestd::can::DbcDatabase;
using tcestd::can::DbcError;
using tcestd::can::DbcMessage;
using tcestd::can::DbcParseResult;
using tcestd::can::DbcSignal;
using tcestd::can::format_dbc;
using tcestd::can::parse_dbc;

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  INFO("reading " << path);
  REQUIRE(in.good());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string real_dbc(const char* name) {
  return read_text(std::string(TCESTD_SHARED_DIR) + "/data/real/dbc/" + name);
}

inline std::string describe(const std::vector<DbcError>& errors) {
  std::ostringstream ss;
  for (const DbcError& e : errors) ss << e.line << ':' << e.column << ": " << e.message << '\n';
  return ss.str();
}

// Equality of everything a DBC carries; the line fields are where a statement stood in one
// particular text, so they are left out.
inline void check_same(const DbcDatabase& a, const DbcDatabase& b) {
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

inline void check_errors(const std::string& dbc, const std::vector<ExpectedError>& expected) {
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
inline const std::string kSample = R"DBC(VERSION "1.2 test"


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

inline const DbcMessage& message_named(const DbcParseResult& r, const char* name) {
  const DbcMessage* m = r.db.find_message(name);
  INFO("message " << name << "; errors:\n" << describe(r.errors));
  REQUIRE(m != nullptr);
  return *m;
}

inline const DbcSignal& signal_named(const DbcMessage& m, const char* name) {
  const DbcSignal* s = m.find_signal(name);
  INFO("signal " << name << " of " << m.name);
  REQUIRE(s != nullptr);
  return *s;
}

}  // namespace dbc_test
