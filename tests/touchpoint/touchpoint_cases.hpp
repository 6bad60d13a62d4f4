// What the touchpoint tests share: the sample period, a drive voltage that keeps the actuator
// engaged and moving, tcsim's cubic cam, and the tally of a reported SD against the errors.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "tcestd/estimators/touchpoint/actuator_params.hpp"

namespace tcestd::test {

inline constexpr double kT = 0.01;

/// (ns) the time of tick k, ticks kT apart.
inline std::int64_t tick_ns(int k) {
  return static_cast<std::int64_t>(k) * 10'000'000;
}

// A voltage that holds the actuator beyond the touchpoint and keeps it moving a little.
inline double drive_voltage(int k) {
  return 8.0 + 1.5 * std::sin(0.7 * k * kT) + 0.8 * std::sin(5.3 * k * kT);
}

inline est::ActuatorParams cubic_cam(double operating_rad) {
  // tcsim's cam profile (3.3) and pack coordinate; the tangent at operating_rad.
  est::ActuatorParams a;
  a.cam_poly_m = {0.0, 0.016, -0.006917, 0.002315};
  a.ball_ramp_offset_m = -0.40e-3;
  a.operating_cam_rad = operating_rad;
  a.load_stiffness_nm_per_rad = 0.03;
  return a;
}

// How a reported SD covers the actual errors over many seeds: 55-85 % within 1 SD, more than
// 90 % within 2 SD, and "converged" almost never with an error above 3x its threshold.
struct SdTally {
  int n = 0, in1 = 0, in2 = 0, conv = 0, conv_bad = 0;
  void add(double err, double sd, bool converged, double converged_sd) {
    ++n;
    in1 += err < sd;
    in2 += err < 2.0 * sd;
    if (converged) {
      ++conv;
      conv_bad += err > 3.0 * converged_sd;
    }
  }
  void check() const {
    INFO("within 1 SD: " << in1 << "/" << n << ", within 2 SD: " << in2 << "/" << n
                         << ", converged " << conv << " (bad " << conv_bad << ")");
    CHECK(in1 > 0.55 * n);
    CHECK(in1 < 0.85 * n);
    CHECK(in2 > 0.90 * n);
    CHECK(conv > 0);
    CHECK(conv_bad <= conv / 50);
  }
};

}  // namespace tcestd::test
