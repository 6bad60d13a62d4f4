// How `tcestd calibrate` writes a fitted value in a fit's note and in the fragment.
#pragma once

#include <fmt/format.h>

#include <string>

namespace tcestd::daemon::calibration {

inline std::string fmt_value(double v) {
  return fmt::format("{:.6g}", v);
}

inline std::string se_text(double se) {
  return se >= 0.0 ? fmt::format("standard error {:.2g}", se)
                   : std::string("standard error not estimated");
}

// Key suffixes of (4.19)'s coefficients with their units, as the loader names them.
constexpr const char* kSuffix[3] = {"1_s4_per_m", "2_s2", "3_m"};

}  // namespace tcestd::daemon::calibration
