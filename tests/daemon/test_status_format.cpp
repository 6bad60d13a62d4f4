// The status snapshot's hand-over (StatusBoard) and its two replies (status_format.hpp),
// without a socket.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
#include <utility>

#include "../../daemon/src/json_tree.hpp"
#include "tcestd/daemon/state_json.hpp"
#include "tcestd/daemon/status_board.hpp"
#include "tcestd/daemon/status_format.hpp"
#include "tcestd/estimators/outputs.hpp"

using namespace tcestd::daemon;

namespace {

StatusSnapshot sample() {
  StatusSnapshot s;
  std::snprintf(s.version, sizeof s.version, "9.9.9");
  std::snprintf(s.config_path, sizeof s.config_path, "/etc/tcestd/a\"b.yaml");
  std::snprintf(s.config_sha256, sizeof s.config_sha256, "%064d", 7);
  s.pid = 42;
  s.started_ns = 1'000'000'000;
  s.period_ns = 10'000'000;
  s.ticks = 1234;
  s.timer_wakes = 1240;
  s.overruns = 3;
  s.last_tick_ns = 11'000'000'000;
  s.x_ct_m = {0.0012345, 0.00005, true};
  s.t_f_nm = {150.25, tcestd::est::kNan, false};
  s.mu_c = {0.125, tcestd::est::kNan, true};
  s.clutch_state = 3;
  s.health = tcestd::est::output_health::kWheelSpeedMissing |
             tcestd::est::output_health::kTouchpointNotEstimated;
  s.stale_inputs = 1u << 0 | 1u << 4;
  s.channel_count = 1;
  std::snprintf(s.channels[0].name, sizeof s.channels[0].name, "vcan0");
  s.channels[0].rx_frames = 500;
  s.channels[0].tx_drops = 2;
  s.learned_enabled = true;
  s.learned_status = 1;
  s.learned_saves = 4;
  s.learned_saved_ns = 6'000'000'000;
  return s;
}

std::string text_of(const StatusSnapshot& s, std::int64_t now) {
  char buf[kStatusReplyMax];
  const std::size_t n = format_status_text(s, now, buf, sizeof buf);
  REQUIRE(n == std::strlen(buf));
  return buf;
}

const json::JValue* member(const json::JValue& v, const std::string& key) {
  for (const json::JMember& m : v.members)
    if (m.key == key) return &m.value;
  return nullptr;
}

}  // namespace

