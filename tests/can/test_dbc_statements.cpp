// The DBC reader on hand-written texts: every statement kind, line endings, byte order mark,
// units that are not UTF-8 and the number forms real files use.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "dbc_test_helpers.hpp"
#include "tcestd/can/dbc.hpp"

using namespace dbc_test;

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
