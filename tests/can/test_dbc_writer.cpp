// The DBC writer: parse_dbc(format_dbc(db)) == db.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <string>

#include "dbc_test_helpers.hpp"
#include "tcestd/can/dbc.hpp"

using namespace dbc_test;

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
