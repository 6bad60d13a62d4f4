// Scenario files: every shipped one loads; bad input names file:line:col and what was expected.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "tcestd/tcsim/scenario.hpp"

using namespace tcestd::sim;

TEST_CASE("every shipped scenario loads") {
  int n = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(TCESTD_SOURCE_DIR "/tools/tcsim/scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const auto s = load_scenario(e.path().string());
    for (const auto& err : s.errors) INFO(err.to_string());
    CHECK(s.ok());
    CHECK(s.scenario.name == e.path().stem().string());
    CHECK(!s.scenario.description.empty());
    ++n;
  }
  CHECK(n >= 11);
}

TEST_CASE("scenario fields are read") {
  const auto s = load_scenario_text(R"(name: x
initial: {speed_mps: 12, gear: 3}
road: {mu: 0.4, grade_pct: 2}
repeat: 4
sensors: {cam_drift_v: 0.12, cam_drift_start_s: 5, cam_drift_ramp_s: 10}
segments:
  - {duration_s: 2, pedal: 0.2, pedal_end: 0.6, clutch: 250, gear: neutral}
  - {duration_s: 3, speed_mps: 20, clutch: lock, gear: 4, until_speed_above_mps: 19}
events:
  - {at_s: 1.5, pothole: rr}
)",
                                    "x.yaml");
  REQUIRE(s.ok());
  const Scenario& c = s.scenario;
  CHECK(c.initial_speed_mps == 12);
  CHECK(c.initial_gear == 3);
  CHECK(c.mu == 0.4);
  CHECK(c.repeat == 4);
  CHECK(c.cam_drift_v == 0.12);
  REQUIRE(c.segments.size() == 2);
  CHECK(c.segments[0].clutch == ClutchRequest::kTorque);
  CHECK(c.segments[0].clutch_nm == 250);
  CHECK(c.segments[0].gear == -1);
  CHECK(*c.segments[0].pedal_end == 0.6);
  CHECK(c.segments[1].clutch == ClutchRequest::kLock);
  CHECK(c.segments[1].gear == 4);
  CHECK(*c.segments[1].until_speed_above_mps == 19);
  REQUIRE(c.events.size() == 1);
  CHECK(c.events[0].pothole == Wheel::kRr);
}

TEST_CASE("bad scenarios report file:line:col and what was expected") {
  struct Case {
    const char* text;
    const char* where;
    const char* what;
  };
  const Case cases[] = {
      {"name: x\nsegments:\n  - {duration_s: 2, pedl: 0.3}\n",
       "bad.yaml:3:21:", "unknown key 'pedl'"},
      {"name: x\nsegments:\n  - {duration_s: 2, clutch: half}\n",
       "bad.yaml:3:29:", "expected 'open', 'lock' or a torque"},
      {"name: x\nsegments:\n  - {duration_s: -1}\n", "bad.yaml:3:18:", "expected a number in"},
      {"name: x\nsegments: []\n", "bad.yaml:2:11:", "expected a non-empty list 'segments'"},
      {"name: x\nsegments:\n  - {duration_s: 1, gear: 9}\n",
       "bad.yaml:3:27:", "expected 'auto', 'neutral' or a gear"},
      {"name: x\nsegments:\n  - {duration_s: 1, pedal: 0.2, speed_mps: 3}\n",
       "bad.yaml:3:5:", "not both"},
      {"name: x\nsegments:\n  - {duration_s: 1}\nevents:\n  - {at_s: 1, pothole: xx}\n",
       "bad.yaml:5:24:", "expected fl, fr, rl or rr"},
      {"name: [x\n", "bad.yaml:", "expected valid YAML"},
  };
  for (const Case& c : cases) {
    const auto s = load_scenario_text(c.text, "bad.yaml");
    REQUIRE_FALSE(s.ok());
    const std::string msg = s.errors.front().to_string();
    INFO(msg);
    CHECK(msg.rfind(c.where, 0) == 0);
    CHECK(msg.find(c.what) != std::string::npos);
  }
}
