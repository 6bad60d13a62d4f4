// The trigger of Table 2.1 and the release-slip trigger.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "tcestd/estimators/touchpoint/trigger.hpp"
#include "touchpoint_cases.hpp"

using namespace tcestd::est;
using namespace tcestd::test;

TEST_CASE("trigger: every Table 2.1 condition gates estimation", "[touchpoint][trigger]") {
  TriggerParams p;
  p.min_dwell_s = 0.0;
  TouchpointTrigger t(p);
  TriggerInput in;
  in.vehicle_speed_mps = 10;
  in.vehicle_speed_valid = true;
  in.motor_voltage_v = -1.0;
  in.ball_velocity_mps = -1e-3;
  in.ball_m = 2e-3;
  in.actuator_valid = true;
  in.nominal_touchpoint_m = 1.5e-3;
  in.slip_rpm = 50;
  in.slip_valid = true;
  CHECK(t.step(in).active);
  auto fails = [&](auto mutate) {
    TriggerInput j = in;
    mutate(j);
    t.reset();
    return !t.step(j).active;
  };
  CHECK(fails([](TriggerInput& j) { j.vehicle_speed_mps = 1.0; }));
  CHECK(fails([](TriggerInput& j) { j.motor_voltage_v = 0.5; }));
  CHECK(fails([](TriggerInput& j) { j.ball_velocity_mps = 1e-4; }));
  CHECK(fails([](TriggerInput& j) { j.ball_velocity_mps = -1e-2; }));
  CHECK(fails([](TriggerInput& j) { j.ball_m = 1.4e-3; }));
  CHECK(fails([](TriggerInput& j) { j.motor_brake = true; }));
  CHECK(fails([](TriggerInput& j) { j.steering_angle_rad = 0.3; }));
  CHECK(fails([](TriggerInput& j) { j.vehicle_brake = true; }));
  CHECK(fails([](TriggerInput& j) { j.slip_rpm = 2.0; }));
  CHECK(fails([](TriggerInput& j) { j.slip_rpm = 400.0; }));
  CHECK(fails([](TriggerInput& j) { j.motor_voltage_v = std::nan(""); }));
  CHECK(fails([](TriggerInput& j) { j.vehicle_brake_known = false; }));
  // The dwell: conditions must hold min_dwell_s first.
  p.min_dwell_s = 0.05;
  TouchpointTrigger d(p);
  int first = -1;
  for (int k = 0; k < 10; ++k)
    if (d.step(in).active && first < 0) first = k;
  CHECK(first == 4);  // five samples held: 0.05 s
}

TEST_CASE("trigger: the release slip takes the release, not the hold or the open clutch",
          "[touchpoint][trigger]") {
  // A hand-made end of an engagement as the stage sees it (x_c0 1.5 mm, the scheme's estimate
  // 1.6 mm), every other row true: a hold with the cam still and +4 V against the spring; the
  // release, the ball moving back at 0.1 mm/s with 0.5 V; the ball between x_c0 and the
  // estimate (open by the estimate), still moving back; the ball short of x_c0.
  struct Tick {
    int phase;  // 0 hold, 1 release, 2 between x_c0 and the estimate, 3 short of x_c0
    double ball_m, vel_mps, u_v;
  };
  std::vector<Tick> ticks;
  for (int k = 0; k < 10; ++k) ticks.push_back({0, 2.0e-3, 0.0, 4.0});
  for (int k = 0; k < 10; ++k) ticks.push_back({1, 1.90e-3 - 2.0e-5 * k, -1.0e-4, 0.5});
  for (int k = 0; k < 10; ++k) ticks.push_back({2, 1.59e-3 - 1.0e-6 * k, -1.0e-4, 0.5});
  for (int k = 0; k < 5; ++k) ticks.push_back({3, 1.40e-3, -1.0e-4, 0.5});
  const auto active_per_phase = [&](TriggerMode mode, double estimate_m) {
    TriggerParams p;  // the example vehicle's band and signs (docs/touchpoint.md)
    p.mode = mode;
    p.motor_voltage_min_v = -12.0;
    p.motor_voltage_max_v = 12.0;
    p.ball_velocity_min_mps = -1.0e-3;
    p.ball_velocity_max_mps = 0.0;
    p.slip_min_rpm = -5.0;
    p.min_dwell_s = 0.0;
    TouchpointTrigger t(p);
    std::array<int, 4> n{};
    for (const Tick& k : ticks) {
      TriggerInput in;
      in.vehicle_speed_mps = 5.0;
      in.vehicle_speed_valid = true;
      in.motor_voltage_v = k.u_v;
      in.ball_velocity_mps = k.vel_mps;
      in.ball_m = k.ball_m;
      in.actuator_valid = true;
      in.nominal_touchpoint_m = 1.5e-3;
      in.touchpoint_estimate_m = estimate_m;
      in.slip_rpm = 0.0;
      in.slip_valid = true;
      if (t.step(in).active) ++n[static_cast<std::size_t>(k.phase)];
    }
    return n;
  };
  // The table as written admits the still cam and the ball short of the real touchpoint.
  CHECK(active_per_phase(TriggerMode::kTable, 1.6e-3) == std::array<int, 4>{10, 10, 10, 0});
  // The release slip takes the release only.
  CHECK(active_per_phase(TriggerMode::kReleaseSlip, 1.6e-3) == std::array<int, 4>{0, 10, 0, 0});
  // Without an estimate it tests against x_c0.
  CHECK(active_per_phase(TriggerMode::kReleaseSlip, std::nan("")) ==
        std::array<int, 4>{0, 10, 10, 0});
  // The speed threshold: a ball creeping back slower than it is a hold.
  TriggerParams p;
  p.mode = TriggerMode::kReleaseSlip;
  p.motor_voltage_max_v = 12.0;
  p.min_dwell_s = 0.0;
  p.slip_min_rpm = -5.0;
  TouchpointTrigger t(p);
  TriggerInput in;
  in.vehicle_speed_mps = 5.0;
  in.vehicle_speed_valid = true;
  in.ball_m = 2.0e-3;
  in.actuator_valid = true;
  in.nominal_touchpoint_m = 1.5e-3;
  in.touchpoint_estimate_m = 1.6e-3;
  in.slip_valid = true;
  in.ball_velocity_mps = -0.5 * p.min_release_speed_mps;
  CHECK_FALSE(t.step(in).active);
  in.ball_velocity_mps = -2.0 * p.min_release_speed_mps;
  CHECK(t.step(in).active);
}
