// The cam sensor checked at the home stop (estimators/touchpoint/cam_reference.hpp): a stall at
// the stop measured, its offset against home_stop_v flagged beyond the tolerance, and nothing
// taken from motion, short stalls or stalls away from the stop.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "tcestd/estimators/touchpoint/cam_reference.hpp"

using namespace tcestd::est;

namespace {

constexpr std::int64_t kTickNs = 10'000'000;

CamReferenceParams params() {
  CamReferenceParams p;
  p.home_stop_v = 0.5;
  return p;
}

struct Drive {
  CamReference& cr;
  std::int64_t t = 0;
  CamReferenceOutput last{};
  CamReferenceOutput tick(double cam_v, double motor_v, bool valid = true) {
    t += kTickNs;
    last = cr.step(CamReferenceInput{t, cam_v, motor_v, valid});
    return last;
  }
  // A key-on end-stop learn seen by the daemon: the cam runs from standby to the stop at
  // -u, stalls there for hold_s with a little noise, then returns to standby.
  void home(double stop_v, double hold_s, double u = -2.0, double standby_v = 1.85) {
    for (double v = standby_v; v > stop_v; v -= 0.04) tick(v, u);
    const int n = static_cast<int>(std::lround(hold_s / 0.01));
    for (int k = 0; k < n; ++k) tick(stop_v + (k % 3 - 1) * 0.003, u);
    for (double v = stop_v; v < standby_v; v += 0.05) tick(v, 6.0);
    for (int k = 0; k < 50; ++k) tick(standby_v, 0.0);
  }
};

}  // namespace

TEST_CASE("a 0.12 V offset at the home stop is measured and flagged as drift") {
  CamReference cr(params());
  Drive d{cr};
  d.tick(1.85, 0.0);
  CHECK((d.last.health & cam_reference_health::kMeasured) == 0);
  CHECK(std::isnan(d.last.offset_v));
  d.home(0.62, 0.35);
  CHECK(d.last.stops == 1);
  CHECK(d.last.valid);
  CHECK(d.last.offset_v == Approx(0.12).margin(0.005));
  CHECK((d.last.health & cam_reference_health::kDrift) != 0);
  CHECK((d.last.health & cam_reference_health::kCompensating) == 0);
  CHECK(d.last.correction_v == 0.0);  // compensate is off by default
}

TEST_CASE("the stop at its reference voltage is measured and not flagged") {
  CamReference cr(params());
  Drive d{cr};
  d.home(0.51, 0.35);
  CHECK((d.last.health & cam_reference_health::kMeasured) != 0);
  CHECK(d.last.offset_v == Approx(0.01).margin(0.005));
  CHECK((d.last.health & cam_reference_health::kDrift) == 0);
}

TEST_CASE("compensation hands the offset to the touchpoint stage only when configured") {
  CamReferenceParams p = params();
  p.compensate = true;
  CamReference cr(p);
  Drive d{cr};
  d.tick(1.85, 0.0);
  CHECK(d.last.correction_v == 0.0);  // nothing measured yet
  d.home(0.38, 0.35);
  CHECK(d.last.correction_v == Approx(-0.12).margin(0.005));
  CHECK((d.last.health & cam_reference_health::kCompensating) != 0);
  CHECK((d.last.health & cam_reference_health::kDrift) != 0);
}

TEST_CASE("a stall too short, away from the stop, or not driven towards it is no measurement") {
  CamReference cr(params());
  Drive d{cr};
  d.home(0.62, 0.10);  // 0.1 s: 0.05 s settling leaves half the minimum
  CHECK(d.last.stops == 0);
  CHECK_FALSE(d.last.valid);
  d.home(0.95, 0.5);  // outside the capture window (0.3 V)
  CHECK(d.last.stops == 0);
  CHECK_FALSE(d.last.valid);
  for (int k = 0; k < 60; ++k) d.tick(0.6, -0.5);  // held, but not driven (|u| < 1 V)
  for (int k = 0; k < 60; ++k) d.tick(0.6, 3.0);   // driven away from the stop
  CHECK(d.last.stops == 0);
  CHECK_FALSE(d.last.valid);
  CHECK((d.last.health & cam_reference_health::kMeasured) == 0);
}

TEST_CASE("a gap or an invalid reading ends the stall; reset forgets the stop") {
  CamReference cr(params());
  Drive d{cr};
  for (int k = 0; k < 40; ++k) d.tick(0.62, -2.0, k != 20);
  CHECK(d.last.stops == 1);  // 19 stalled ticks before the gap: 0.14 s averaged
  CHECK(d.last.valid);
  d.tick(1.0, 0.0);
  CHECK(d.last.stops == 2);
  CHECK(d.last.valid);
  cr.reset();
  d.tick(1.0, 0.0);
  CHECK(d.last.stops == 0);
  CHECK_FALSE(d.last.valid);
  CHECK((d.last.health & cam_reference_health::kMeasured) == 0);
}

TEST_CASE("several stalls are averaged; no reference switches the check off") {
  CamReference cr(params());
  Drive d{cr};
  d.home(0.60, 0.35);
  d.home(0.64, 0.35);
  CHECK(d.last.stops == 2);
  CHECK(d.last.valid);
  CHECK(d.last.offset_v == Approx(0.12).margin(0.005));
  CamReference off(CamReferenceParams{});
  Drive e{off};
  e.home(0.62, 0.35);
  CHECK(e.last.health == cam_reference_health::kNoReference);
  CHECK(std::isnan(e.last.offset_v));
}
