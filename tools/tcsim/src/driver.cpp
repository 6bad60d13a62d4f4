// The driver and the scenario's progress: segment by segment, the pedal, brake, gear, grade and
// road a segment asks for, a target speed held by a PI on the pedal.
#include <algorithm>
#include <cmath>

#include "simulator_impl.hpp"

namespace tcestd::sim {

void Simulator::Impl::advance_segment() {
  seg_t = 0.0;
  drv_integ *= 0.5;
  if (++seg >= sc.segments.size()) {
    seg = 0;
    if (++rep >= sc.repeat) finished = true;
  }
}

void Simulator::Impl::drive(double t) {
  const Segment& s = segment();
  in.brake = s.brake;
  in.gear_request = s.gear;
  in.grade_rad = std::atan((s.grade_pct ? *s.grade_pct : sc.grade_pct) / 100.0);
  in.road_mu = s.mu ? *s.mu : sc.mu;
  if (s.speed_mps) {
    // A driver holding a target speed: the target moves at accel_mps2, a PI on speed works
    // the pedal, the brake takes over when well above it.
    const double step = s.accel_mps2 * dt;
    v_target += std::clamp(*s.speed_mps - v_target, -1.5 * step, step);
    const double e = v_target - veh.speed();
    drv_integ = std::clamp(drv_integ + 0.04 * e * dt, -0.2, 0.5);
    const double ff = 0.06 + 0.00035 * v_target * v_target;
    in.pedal = std::clamp(ff + 0.18 * e + drv_integ, 0.0, 1.0);
    in.brake = std::max(s.brake, std::clamp(-0.15 * (e + 0.8), 0.0, 0.6));
    // Stopping: hold the car on the brake once the target is standstill.
    if (*s.speed_mps < 0.1 && v_target < 0.1 && veh.speed() < 2.0)
      in.brake = std::max(in.brake, 0.3);
    if (in.brake > 0.0) in.pedal = 0.0;
  } else {
    const double p0 = s.pedal.value_or(0.0);
    const double p1 = s.pedal_end.value_or(p0);
    in.pedal = p0 + (p1 - p0) * std::clamp(seg_t / s.duration_s, 0.0, 1.0);
    v_target = veh.speed();
  }
  (void)t;
}

bool Simulator::Impl::segment_over() const {
  const Segment& s = segment();
  if (seg_t >= s.duration_s - 1e-9) return true;
  if (s.until_speed_above_mps && veh.speed() > *s.until_speed_above_mps) return true;
  if (s.until_speed_below_mps && veh.speed() < *s.until_speed_below_mps) return true;
  return false;
}

}  // namespace tcestd::sim
