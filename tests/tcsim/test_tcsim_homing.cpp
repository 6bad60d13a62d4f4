// The controller's end-stop learn at key-on (ControllerTruth::home_at_start): the cam is
// driven to its 0 stop, stalls and is held there, then goes to standby; off for vehicle 0
// unless the scenario asks, on for the family's vehicles.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/tcsim/family.hpp"
#include "tcestd/tcsim/simulator.hpp"
#include "tcsim_test_support.hpp"

using namespace tcestd::sim;
using tcsim_test::config;
using tcsim_test::inline_scenario;

namespace {

struct Rows : Sink {
  std::vector<TruthRow> rows;
  void on_frame(std::int64_t, const tcestd::can::Frame&) override {}
  void on_truth(const TruthRow& r) override { rows.push_back(r); }
};

const char* kStandstill = R"(
name: keyon
%s
segments:
  - {duration_s: 8, brake: 0.4, clutch: open}
)";

Scenario standstill(const std::string& plant) {
  std::string text(kStandstill);
  text.replace(text.find("%s"), 2, plant);
  return inline_scenario(text);
}

// The first truth row at the stop and the last, and the cam angle at the end.
struct HomeTrace {
  int first_at_stop = -1, last_at_stop = -1;
  double min_theta2 = 1e9, min_motor_v = 1e9, end_theta2 = 0.0;
};

HomeTrace trace(const std::vector<TruthRow>& rows) {
  HomeTrace h;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TruthRow& r = rows[i];
    h.min_theta2 = std::min(h.min_theta2, r.theta2_rad);
    h.min_motor_v = std::min(h.min_motor_v, r.motor_v);
    if (r.theta2_rad < 1e-6) {
      if (h.first_at_stop < 0) h.first_at_stop = static_cast<int>(i);
      h.last_at_stop = static_cast<int>(i);
    }
  }
  h.end_theta2 = rows.back().theta2_rad;
  return h;
}

}  // namespace

TEST_CASE("without home_at_start vehicle 0 never visits its home stop") {
  Rows sink;
  Simulator sim(PlantParams{}, standstill(""), 1, config());
  sim.run(sink);
  const HomeTrace h = trace(sink.rows);
  CHECK(h.first_at_stop < 0);
  CHECK(h.min_theta2 > 0.4);
}

TEST_CASE("home_at_start drives the cam to its 0 stop, holds it there, then goes to standby") {
  Rows sink;
  const PlantParams p{};
  Simulator sim(p, standstill("plant: {home_at_start: true}"), 1, config());
  sim.run(sink);
  const HomeTrace h = trace(sink.rows);
  REQUIRE(h.first_at_stop >= 0);
  CHECK(h.first_at_stop * 0.01 < 1.5);  // reached within 1.5 s of key-on
  // Held against the stop (truth rows every 10 ms) for at least the configured hold.
  CHECK((h.last_at_stop - h.first_at_stop) * 0.01 >= p.controller.home_hold_s - 0.02);
  CHECK(h.min_motor_v == Approx(-p.controller.home_voltage_v).margin(0.05));
  CHECK(h.end_theta2 == Approx(p.controller.standby_theta2_rad).margin(0.02));
}

TEST_CASE("a scenario's home_at_start must be true or false") {
  const auto s = load_scenario_text(
      "name: x\nplant: {home_at_start: maybe}\nsegments:\n  - {duration_s: 1}\n", "x.yaml");
  REQUIRE(!s.ok());
  CHECK(s.errors.front().to_string().find("expected true or false") != std::string::npos);
}

TEST_CASE("family vehicles home at key-on and the scenario can switch it off") {
  for (std::uint64_t n : {1u, 4u, 9u}) {
    const PlantParams p = draw_vehicle(n);
    CHECK(p.controller.home_at_start);
    Rows on, off;
    Simulator a(p, standstill(""), 1, config());
    a.run(on);
    Simulator b(p, standstill("plant: {home_at_start: false}"), 1, config());
    b.run(off);
    INFO("vehicle " << n);
    CHECK(trace(on.rows).first_at_stop >= 0);
    CHECK(trace(on.rows).end_theta2 == Approx(p.controller.standby_theta2_rad).margin(0.03));
    CHECK(trace(off.rows).first_at_stop < 0);
  }
}
