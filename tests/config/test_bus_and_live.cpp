// The keys of running on a bus: interface names, output identifiers, the tick trigger, live.
#include "config_test_support.hpp"

TEST_CASE("interface names follow the kernel's rule and are listed once", "[config]") {
  const std::string rule =
      "expected an interface name of 1 to 15 bytes, not '.' or '..', without '/', ':' or "
      "whitespace, for ";
  for (const std::string bad : {"../etc", "\"can 0\"", "can0123456789abc", "\".\"", "\"..\"",
                                "\"can0:1\"", "\"\"", "\"can\\t0\"", "\"can\\00\""}) {
    INFO(bad);
    const std::string t = mutate("  interfaces: [can0]", "  interfaces: [can0, " + bad + "]");
    const auto e = one_error(t, rule + "'can.interfaces[1]'");
    CHECK(e.line == line_of(t, "  interfaces: [can0, "));
    CHECK(e.column == 22);
    const std::string o = mutate("  interface: can0", "  interface: " + bad);
    CHECK(one_error(o, rule + "'outputs.interface'").line == line_of(o, "  interface: " + bad));
  }
  one_error(mutate("  interfaces: [can0]", "  interfaces: [can0, [can1]]"),
            rule + "'can.interfaces[1]'");
  CHECK(
      one_error(mutate("  interfaces: [can0]", "  interfaces: [../etc]"), "got '../etc'").column ==
      16);
  // A control byte or a NUL is shown as \xHH: the message keeps its closing quote.
  const auto nul =
      one_error(mutate("  interfaces: [can0]", "  interfaces: [\"can\\0x\"]"), "got 'can\\x00x'");
  CHECK(nul.message.find('\0') == std::string::npos);
  one_error(mutate("  interfaces: [can0]", "  interfaces: [\"can\\t0\"]"), "got 'can\\x090'");
  // 15 bytes, and every other byte the kernel allows.
  const auto ok = load_config_text(
      mutate("  interfaces: [can0]", "  interfaces: [can0, can0123456789ab, vcan-x_1.2, \"c@n#\"]"),
      kExample);
  for (const auto& e : ok.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(ok.ok());
  CHECK(ok.config.interfaces ==
        std::vector<std::string>{"can0", "can0123456789ab", "vcan-x_1.2", "c@n#"});
  const std::string t = mutate("  interfaces: [can0]", "  interfaces: [can0, can1, can0]");
  const auto e = one_error(t,
                           "interface 'can0' is listed twice in 'can.interfaces' (first at "
                           "line " +
                               std::to_string(line_of(t, "  interfaces:")) + ", column 16)");
  CHECK(e.column == 28);
}

TEST_CASE("output identifiers must not collide with inputs", "[config]") {
  one_error(mutate("  base_id: 0x6A0", "  base_id: 0x0AE"), "collide with the frame of input");
  one_error(mutate("  base_id: 0x6A0", "  base_id: 0x7FE"), "must fit in 11 bits");
  // Six frames (BUS at base_id + 4, FRICTION at + 5): 0x0AB..0x0B0 reaches WHEEL_SPEEDS,
  // 0x7FB..0x800 overflows.
  one_error(mutate("  base_id: 0x6A0", "  base_id: 0x0AB"), "'outputs.base_id'..+5 collide");
  one_error(mutate("  base_id: 0x6A0", "  base_id: 0x7FB"), "'outputs.base_id' + 5 must fit");
  CHECK(load_config_text(mutate("  base_id: 0x6A0", "  base_id: 0x0AA"), kExample).ok());
}

TEST_CASE("the live keys: can.fd, tick.trigger_timeout_ms, live", "[config]") {
  const auto def = load_config(kExample);
  REQUIRE(def.ok());
  CHECK_FALSE(def.config.can_fd);
  CHECK(def.config.tick.trigger_timeout() == 10 * def.config.tick.period_ns);
  CHECK_FALSE(def.config.live.lock_memory);
  CHECK(def.config.live.realtime_priority == 0);
  std::string t = mutate("  interfaces: [can0]", "  interfaces: [can0]\n  fd: true");
  t = replace_in(t, "  max_gap_s: 5", "  max_gap_s: 5\n  trigger_timeout_ms: 250");
  t += "\nlive:\n  lock_memory: true\n  realtime_priority: 40\n  restart_bus_off: true\n"
       "  state_save_period_s: 15.5\n  rx_buffer_bytes: 0x100000\n";
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) INFO(e.to_string());
  REQUIRE(res.ok());
  CHECK(res.config.can_fd);
  CHECK(res.config.tick.trigger_timeout() == 250'000'000);
  CHECK(res.config.live.lock_memory);
  CHECK(res.config.live.realtime_priority == 40);
  CHECK(res.config.live.restart_bus_off);
  CHECK(def.config.live.state_save_period_s == 60.0);
  CHECK(res.config.live.state_save_period_s == 15.5);
  CHECK(def.config.live.rx_buffer_bytes == 0);
  CHECK(res.config.live.rx_buffer_bytes == 0x100000);
  one_error(example_text() + "\nlive:\n  realtime_priority: 100\n", "expected an integer 0..99");
  // file:line:col of the value, and what was expected.
  const auto e = one_error(example_text() + "\nlive:\n  state_save_period_s: 0\n",
                           "expected a positive number for 'live.state_save_period_s', got 0");
  CHECK(e.line > 200);
  one_error(example_text() + "\nlive:\n  state_save_period_s: .nan\n",
            "expected a finite number for 'live.state_save_period_s'");
  one_error(example_text() + "\nlive:\n  rx_buffer_bytes: 1000000000\n",
            "expected an integer 0..268435456 for 'live.rx_buffer_bytes'");
  one_error(example_text() + "\nlive:\n  lock_memroy: true\n", "unknown key 'lock_memroy'");
}

TEST_CASE("a trigger frame is named by message or id", "[config]") {
  auto res = load_config_text(
      mutate("  # trigger: {message: WHEEL_SPEEDS}", "  trigger: {message: WHEEL_SPEEDS}"),
      kExample);
  REQUIRE(res.ok());
  REQUIRE(res.config.tick.triggered);
  REQUIRE(res.config.tick.trigger_id == 0x0B0);
  one_error(
      mutate("  # trigger: {message: WHEEL_SPEEDS}", "  trigger: {message: WHEEL_SPEEDS, id: 3}"),
      "exactly one of 'message' or 'id'");
}

TEST_CASE("logging.level: a level name, refused at its place otherwise", "[config]") {
  const auto def = load_config(kExample);
  REQUIRE(def.ok());
  CHECK_FALSE(def.config.logging.level_given);
  CHECK(def.config.logging.level == tcestd::config::LogLevel::kInfo);
  const auto res = load_config_text(example_text() + "\nlogging:\n  level: off\n", kExample);
  REQUIRE(res.ok());
  CHECK(res.config.logging.level_given);
  CHECK(res.config.logging.level == tcestd::config::LogLevel::kOff);
  const std::string loud = example_text() + "\nlogging:\n  level: loud\n";
  const auto e = one_error(loud,
                           "expected one of trace | debug | info | warning | error | off "
                           "for 'logging.level', got 'loud'");
  CHECK(e.line == line_of(loud, "  level: loud"));
  CHECK(e.column == 10);
  one_error(example_text() + "\nlogging:\n  levle: info\n", "unknown key 'levle'");
  one_error(example_text() + "\nlogging:\n  level: [info]\n",
            "expected a string for 'logging.level'");
}
