// Direct touchpoint detection (the baseline of 1.2.2) at the slip drop.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "tcestd/estimators/touchpoint/direct.hpp"
#include "touchpoint_cases.hpp"

using namespace tcestd::est;
using namespace tcestd::test;

TEST_CASE("direct detection takes the ball position at the slip drop", "[touchpoint][direct]") {
  DirectParams p;
  p.detection_lag_s = 0.0;
  p.average_gain = 1.0;
  p.slip_drop_rpm = 8.0;
  p.window_m = 0.6e-3;  // the slow slip drop is found 0.4 mm past the touchpoint
  DirectDetection dd(p);
  const double x_true = 1.55e-3;
  DirectOutput o;
  int t = 0;
  for (int e = 0; e < 3; ++e) {
    double xb = 0.5e-3;
    for (int k = 0; k < 400; ++k) {
      const double vb = k < 100 ? 0.0 : 2e-3;
      xb += vb * 0.01;
      const double slip = 20.0 - (xb > x_true ? 2e4 * (xb - x_true) * 1e3 / 1e3 : 0.0);
      o = dd.step(DirectInput{tick_ns(t++), xb, vb, true, slip, true, 10.0, true});
      if (xb > 2.5e-3) break;
    }
  }
  CHECK(o.valid);
  CHECK(o.detections == 3);
  // Detected at the first sample with slip drop > 8 rpm: 0.4 um past the touchpoint per rpm.
  CHECK(o.x_ct_m == Approx(x_true + 8.0 / 2e4).margin(2.1e-5));
}

TEST_CASE("direct detection on release, and nothing from a standstill launch",
          "[touchpoint][direct]") {
  DirectParams p;  // the defaults: window 0.3 mm, |slip - baseline| > 1 rpm
  p.average_gain = 1.0;
  const double x_true = 1.56e-3;
  // A standstill launch: the wheels do not turn before the clutch catches (the ABS reads 0),
  // and the vehicle speed is below the gate: no detection, no false one.
  {
    DirectDetection dd(p);
    DirectOutput o;
    double xb = 1.1e-3;
    for (int k = 0; k < 300; ++k) {
      const double vb = k < 100 ? 0.0 : 4e-3;
      xb = std::min(xb + vb * 0.01, 1.8e-3);
      o = dd.step(DirectInput{tick_ns(k), xb, vb, true, 0.0, true, k * 0.005, true});
    }
    CHECK_FALSE(o.valid);
    CHECK(o.detections == 0);
  }
  // A release at speed: locked (slip 0) while the ball is beyond the window, the open-clutch
  // slip (2.5 rpm) as soon as the ball is below the touchpoint: detected at the first sample
  // past it, which the fast release (4 mm/s, 40 um per tick) puts within one tick's travel.
  DirectDetection dd(p);
  DirectOutput o;
  int t = 0;
  for (int e = 0; e < 3; ++e) {
    double xb = 1.85e-3;
    for (int k = 0; k < 200; ++k) {
      const double vb = k < 100 ? 0.0 : -4e-3;
      xb = std::max(xb + vb * 0.01, 1.1e-3);
      const double slip = xb < x_true ? 2.5 : 0.0;
      o = dd.step(DirectInput{tick_ns(t++), xb, vb, true, slip, true, 12.0, true});
    }
    for (int k = 0; k < 50; ++k)
      o = dd.step(DirectInput{tick_ns(t++), 1.1e-3, 0.0, true, 2.5, true, 12.0, true});
  }
  CHECK(o.valid);
  CHECK(o.detections == 3);
  CHECK(o.x_ct_m <= x_true);
  CHECK(o.x_ct_m > x_true - 4e-3 * 0.01 - 1e-9);
}
