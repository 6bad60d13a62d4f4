// The one line of a vehicle's key values that `tcsim --write-vehicle` prints (family.hpp
// describe_vehicle).
#include "tcestd/tcsim/family.hpp"

#include <cstdio>
#include <string>

#include "family_draw.hpp"

namespace tcestd::sim {

using namespace family;

std::string describe_vehicle(std::uint64_t n, const PlantParams& p, const BusLayout& bus) {
  char b[512];
  const auto& a = p.actuator;
  const auto& c = p.controller;
  std::snprintf(
      b, sizeof b,
      "vehicle %llu: %.0f kg, wheelbase %.2f m, tire r0 %.3f m, %d gears, axle %.2f, %d teeth, "
      "ABS %s%s, tire law %s, cam 0-%.2f rad (touchpoint at %.2f rad, standby %.2f), i_r %.0f, "
      "%s reference, %s release, lock request %.0f N*m; ids",
      static_cast<unsigned long long>(n), p.tire.mass_kg,
      p.tire.cg_to_front_axle_m + p.tire.cg_to_rear_axle_m, p.tire.unloaded_radius_m[0],
      p.powertrain.gear_count, p.driveline.front_diff_ratio, p.sensors.tone_wheel_teeth,
      p.sensors.abs_method == AbsSpeedMethod::kCountingWindow ? "counting window" : "edge period",
      p.sensors.abs_filter_tau_s > 0.0 ? " + low-pass" : "",
      p.tire.law == TireLaw::kExponential ? "exponential" : "magic formula", a.theta2_max_rad,
      invert([&](double t) { return ball_at(a, t); }, a.touchpoint_initial_m, a.theta2_min_rad,
             a.theta2_max_rad),
      c.standby_theta2_rad, a.reduction_ratio,
      c.profile == ReferenceProfile::kRateLimited ? "rate-limited" : "low-pass",
      c.release == ReleaseStrategy::kSpringReturn ? "spring-return" : "position-controlled",
      c.lock_request_nm);
  std::string out = b;
  for (const BusMessage& m : bus.messages) {
    std::snprintf(b, sizeof b, " %s 0x%X%s%s", m.name.c_str(), m.id, m.extended ? "x" : "",
                  m.motorola ? "(M)" : "");
    out += b;
  }
  return out;
}

}  // namespace tcestd::sim
