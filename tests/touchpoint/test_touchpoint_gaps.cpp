// The touchpoint schemes at a gap in the ticks (docs/touchpoint.md "Ticks and gaps"): a run
// with a tick skipped is the same run with that tick rejected, restarted at the next sample,
// and the gap is reported (the stage's flag: test_touchpoint_stage.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "sim_actuator.hpp"
#include "tcestd/estimators/tick_clock.hpp"
#include "tcestd/estimators/touchpoint/adaptive.hpp"
#include "tcestd/estimators/touchpoint/backstepping.hpp"
#include "tcestd/estimators/touchpoint/direct.hpp"
#include "touchpoint_cases.hpp"

using namespace tcestd::est;
using namespace tcestd::test;

namespace {

constexpr int kTicks = 400;
constexpr int kSkipped = 200;  ///< the tick the gapped run does not see

// How a run treats the skipped tick: fed as usual, left out (a gap), or fed as invalid.
enum class Hole { kNone, kGap, kRejected };

std::vector<AdaptiveOutput> adaptive_run(Hole hole) {
  AdaptiveParams p;
  p.friction.model = BallRampFrictionModel::kNone;
  p.period_s = kT;
  p.gamma = 1.0;
  p.tau = 1e-3;
  AdaptiveTouchpoint est(p);
  SimActuator sim(p.actuator, 1.7e-3);
  sim.linear = true;
  std::vector<AdaptiveOutput> out(kTicks);
  for (int k = 0; k < kTicks; ++k) {
    const double u = drive_voltage(k);
    const double th2 = est.model().cam_angle_rad(sim.cam_volts());
    AdaptiveInput in{tick_ns(k), u, est.model().motor_angle_rad(th2), 0.0, 1.0, 0.0, true, true};
    if (k == kSkipped && hole == Hole::kRejected) in.valid = false;
    if (k == kSkipped + 1 && hole == Hole::kRejected) in.adapt = false;  // the gap's own rule
    if (k != kSkipped || hole != Hole::kGap) out[k] = est.step(in);
    sim.advance(u, kT);
  }
  return out;
}

std::vector<BacksteppingOutput> backstepping_run(Hole hole) {
  BacksteppingParams p;
  p.friction.model = BallRampFrictionModel::kNone;
  DeadbeatBackstepping bs(p);
  SimActuator sim(p.actuator, 1.65e-3);
  sim.linear = true;
  std::vector<BacksteppingOutput> out(kTicks);
  for (int k = 0; k < kTicks; ++k) {
    const double u = drive_voltage(k);
    const double th2 = bs.model().cam_angle_rad(sim.cam_volts());
    BacksteppingInput in{tick_ns(k), u, bs.model().motor_angle_rad(th2), 1.0, true, true};
    if (k == kSkipped && hole == Hole::kRejected) in.valid = false;
    if (k != kSkipped || hole != Hole::kGap) out[k] = bs.step(in);
    sim.advance(u, kT);
  }
  return out;
}

// The gap is reported at the sample after the hole only, and never without a hole; from that
// sample on the gapped run is the rejected one, to the bit.
template <class Output>
void check_gap_is_rejection(const std::vector<Output>& full, const std::vector<Output>& gap,
                            const std::vector<Output>& rejected, std::uint8_t gap_bit) {
  for (int k = 0; k < kTicks; ++k) {
    CAPTURE(k);
    CHECK(((gap[k].health & gap_bit) != 0) == (k == kSkipped + 1));
    CHECK((full[k].health & gap_bit) == 0);
    CHECK((rejected[k].health & gap_bit) == 0);
    if (k <= kSkipped) continue;
    CHECK(gap[k].d_nm == rejected[k].d_nm);
    CHECK(gap[k].sd_m == rejected[k].sd_m);
    CHECK(gap[k].samples == rejected[k].samples);
  }
}

}  // namespace

TEST_CASE("tick clock: one period within half a period, else a gap", "[touchpoint][gap]") {
  const std::int64_t t = 10'000'000;
  CHECK(TickClock::within_period(t, t));
  CHECK(TickClock::within_period(t / 2, t));
  CHECK(TickClock::within_period(3 * t / 2, t));
  CHECK_FALSE(TickClock::within_period(t / 2 - 1, t));
  CHECK_FALSE(TickClock::within_period(3 * t / 2 + 1, t));
  CHECK_FALSE(TickClock::within_period(2 * t, t));  // a tick skipped
  CHECK_FALSE(TickClock::within_period(0, t));      // a repeated time
  CHECK_FALSE(TickClock::within_period(-t, t));     // time going back
  TickClock c(0.01);
  CHECK(c.step(5 * t) == TickSpacing::kFirst);
  CHECK(c.step(6 * t) == TickSpacing::kPeriod);
  CHECK(c.step(8 * t) == TickSpacing::kGap);
  CHECK(c.step(9 * t) == TickSpacing::kPeriod);
  c.reset();
  CHECK(c.step(20 * t) == TickSpacing::kFirst);
}

