// Whether a fitted value is one to write: determined by the data and inside the range its
// part allows (docs/torque.md, calibration: why each range).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"

namespace tcestd::daemon::calibration {

// The value a key has in the configuration given with -c (the design value), and the range a
// fitted value must fall in. Ranges relative to the design value come from the physics and
// the drawing tolerances of the part; they are not tuned on any vehicle.
struct Plausible {
  double design = 0.0;
  double lo = 0.0, hi = 0.0;
};

std::optional<Plausible> plausible(const config::Config& c, const std::string& key);

/// A positive estimate with a standard error below 20 % of it.
bool determined(double v, double se);

/// Empty when `v` (standard error `se`) is a value to accept for `key`; else why not.
std::string implausible(const config::Config& c, const std::string& key, double v, double se);

/// Empty when (4.19)'s coefficients `n` of an axle make a plausible radius change over
/// 0..a_ref; else why not, with the design values' change.
std::string compensation_why(const config::Config& c, char axle, const double (&n)[3],
                             double a_ref);

/// Refuse a fitted value: its note becomes "fitted VALUE, standard error SE" then `joint`
/// then `why`.
void withdraw(FitResult& f, const std::string& why, const char* joint = ": ");

/// Refuse every fitted value outside its plausible range, and the values fitted jointly with
/// a refused one. `a_ref` is the acceleration (4.19) is checked at.
void vet(const config::Config& c, double a_ref, std::vector<FitResult>& fits);

}  // namespace tcestd::daemon::calibration
