// The touchpoint stage's published value until the first convergence: the prior, flagged,
// with the scheme's SD (docs/touchpoint.md "Outputs").
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "tcestd/estimators/touchpoint/actuator_model.hpp"
#include "tcestd/estimators/touchpoint/touchpoint_stage.hpp"

using namespace tcestd::est;

namespace {

// One tick at rest with the cam at the ball position x_b (the trigger does not hold: no
// vehicle speed), at time_ns.
TouchpointStageOutput tick_at(TouchpointStage& st, std::int64_t time_ns, double x_b_m,
                              bool cam_valid = true) {
  const ActuatorModel m(st.params().actuator);
  TouchpointStageInput in;
  in.time_ns = time_ns;
  in.motor_voltage = Sample{0.0, true};
  in.cam_position = Sample{m.cam_volts(m.cam_angle_at_ball_rad(x_b_m)), cam_valid};
  return st.step(in);
}

// The same at time k periods.
TouchpointStageOutput tick(TouchpointStage& st, int k, double x_b_m, bool cam_valid = true) {
  return tick_at(st, static_cast<std::int64_t>(k) * 10'000'000, x_b_m, cam_valid);
}

double bound_range_sd(const TouchpointParams& p) {
  return (p.touchpoint_max_m - p.touchpoint_min_m) / std::sqrt(12.0);
}

}  // namespace

TEST_CASE("stage: the prior is published from the first tick, flagged, with its SD",
          "[touchpoint][stage][prior]") {
  for (const TouchpointScheme scheme :
       {TouchpointScheme::kAdaptive, TouchpointScheme::kBackstepping, TouchpointScheme::kDirect}) {
    CAPTURE(static_cast<int>(scheme));
    TouchpointParams p;
    p.scheme = scheme;
    TouchpointStage st(p);
    const ActuatorModel m(p.actuator);
    // The first tick, even with the cam stale: a value, the design touchpoint x_c0.
    TouchpointStageOutput o = tick(st, 1, 1.0e-3, false);
    REQUIRE(o.valid);
    CHECK((o.health & touchpoint_health::kPrior) != 0);
    CHECK((o.health & touchpoint_health::kConverged) == 0);
    CHECK((o.health & touchpoint_health::kHeld) == 0);  // held is for estimates
    CHECK(o.x_ct_m == Approx(p.actuator.nominal_touchpoint_m).epsilon(1e-12));
    CHECK(o.x_0_m == Approx(0.0).margin(1e-15));
    CHECK(o.x_ct_v == Approx(m.cam_volts(m.cam_angle_at_ball_rad(o.x_ct_m))));
    // The SD of a value uniform between the projection bounds of (2.24).
    CHECK(o.sd_m == Approx(bound_range_sd(p)).epsilon(1e-9));
    // Ticks at rest make no update: the same prior.
    for (int k = 2; k < 50; ++k) o = tick(st, k, 1.0e-3);
    REQUIRE(o.valid);
    CHECK((o.health & touchpoint_health::kPrior) != 0);
    CHECK(o.x_ct_m == Approx(p.actuator.nominal_touchpoint_m).epsilon(1e-12));
    CHECK(o.sd_m == Approx(bound_range_sd(p)).epsilon(1e-9));
  }
}

TEST_CASE("stage: the prior is the configured initial touchpoint when there is one",
          "[touchpoint][stage][prior]") {
  for (const TouchpointScheme scheme :
       {TouchpointScheme::kAdaptive, TouchpointScheme::kBackstepping, TouchpointScheme::kDirect}) {
    CAPTURE(static_cast<int>(scheme));
    TouchpointParams p;
    p.scheme = scheme;
    p.initial_touchpoint_m = 1.8e-3;
    TouchpointStage st(p);
    const TouchpointStageOutput o = tick(st, 1, 1.0e-3);
    REQUIRE(o.valid);
    CHECK((o.health & touchpoint_health::kPrior) != 0);
    CHECK(o.x_ct_m == Approx(1.8e-3).epsilon(1e-9));
    CHECK(o.x_0_m == Approx(1.8e-3 - p.actuator.nominal_touchpoint_m).epsilon(1e-9));
  }
}

TEST_CASE(
    "stage: an unconverged learned state is published as the prior with its own SD; a "
    "converged one is an estimate",
    "[touchpoint][stage][prior]") {
  TouchpointParams p;
  TouchpointStage st(p);
  const ActuatorModel m(p.actuator);
  AdaptiveTouchpoint::LearnedState s;
  s.theta_nm = m.d_from_touchpoint(1.62e-3);
  s.decay = 0.25;  // three quarters of the initial error gone
  s.samples = 20;
  s.valid = false;
  REQUIRE(st.set_learned_state(s));
  TouchpointStageOutput o = tick(st, 1, 1.0e-3);
  REQUIRE(o.valid);
  CHECK((o.health & touchpoint_health::kPrior) != 0);
  CHECK(o.x_ct_m == Approx(1.62e-3).epsilon(1e-9));
  CHECK(o.sd_m == Approx(0.25 * bound_range_sd(p)).epsilon(1e-9));  // no residual yet

  s.valid = true;
  TouchpointStage st2(p);
  REQUIRE(st2.set_learned_state(s));
  o = tick(st2, 1, 1.0e-3);
  REQUIRE(o.valid);
  CHECK((o.health & touchpoint_health::kPrior) == 0);
  CHECK((o.health & touchpoint_health::kHeld) != 0);
  CHECK(o.x_ct_m == Approx(1.62e-3).epsilon(1e-9));
}

TEST_CASE("stage: scheme off publishes nothing", "[touchpoint][stage][prior]") {
  TouchpointParams p;
  p.scheme = TouchpointScheme::kOff;
  TouchpointStage st(p);
  const TouchpointStageOutput o = tick(st, 1, 1.0e-3);
  CHECK_FALSE(o.valid);
  CHECK(o.health == 0);
  CHECK(std::isnan(o.x_ct_m));
}

TEST_CASE("stage: a skipped or early tick is flagged and rejected; regular ticks are not",
          "[touchpoint][stage][gap]") {
  for (const TouchpointScheme scheme :
       {TouchpointScheme::kAdaptive, TouchpointScheme::kBackstepping, TouchpointScheme::kDirect}) {
    CAPTURE(static_cast<int>(scheme));
    TouchpointParams p;
    p.scheme = scheme;
    TouchpointStage st(p);
    TouchpointStageOutput o = tick(st, 1, 1.0e-3);
    CHECK((o.health & touchpoint_health::kGap) == 0);  // the first tick is no gap
    for (int k = 2; k < 10; ++k) {
      o = tick(st, k, 1.0e-3);
      CHECK((o.health & (touchpoint_health::kGap | touchpoint_health::kRejectedInput)) == 0);
    }
    o = tick(st, 11, 1.0e-3);  // tick 10 skipped
    CHECK((o.health & touchpoint_health::kGap) != 0);
    CHECK((o.health & touchpoint_health::kRejectedInput) != 0);
    o = tick(st, 12, 1.0e-3);
    CHECK((o.health & (touchpoint_health::kGap | touchpoint_health::kRejectedInput)) == 0);
    o = tick_at(st, 125'000'000 - 1, 1.0e-3);  // early by more than half a period
    CHECK((o.health & touchpoint_health::kGap) != 0);
  }
}