TEST_CASE("adaptive: a skipped tick restarts the filters, as a rejected one",
          "[touchpoint][adaptive][gap]") {
  const auto full = adaptive_run(Hole::kNone);
  const auto gap = adaptive_run(Hole::kGap);
  const auto rejected = adaptive_run(Hole::kRejected);
  check_gap_is_rejection(full, gap, rejected, adaptive_touchpoint_health::kTickGap);
  CHECK_FALSE(gap[kSkipped + 1].adapted);
  CHECK(full[kSkipped + 1].adapted);
  // Two updates fewer than the run without the hole (the missing tick's and the restart's),
  // and it still lands on the truth.
  CHECK(gap.back().samples + 2 == full.back().samples);
  CHECK(gap.back().x_ct_m == Approx(1.7e-3).epsilon(1e-6));
  CHECK(full.back().x_ct_m == Approx(1.7e-3).epsilon(1e-6));
}

TEST_CASE("backstepping: a skipped tick restarts the history, as a rejected one",
          "[touchpoint][backstepping][gap]") {
  const auto full = backstepping_run(Hole::kNone);
  const auto gap = backstepping_run(Hole::kGap);
  const auto rejected = backstepping_run(Hole::kRejected);
  check_gap_is_rejection(full, gap, rejected, backstepping_health::kTickGap);
  // The regression needs three contiguous samples: none across the hole.
  CHECK_FALSE(gap[kSkipped + 1].adapted);
  CHECK_FALSE(gap[kSkipped + 2].adapted);
  CHECK(gap[kSkipped + 3].adapted);
  CHECK(full[kSkipped + 1].adapted);
  CHECK(gap.back().samples + 3 == full.back().samples);
}

TEST_CASE("backstepping control: no update across a skipped tick",
          "[touchpoint][backstepping][gap]") {
  BacksteppingParams p;
  p.friction.model = BallRampFrictionModel::kNone;
  p.forgetting = 1.0;
  p.initial_covariance = 1e6;
  p.kappa = 1e-12;
  const auto run = [&p](Hole hole) {
    DeadbeatBackstepping bs(p);
    const double d = bs.model().d_from_touchpoint(1.7e-3);
    double x1 = 40.0, x2 = 0.0, x3 = 0.0, u = 0.0;
    std::vector<BacksteppingControlOutput> out(60);
    for (int k = 0; k < 60; ++k) {
      BacksteppingControlInput in{tick_ns(k), x1,   x2,  x3, 40.0 + std::sin(0.1 * k),
                                  true,       true, true};
      if (k == 30 && hole == Hole::kRejected) in.valid = false;
      if (k != 30 || hole != Hole::kGap) out[k] = bs.control(in);
      if (std::isfinite(out[k].u_v)) u = out[k].u_unsaturated_v;  // else the last command held
      const double nx1 = x1 + kT * x2;
      const double nx2 = x2 + kT * (x3 + bs.g2(x1, x2, 0.0) + d * bs.f2());
      const double nx3 = x3 + kT * (bs.beta() * u + bs.g3(x2, x3));
      x1 = nx1, x2 = nx2, x3 = nx3;
    }
    return out;
  };
  const auto gap = run(Hole::kGap);
  const auto rejected = run(Hole::kRejected);
  CHECK(gap[31].gap);
  CHECK_FALSE(gap[32].gap);
  CHECK_FALSE(gap[31].refused);
  for (int k = 31; k < 60; ++k) {
    CAPTURE(k);
    CHECK(gap[k].u_v == rejected[k].u_v);
    CHECK(gap[k].d_nm == rejected[k].d_nm);
  }
}

TEST_CASE("direct detection: a skipped tick restarts the baseline", "[touchpoint][direct][gap]") {
  DirectParams p;
  p.average_gain = 1.0;
  p.slip_drop_rpm = 8.0;
  p.window_m = 0.6e-3;
  const auto run = [&p](Hole hole, int skipped) {
    DirectDetection dd(p);
    std::vector<DirectOutput> out(400);
    double xb = 0.5e-3;
    for (int k = 0; k < 400; ++k) {
      const double vb = k < 100 ? 0.0 : 2e-3;
      xb += vb * 0.01;
      const double slip = 20.0 - (xb > 1.55e-3 ? 2e4 * (xb - 1.55e-3) : 0.0);
      DirectInput in{tick_ns(k), xb, vb, true, slip, true, 10.0, true};
      if (k == skipped && hole == Hole::kRejected) in.ball_valid = false;
      if (k != skipped || hole != Hole::kGap) out[k] = dd.step(in);
    }
    return out;
  };
  // A hole while the baseline is learned: it starts again and is still long enough.
  const auto gap = run(Hole::kGap, 50);
  const auto rejected = run(Hole::kRejected, 50);
  CHECK((gap[51].health & direct_health::kTickGap) != 0);
  for (int k = 51; k < 400; ++k) {
    CAPTURE(k);
    CHECK(gap[k].state == rejected[k].state);
    CHECK(gap[k].detections == rejected[k].detections);
  }
  CHECK(gap.back().detections == 1);
  // A hole just before the window: the baseline restarted there is too short, no search.
  const auto full = run(Hole::kNone, -1);
  int entered = 0;
  for (int k = 0; k < 400 && entered == 0; ++k)
    if (full[k].state == DirectState::kSearching) entered = k;
  REQUIRE(entered > 100);
  CHECK(full.back().detections == 1);
  CHECK(run(Hole::kGap, entered - 2).back().detections == 0);
}