TEST_CASE("the status text shows each field on an aligned line") {
  const std::string t = text_of(sample(), 12'000'000'000);
  CHECK(t.find("Version             : tcestd 9.9.9 (pid 42)\n") != std::string::npos);
  CHECK(t.find("Uptime              : 11.0 s") != std::string::npos);
  CHECK(t.find("Configuration       : /etc/tcestd/a\"b.yaml\n") != std::string::npos);
  CHECK(t.find("Ticks               : 1234 (timer wakes 1240, overruns 3)") != std::string::npos);
  CHECK(t.find("Last tick           : 1.000 s ago") != std::string::npos);
  CHECK(t.find("x_ct                : 1.234 mm, sd 0.050 mm, valid") != std::string::npos);
  CHECK(t.find("T_f                 : 150.2 Nm, sd - Nm, invalid") != std::string::npos);
  CHECK(t.find("Clutch state        : slip") != std::string::npos);
  CHECK(t.find("Health              : 0x0041 wheel_speed_missing touchpoint_not_estimated\n") !=
        std::string::npos);
  CHECK(t.find("Stale inputs        : wheel_speed_fl accel_x\n") != std::string::npos);
  CHECK(t.find("vcan0               : up, error-active, rx 500") != std::string::npos);
  CHECK(t.find("Learned state       : restored, saves 4 (failed 0), last saved 6.0 s ago") !=
        std::string::npos);
  // Every line has its label in the same column.
  std::size_t start = 0;
  while (start < t.size()) {
    const std::size_t end = t.find('\n', start);
    REQUIRE(end != std::string::npos);
    CHECK(t.compare(start + 19, 3, " : ") == 0);
    start = end + 1;
  }
}

TEST_CASE("the status JSON is one document with the snapshot's values, NaN as null") {
  char buf[kStatusReplyMax];
  format_status_json(sample(), 12'000'000'000, buf, sizeof buf);
  json::JValue v;
  json::JsonError e;
  REQUIRE(parse_document(buf, v, e));
  REQUIRE(v.kind == json::JValue::kObject);
  CHECK(member(*member(v, "config"), "path")->text == "/etc/tcestd/a\"b.yaml");
  CHECK(member(*member(v, "tick"), "ticks")->text == "1234");
  const json::JValue& est = *member(v, "estimates");
  const json::JValue& x = *member(est, "x_ct_m");
  CHECK(std::stod(member(x, "value")->text) == 0.0012345);
  CHECK(member(x, "valid")->boolean);
  CHECK(member(*member(est, "t_f_nm"), "sd")->kind == json::JValue::kNull);
  CHECK(!member(*member(est, "t_f_nm"), "valid")->boolean);
  const json::JValue& names = *member(*member(v, "health"), "names");
  REQUIRE(names.items.size() == 2);
  CHECK(names.items[1].text == "touchpoint_not_estimated");
  CHECK(member(v, "stale_inputs")->items.size() == 2);
  const json::JValue& ifs = *member(*member(v, "bus"), "interfaces");
  REQUIRE(ifs.items.size() == 1);
  CHECK(member(ifs.items[0], "tx_drops")->text == "2");
  CHECK(member(*member(v, "learned_state"), "status")->text == "restored");
}

TEST_CASE("no tick yet and no learned state read as such") {
  StatusSnapshot s = sample();
  s.last_tick_ns = 0;
  s.learned_enabled = false;
  const std::string t = text_of(s, 2'000'000'000);
  CHECK(t.find("Last tick           : none yet") != std::string::npos);
  CHECK(t.find("Learned state       : not kept") != std::string::npos);
  char buf[kStatusReplyMax];
  format_status_json(s, 2'000'000'000, buf, sizeof buf);
  CHECK(std::string(buf).find("\"last_tick_age_s\":null") != std::string::npos);
}

TEST_CASE("a reply cut short by a small buffer stays terminated") {
  char buf[100];
  std::memset(buf, 'x', sizeof buf);
  const std::size_t n = format_status_json(sample(), 0, buf, 40);
  CHECK(n == 39);
  CHECK(buf[39] == '\0');
  CHECK(buf[40] == 'x');
}

TEST_CASE("a name and a path full of quotes, backslashes and control characters stay JSON") {
  StatusSnapshot s = sample();
  // The worst case of the escapes: every byte a control character (6 bytes each), a quote or
  // a backslash (2 each), at the longest the fields hold.
  std::string path;
  for (std::size_t k = 0; k + 1 < sizeof s.config_path; ++k) path += "\"\\\x01\x1f\n"[k % 5];
  std::snprintf(s.config_path, sizeof s.config_path, "%s", path.c_str());
  std::string name;
  for (std::size_t k = 0; k + 1 < sizeof s.channels[0].name; ++k)
    name += static_cast<char>(1 + k % 31);
  name[3] = '"';
  name[4] = '\\';
  s.channel_count = kStatusMaxChannels;
  for (StatusChannel& c : s.channels) std::snprintf(c.name, sizeof c.name, "%s", name.c_str());
  char buf[kStatusReplyMax];
  const std::size_t n = format_status_json(s, 12'000'000'000, buf, sizeof buf);
  REQUIRE(n + 1 < sizeof buf);  // not cut short
  json::JValue v;
  json::JsonError e;
  REQUIRE(parse_document(buf, v, e));
  CHECK(member(*member(v, "config"), "path")->text == path);
  const json::JValue& ifs = *member(*member(v, "bus"), "interfaces");
  REQUIRE(ifs.items.size() == kStatusMaxChannels);
  for (const json::JValue& c : ifs.items) CHECK(member(c, "name")->text == name);
  // Escaped as the learned-state file's strings are.
  CHECK(std::string(buf).find("\"path\":" + json_string(path) + ",") != std::string::npos);
}

TEST_CASE("each health bit is named for its output_health constant") {
  namespace h = tcestd::est::output_health;
  const std::pair<std::uint16_t, const char*> names[] = {
      {h::kWheelSpeedMissing, "wheel_speed_missing"},
      {h::kAccelMissing, "accel_missing"},
      {h::kRadiusFromNominalPressure, "radius_from_nominal_pressure"},
      {h::kBelowMinSpeed, "below_min_speed"},
      {h::kTransmissionTorqueMissing, "transmission_torque_missing"},
      {h::kActuatorSignalMissing, "actuator_signal_missing"},
      {h::kTouchpointNotEstimated, "touchpoint_not_estimated"},
      {h::kMuNotEstimated, "mu_not_estimated"},
      {h::kTorqueInactive, "torque_inactive"},
      {h::kTorqueSpeedRejected, "torque_speed_rejected"},
      {h::kTorqueReinitialized, "torque_reinitialized"},
      {h::kTorqueNumericalGuard, "torque_numerical_guard"},
      {h::kTorqueRejectedInput, "torque_rejected_input"},
      {h::kTorqueDisturbed, "torque_disturbed"},
      {h::kConverterFromCharacteristic, "converter_from_characteristic"},
      {h::kCamSensorDrift, "cam_sensor_drift"}};
  std::uint32_t seen = 0;
  std::string all;
  for (const auto& [mask, name] : names) {
    const unsigned bit = static_cast<unsigned>(__builtin_ctz(mask));
    CHECK(mask == 1u << bit);
    CHECK(std::string(status_health_name(bit)) == name);
    seen |= mask;
    all += std::string(" ") + name;
  }
  CHECK(seen == 0xFFFFu);
  CHECK(std::string(status_health_name(16)) == "?");
  StatusSnapshot s = sample();
  s.health = 0xFFFF;
  CHECK(text_of(s, 12'000'000'000).find("Health              : 0xFFFF" + all + "\n") !=
        std::string::npos);
}

TEST_CASE("the board gives the reader the latest snapshot, none until the first") {
  StatusBoard board;
  StatusSnapshot out;
  CHECK(!board.read(out));
  StatusSnapshot s;
  s.ticks = 1;
  board.publish(s);
  s.ticks = 2;
  board.publish(s);
  REQUIRE(board.read(out));
  CHECK(out.ticks == 2);
  REQUIRE(board.read(out));  // nothing newer: the same again
  CHECK(out.ticks == 2);
  s.ticks = 3;
  board.publish(s);
  REQUIRE(board.read(out));
  CHECK(out.ticks == 3);
}

TEST_CASE("a reader never sees a snapshot half written") {
  StatusBoard board;
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    StatusSnapshot s;
    for (std::uint64_t k = 1; !stop.load(); ++k) {
      s.ticks = s.timer_wakes = s.overruns = k;
      for (StatusChannel& c : s.channels) c.rx_frames = k;
      board.publish(s);
    }
  });
  StatusSnapshot out;
  std::uint64_t last = 0, reads = 0, distinct = 0;
  // Until the writer has moved on many times under the reader (or a deadline of seconds).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((reads < 20000 || distinct < 1000) && std::chrono::steady_clock::now() < until) {
    if (!board.read(out)) continue;
    ++reads;
    if (out.ticks != last) ++distinct;
    REQUIRE(out.timer_wakes == out.ticks);
    REQUIRE(out.overruns == out.ticks);
    REQUIRE(out.channels[kStatusMaxChannels - 1].rx_frames == out.ticks);
    REQUIRE(out.ticks >= last);  // never older than the last one read
    last = out.ticks;
  }
  stop = true;
  writer.join();
  CHECK(distinct >= 1000);
}
