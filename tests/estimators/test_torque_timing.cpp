// Time and validity in the driveline estimators (docs/torque.md "Ticks and gaps"): the EKF-UI
// at a hole in the ticks, against the same run with those ticks invalid; the validity of the
// clutch state, the acceleration phase and the slip compensation.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "plant.hpp"
#include "tcestd/estimators/torque/clutch_state.hpp"
#include "tcestd/estimators/torque/compensation.hpp"
#include "tcestd/estimators/torque/ekf_ui.hpp"

using namespace tcestd;
using namespace tcestd::est;

namespace {

constexpr std::int64_t kTickNs = 10'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// How a run treats the ticks [hole, hole + len): fed, left out (a gap), or fed as invalid.
enum class Hole { kNone, kGap, kInvalid };

std::vector<EkfUiOutput> ekf_run(Hole hole, int len) {
  constexpr int kTicks = 200, kHole = 100;
  test::LinearTirePlant pl;
  const double t_to = 900.0, t_f = 300.0;
  pl.start(6.0, t_f, t_to);
  EkfUi f{EkfUiParams{}};
  std::vector<EkfUiOutput> out(kTicks);
  for (int k = 0; k < kTicks; ++k) {
    EkfUiInput in;
    in.time_ns = k * kTickNs;
    in.w_f_radps = pl.w_f;
    in.w_r_radps = pl.w_r;
    in.v_mps = pl.v;
    in.known = ekf_ui::KnownInputs{t_to, 0.0, 0.4, 0.4};
    in.measurements_valid = true;
    in.t_to_valid = true;
    in.active = true;
    const bool in_hole = k >= kHole && k < kHole + len;
    if (in_hole && hole == Hole::kInvalid) in.measurements_valid = false;
    if (!in_hole || hole != Hole::kGap) out[k] = f.step(in);
    pl.advance(0.01, t_f, t_to);
  }
  return out;
}

}  // namespace

TEST_CASE("EKF-UI: one tick missed is a step of 2 T_s; two are a gap, as invalid ticks",
          "[torque][ekf_ui][gap]") {
  const auto full = ekf_run(Hole::kNone, 0);
  // One tick missed: dt = 2 T_s is predicted over as it is, no restart.
  const auto one = ekf_run(Hole::kGap, 1);
  CHECK((one[101].health & (ekf_ui_health::kGap | ekf_ui_health::kInitialized)) == 0);
  REQUIRE(one[101].valid);
  CHECK(one[101].t_f_nm == Approx(300.0).margin(30.0));
  CHECK(one.back().t_f_nm == Approx(full.back().t_f_nm).margin(5.0));
  // Two missed: dt = 3 T_s is a gap. The filter restarts on the measurement after it, the
  // same restart as after two ticks without a valid measurement, bit for bit from there on.
  const auto two = ekf_run(Hole::kGap, 2);
  const auto invalid = ekf_run(Hole::kInvalid, 2);
  CHECK((two[102].health & ekf_ui_health::kGap) != 0);
  CHECK((two[102].health & ekf_ui_health::kInitialized) != 0);
  CHECK_FALSE(two[102].valid);  // the one-step lag of a start
  CHECK((invalid[102].health & ekf_ui_health::kGap) == 0);
  CHECK((invalid[102].health & ekf_ui_health::kInitialized) != 0);
  for (int k = 102; k < 200; ++k) {
    CAPTURE(k);
    CHECK(two[k].valid == invalid[k].valid);
    CHECK(two[k].t_f_nm == invalid[k].t_f_nm);
    CHECK(two[k].t_f_sd_nm == invalid[k].t_f_sd_nm);
  }
  for (const auto& o : full) CHECK((o.health & ekf_ui_health::kGap) == 0);
  // An early tick (less than half a period) is a gap too.
  EkfUi f{EkfUiParams{}};
  EkfUiInput in;
  in.w_f_radps = 15.0;
  in.w_r_radps = 15.0;
  in.v_mps = 6.0;
  in.known = ekf_ui::KnownInputs{900.0, 0.0, 0.4, 0.4};
  in.measurements_valid = in.t_to_valid = in.active = true;
  in.time_ns = 0;
  CHECK((f.step(in).health & ekf_ui_health::kInitialized) != 0);
  in.time_ns = kTickNs;
  CHECK((f.step(in).health & (ekf_ui_health::kGap | ekf_ui_health::kInitialized)) == 0);
  in.time_ns = kTickNs + kTickNs / 2 - 1;
  CHECK((f.step(in).health & ekf_ui_health::kGap) != 0);
}

TEST_CASE("clutch state: valid with a finite slip speed", "[torque][clutch_state][valid]") {
  ClutchStateDetector det{ClutchStateParams{}};
  ClutchStateOutput o = det.step(ClutchStateInput{20.0, 20.0, 3.0, true});
  CHECK(o.valid);
  CHECK(o.state == ClutchState::kOvertaken);
  o = det.step(ClutchStateInput{20.0, 20.0, 1.0, true});  // below the open threshold
  CHECK(o.valid);
  CHECK(o.state == ClutchState::kOpen);
  o = det.step(ClutchStateInput{kNaN, 20.0, 3.0, true});
  CHECK_FALSE(o.valid);
  CHECK(o.state == ClutchState::kUnknown);
}

TEST_CASE("acceleration phase: valid with a valid, finite a_x", "[torque][accel][valid]") {
  AccelerationPhase ph{AccelPhaseParams{}};
  CHECK(ph.step(AccelPhaseInput{0, 1.0, true, false}).valid);
  CHECK_FALSE(ph.step(AccelPhaseInput{kTickNs, 1.0, false, false}).valid);
  CHECK_FALSE(ph.step(AccelPhaseInput{2 * kTickNs, kNaN, true, false}).valid);
  const AccelPhaseOutput o = ph.step(AccelPhaseInput{3 * kTickNs, 1.0, true, false});
  CHECK(o.valid);
  CHECK(o.accelerating);
}

TEST_CASE("slip compensation: valid with a finite slip speed", "[torque][slip_comp][valid]") {
  SlipCompensation sc{SlipCompensationParams{}};
  SlipCompensationOutput o = sc.step(SlipCompensationInput{0, 2.0, 0.4, ClutchState::kSlip});
  CHECK(o.valid);
  CHECK(o.delta_v_f_mps != 0.0);
  o = sc.step(SlipCompensationInput{kTickNs, kNaN, 0.4, ClutchState::kSlip});
  CHECK_FALSE(o.valid);
  CHECK(o.delta_v_f_mps == 0.0);
}
