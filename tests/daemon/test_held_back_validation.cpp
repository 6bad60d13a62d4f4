// The held-back validation of `tcestd calibrate` (validation.cpp): the gear-change window its
// T_f scores leave out, in integer ns at a realistic epoch; the held-back speed against the
// reference; and the relaxation length refused when it makes that speed worse.
#include <catch2/catch.hpp>

#include <cmath>

#include "../../daemon/src/calibration/validation.hpp"

using namespace tcestd::daemon::calibration;

namespace {
// 100 Hz from 1765000846.885253 s (the epoch of a log): gear 1, then 2 from tick `change`.
std::vector<Row> geared(std::size_t n, std::size_t change, std::size_t log = 0) {
  std::vector<Row> rows(n);
  for (std::size_t k = 0; k < n; ++k) {
    rows[k].log = log;
    rows[k].t_ns = 1765000846885253000 + static_cast<std::int64_t>(k) * 10'000'000;
    rows[k].t_s = double(rows[k].t_ns) * 1e-9;
    rows[k].gear_ok = true;
    rows[k].gear = k < change ? 1.0 : 2.0;
  }
  return rows;
}
std::size_t count(const std::vector<char>& v) {
  std::size_t n = 0;
  for (char c : v) n += c != 0;
  return n;
}
}  // namespace

TEST_CASE("the validation's gear-change window is 0.1 s before to 0.5 s after, edges included",
          "[calibrate]") {
  const std::vector<char> w = gear_change_window(geared(120, 60));
  REQUIRE(count(w) == 61);
  REQUIRE_FALSE(w[49]);
  REQUIRE(w[50]);
  REQUIRE(w[110]);
  REQUIRE_FALSE(w[111]);
  // Ticks without a valid gear pass over: 1, none, 1 is no change; 1, none, 2 one, at the 2.
  std::vector<Row> gap = geared(120, 60);
  for (std::size_t k = 40; k < 60; ++k) gap[k].gear_ok = false;
  REQUIRE(count(gear_change_window(gap)) == 61);
  for (std::size_t k = 60; k < 120; ++k) gap[k].gear = 1.0;
  REQUIRE(count(gear_change_window(gap)) == 0);
  // A new log is no gear change, and a change in one log opens no window in the next.
  std::vector<Row> two = geared(100, 100);
  const std::vector<Row> second = geared(100, 0, 1);
  two.insert(two.end(), second.begin(), second.end());
  REQUIRE(count(gear_change_window(two)) == 0);
}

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
