// The held-back validation of `tcestd calibrate` (validation.cpp): the held-back speed against
// the reference, and the relaxation length refused when it makes that speed worse.
#include <catch2/catch.hpp>

#include <cmath>

#include "../../daemon/src/calibration/validation.hpp"

using namespace tcestd::daemon::calibration;

TEST_CASE("the relaxation length is refused when it makes the held-back speed worse",
          "[calibrate][transient]") {
  std::vector<Row> rows(400);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    Row& r = rows[k];
    r.held = k >= 200;
    r.inputs_ok = r.v_ok = r.v_est_ok = true;
    r.a = 1.0;
    r.v_ref = 10.0;
    // Published 10.02 m/s on the held-back ticks (v_est at the wheel speeds' time, 0.02 s late).
    r.v_est = r.held ? 10.0 : 50.0;
  }
  const SpeedScore s = held_back_speed(rows, 0.02, 3.0);
  REQUIRE(s.ticks == 200);
  REQUIRE(s.rms_mps == Approx(0.02));
  rows[300].v_ref = 2.0;  // below the speed the fits take
  REQUIRE(held_back_speed(rows, 0.02, 3.0).ticks == 199);
  const SpeedScore zero{0.010, 200};
  REQUIRE(relaxation_speed_refusal({0.010 * (1.0 + kMaxSpeedWorsening) * 0.999, 200}, zero, 0.3)
              .empty());
  const std::string why =
      relaxation_speed_refusal({0.010 * (1.0 + kMaxSpeedWorsening) * 1.001, 200}, zero, 0.3);
  REQUIRE(why.find("held-back speed error") != std::string::npos);
  REQUIRE(why.find("0.300 m") != std::string::npos);
}
