// What the parts of the vehicle family (family.hpp) share: the vehicle's streams, one per
// purpose, a drawing tolerance, and the ball position of a cam with its inverse.
#pragma once

#include <cstdint>
#include <numbers>

#include "tcestd/tcsim/params.hpp"
#include "tcestd/tcsim/rng.hpp"

namespace tcestd::sim::family {

inline constexpr double kPi = std::numbers::pi;

// The vehicle's streams, one per purpose, keyed by n and salted so that vehicle n's numbers
// are not the drive's of seed n (the simulator's streams use ids 1-6).
enum Purpose : std::uint64_t {
  kBody = 101,
  kTires,
  kPowertrain,
  kDriveline,
  kCam,
  kClutch,
  kMotor,
  kController,
  kSensors,
  kStructure,
  kBus,
  kDesign,
  kCamSensor,
  kSensorStructure,
  kDesignSpring,  // the design spring's progression: a stream of its own, so the other design
                  // values keep their draws
  kTransSpeedsBus,
  kConverterDesign,
  kIntegrity,
};
inline Rng vstream(std::uint64_t n, Purpose p) {
  return stream(n ^ 0x7C5A3E2D91B04F63ull, p);
}

// Symmetric tolerance: v (1 + tol u), u uniform in [-1, 1].
inline double tol(Rng& r, double v, double rel) {
  return v * (1.0 + rel * r.uniform(-1.0, 1.0));
}

// The angle in [lo, hi] where the increasing f reaches y (bisection).
template <class F>
double invert(F f, double y, double lo, double hi) {
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < y ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The balls' position at cam angle t: the ball ramp over the cam polynomial.
inline double ball_at(const ActuatorTruth& a, double t) {
  return a.ball_ramp_gain * (((a.cam_h3 * t + a.cam_h2) * t + a.cam_h1) * t + a.cam_h0) +
         a.ball_ramp_offset_m;
}

// The cam polynomial's slope at t.
inline double cam_slope_at(const ActuatorTruth& a, double t) {
  return (3.0 * a.cam_h3 * t + 2.0 * a.cam_h2) * t + a.cam_h1;
}

}  // namespace tcestd::sim::family
