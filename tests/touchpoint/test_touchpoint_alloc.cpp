// No heap allocation inside step(): tests/support/counting_new.cpp counts every
// allocation of this test program; the pipeline with each touchpoint scheme runs many ticks
// after a warm-up and the count must not move.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "../support/counting_new.hpp"
#include "tcestd/estimators/pipeline.hpp"

using namespace tcestd::est;

namespace {
Snapshot snapshot(int k) {
  Snapshot s;
  s.time_ns = static_cast<std::int64_t>(k) * 10'000'000;
  const double w = 20.0 + 0.01 * k;
  for (Role r : {Role::kWheelSpeedFl, Role::kWheelSpeedFr}) s[r] = {w, true};
  for (Role r : {Role::kWheelSpeedRl, Role::kWheelSpeedRr}) s[r] = {w * 1.02, true};
  s[Role::kAccelX] = {1.0, true};
  s[Role::kMotorVoltage] = {-1.0 + std::sin(0.01 * k), true};
  s[Role::kCamPosition] = {2.5 + 0.2 * std::sin(0.003 * k), k % 97 != 0};  // some stale ticks
  s[Role::kEngineTorque] = {300.0, true};
  s[Role::kTorqueRatio] = {3.0, true};
  s[Role::kTirePressureFront] = {240e3, true};
  s[Role::kTirePressureRear] = {240e3, true};
  s[Role::kBrakeSwitch] = {0.0, true};
  s[Role::kClutchPositionRequest] = {1.8e-3 + 0.2e-3 * std::sin(0.002 * k), k % 89 != 0};
  return s;
}
}  // namespace

TEST_CASE("no allocation in the pipeline step with any touchpoint scheme", "[touchpoint][alloc]") {
  // The backstepping twice: estimation only, then in control mode (the law's command too).
  int run = 0;
  for (TouchpointScheme scheme : {TouchpointScheme::kAdaptive, TouchpointScheme::kBackstepping,
                                  TouchpointScheme::kBackstepping, TouchpointScheme::kDirect}) {
    PipelineParams p;
    p.touchpoint.scheme = scheme;
    p.touchpoint.control = run++ == 2;
    p.configured_inputs = ~0u;
    Pipeline pipe(p);
    for (int k = 0; k < 100; ++k) (void)pipe.step(snapshot(k));  // warm-up
    REQUIRE(tcestd::test::allocation_counting_active());
    tcestd::test::AllocationScope allocations;
    double sum = 0.0;
    int commands = 0;
    for (int k = 100; k < 20100; ++k) {
      const Outputs o = pipe.step(snapshot(k));
      sum += std::isfinite(o.x_ct_m) ? o.x_ct_m : 0.0;
      sum += std::isfinite(o.command_v) ? o.command_v : 0.0;
      commands += std::isfinite(o.command_v);
    }
    const long count = allocations.count();
    INFO("scheme " << static_cast<int>(scheme) << (p.touchpoint.control ? " control" : "")
                   << ", checksum " << sum);
    CHECK(count == 0);
    CHECK((commands > 10000) == p.touchpoint.control);  // the law ran where it should
  }
}
