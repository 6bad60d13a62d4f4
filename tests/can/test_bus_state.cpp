#include <catch2/catch.hpp>

#include "tcestd/can/bus_state.hpp"
#include "tcestd/can/candump_log.hpp"

using namespace tcestd::can;

namespace {
// The error frame of one candump line, as the kernel would deliver it.
Frame error_frame(const char* text) {
  LogRecord r;
  const LineResult res = parse_log_line(text, r);
  REQUIRE(res.status == LineStatus::kFrame);
  REQUIRE(r.frame.kind == FrameKind::kError);
  return r.frame;
}
}  // namespace

TEST_CASE("controller problems move the state to warning and passive, and back") {
  BusErrorState s;
  CHECK(apply_error_frame(error_frame("(1.000000) can0 20000004#0008000000000000"), s));
  CHECK(s.state == BusState::kErrorWarning);
  CHECK(apply_error_frame(error_frame("(1.000000) can0 20000004#0020000000000000"), s));
  CHECK(s.state == BusState::kErrorPassive);
  CHECK_FALSE(apply_error_frame(error_frame("(1.000000) can0 20000004#0010000000000000"), s));
  CHECK(apply_error_frame(error_frame("(1.000000) can0 20000004#0040000000000000"), s));
  CHECK(s.state == BusState::kErrorActive);
  CHECK(s.error_frames == 4);
}

TEST_CASE("bus-off is counted once per entry and left by a restart") {
  BusErrorState s;
  CHECK(apply_error_frame(error_frame("(1.000000) can0 20000040#0000000000000000"), s));
  CHECK(s.state == BusState::kBusOff);
  CHECK_FALSE(apply_error_frame(error_frame("(1.000000) can0 20000040#0000000000000000"), s));
  CHECK(s.bus_off_events == 1);
  CHECK(apply_error_frame(error_frame("(1.000000) can0 20000100#0000000000000000"), s));
  CHECK(s.state == BusState::kErrorActive);
  CHECK(s.restarts == 1);
  CHECK(apply_error_frame(error_frame("(1.000000) can0 20000040#0000000000000000"), s));
  CHECK(s.bus_off_events == 2);
}

TEST_CASE("a frame announcing bus-off and restart together leaves the controller off") {
  BusErrorState s;
  apply_error_frame(error_frame("(1.000000) can0 20000140#0000000000000000"), s);
  CHECK(s.state == BusState::kBusOff);
}

TEST_CASE("error counters and controller RX overflows are read from the payload") {
  BusErrorState s;
  apply_error_frame(error_frame("(1.000000) can0 20000204#0001000000000A05"), s);
  CHECK(s.tx_errors == 10);
  CHECK(s.rx_errors == 5);
  CHECK(s.controller_rx_overflows == 1);
  CHECK(s.state == BusState::kErrorActive);
}

TEST_CASE("protocol errors are counted without changing the state; data frames are ignored") {
  BusErrorState s;
  CHECK_FALSE(apply_error_frame(error_frame("(1.000000) can0 20000088#0000000000000000"), s));
  CHECK(s.protocol_errors == 1);
  Frame data;
  data.id = 0x40;
  CHECK_FALSE(apply_error_frame(data, s));
  CHECK(s.error_frames == 1);
}

TEST_CASE("a short error frame (from a log) reads as zero details, not past its length") {
  Frame f;
  f.kind = FrameKind::kError;
  f.id = err::kCrtl | err::kCnt;
  f.len = 2;
  f.data[1] = crtl::kTxPassive;
  f.data[6] = 99;  // beyond len: must not be read
  BusErrorState s;
  apply_error_frame(f, s);
  CHECK(s.state == BusState::kErrorPassive);
  CHECK(s.tx_errors == 0);
}

TEST_CASE("every state has a name") {
  for (int i = 0; i <= 7; ++i) CHECK(std::string(bus_state_name(static_cast<BusState>(i))) != "");
  CHECK(std::string(bus_state_name(BusState::kBusOff)) == "bus-off");
}
