// The converter characteristic TR(SR) (docs/torque.md, "The converter characteristic") and the
// pipeline's T_to from it where the bus has no torque-ratio signal.
#include <catch2/catch.hpp>

#include <cmath>

#include "../support/counting_new.hpp"
#include "tcestd/estimators/pipeline.hpp"
#include "tcestd/estimators/torque/converter.hpp"

using namespace tcestd::est;

namespace {

ConverterParams characteristic() {
  ConverterParams p;
  const double sr[] = {0.0, 0.5, 0.8, 0.9, 1.0};
  const double tr[] = {2.0, 1.5, 1.1, 1.0, 1.0};
  for (std::size_t k = 0; k < 5; ++k) {
    p.speed_ratio[k] = sr[k];
    p.torque_ratio[k] = tr[k];
  }
  p.points = 5;
  return p;
}

}  // namespace

TEST_CASE("TR(SR) interpolates linearly between the points and clamps outside", "[converter]") {
  ConverterParams p = characteristic();
  REQUIRE(converter_torque_ratio(p, 0.0) == 2.0);
  REQUIRE(converter_torque_ratio(p, 0.25) == Approx(1.75));
  REQUIRE(converter_torque_ratio(p, 0.5) == Approx(1.5));
  REQUIRE(converter_torque_ratio(p, 0.65) == Approx(1.3));
  REQUIRE(converter_torque_ratio(p, 0.85) == Approx(1.05));
  REQUIRE(converter_torque_ratio(p, 0.95) == 1.0);  // above the coupling point
  REQUIRE(converter_torque_ratio(p, -0.2) == 2.0);  // clamped to the first point
  REQUIRE(converter_torque_ratio(p, 1.3) == 1.0);   // overrun: a fluid coupling
  REQUIRE(converter_torque_ratio(p, std::nan("")) == 1.0);
  // A table that starts above SR 0 and ends below the coupling point: clamped to its ends.
  p.speed_ratio[0] = 0.2;
  p.points = 3;
  REQUIRE(converter_torque_ratio(p, 0.1) == 2.0);
  REQUIRE(converter_torque_ratio(p, 0.9) == Approx(1.1));
  p.points = 0;
  REQUIRE(converter_torque_ratio(p, 0.3) == 1.0);  // none configured
}

TEST_CASE("TR from the speeds: lock-up and a stopped engine give 1", "[converter]") {
  const ConverterParams p = characteristic();
  REQUIRE(converter_torque_ratio(p, 200.0, 50.0, false) == Approx(1.75));  // SR 0.25
  REQUIRE(converter_torque_ratio(p, 200.0, 50.0, true) == 1.0);            // locked
  REQUIRE(converter_torque_ratio(p, 5.0, 0.0, false) == 1.0);              // not running
  REQUIRE(converter_torque_ratio(p, 80.0, 0.0, false) == 2.0);             // stall at idle
}

namespace {

struct Rig {
  PipelineParams params;
  Snapshot s;
  Rig() {
    params.driveline.gear_count = 2;
    params.driveline.gear_ratios[1] = 4.0;
    params.driveline.gear_ratios[2] = 2.5;
    params.driveline.converter = characteristic();
    params.vehicle.rear_diff_ratio = 3.0;
    share_vehicle(params);
    s[Role::kEngineTorque] = Sample{300.0, true};
    s[Role::kGear] = Sample{1.0, true};
    s[Role::kWheelSpeedFl] = s[Role::kWheelSpeedFr] = Sample{5.0, true};
    s[Role::kWheelSpeedRl] = s[Role::kWheelSpeedRr] = Sample{5.0, true};
    s[Role::kAccelX] = Sample{1.0, true};
  }
};

constexpr std::uint16_t kBit = output_health::kConverterFromCharacteristic;

}  // namespace

TEST_CASE("the pipeline's T_to takes TR(SR) where the bus has no torque ratio", "[converter]") {
  Rig rig;
  Snapshot& s = rig.s;
  SECTION("engine and turbine speeds from the bus") {
    s[Role::kEngineSpeed] = Sample{200.0, true};
    s[Role::kTurbineSpeed] = Sample{100.0, true};  // SR 0.5: TR 1.5
    Pipeline pipe(rig.params);
    const Outputs o = pipe.step(s);
    REQUIRE(o.t_to_nm == Approx(300.0 * 1.5 * 4.0));
    REQUIRE(o.health & kBit);
  }
  SECTION("the turbine speed from the rear wheels through i_rd and the gear") {
    s[Role::kEngineSpeed] = Sample{240.0, true};  // w_t = 5 * 3 * 4 = 60: SR 0.25, TR 1.75
    Pipeline pipe(rig.params);
    const Outputs o = pipe.step(s);
    REQUIRE(o.t_to_nm == Approx(300.0 * 1.75 * 4.0));
    REQUIRE(o.health & kBit);
  }
  SECTION("the lock-up clutch engaged: TR 1 without any speed") {
    s[Role::kConverterLocked] = Sample{1.0, true};
    s[Role::kGear] = Sample{2.0, true};
    Pipeline pipe(rig.params);
    const Outputs o = pipe.step(s);
    REQUIRE(o.t_to_nm == Approx(300.0 * 2.5));
    REQUIRE(o.health & kBit);
  }
  SECTION("a valid torque_ratio wins; no engine speed: the gear alone, bit clear") {
    s[Role::kEngineSpeed] = Sample{200.0, true};
    s[Role::kTurbineSpeed] = Sample{100.0, true};
    s[Role::kTorqueRatio] = Sample{7.0, true};
    Pipeline pipe(rig.params);
    Outputs o = pipe.step(s);
    REQUIRE(o.t_to_nm == Approx(300.0 * 7.0));
    REQUIRE_FALSE(o.health & kBit);
    s[Role::kTorqueRatio].valid = false;
    s[Role::kEngineSpeed].valid = false;
    o = pipe.step(s);
    REQUIRE(o.t_to_nm == Approx(300.0 * 4.0));
    REQUIRE_FALSE(o.health & kBit);
  }
  SECTION("no characteristic configured: the gear alone") {
    rig.params.driveline.converter.points = 0;
    s[Role::kEngineSpeed] = Sample{200.0, true};
    s[Role::kTurbineSpeed] = Sample{100.0, true};
    Pipeline pipe(rig.params);
    const Outputs o = pipe.step(s);
    REQUIRE(o.t_to_nm == Approx(300.0 * 4.0));
    REQUIRE_FALSE(o.health & kBit);
  }
}

TEST_CASE("T_to from the characteristic allocates nothing", "[converter][alloc]") {
  Rig rig;
  rig.s[Role::kEngineSpeed] = Sample{200.0, true};
  Pipeline pipe(rig.params);
  for (int i = 0; i < 10; ++i) pipe.step(rig.s);
  REQUIRE(tcestd::test::allocation_counting_active());
  tcestd::test::AllocationScope allocations;
  double sum = 0.0;
  for (int i = 0; i < 1000; ++i) {
    rig.s.time_ns = (10 + i) * 10'000'000LL;
    rig.s[Role::kTurbineSpeed] = Sample{0.2 * i, true};
    sum += pipe.step(rig.s).t_to_nm;
  }
  REQUIRE(allocations.count() == 0);
  REQUIRE(std::isfinite(sum));
}
