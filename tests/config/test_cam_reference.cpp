// estimators.cam_reference: the home-stop check's keys load, default to off, and mistakes are
// errors at their position.
#include <cmath>

#include "config_test_support.hpp"

namespace {

std::string with_section(const std::string& body) {
  return mutate("estimators:\n  vehicle_speed:",
                "estimators:\n  cam_reference:\n" + body + "  vehicle_speed:");
}

}  // namespace

TEST_CASE("the home-stop check is off without home_stop_v and loads its keys", "[config][cam]") {
  const auto plain = load_config(kExample);
  REQUIRE(plain.ok());
  const auto& d = plain.config.pipeline.cam_reference;
  CHECK(std::isnan(d.home_stop_v));
  CHECK(!d.compensate);
  CHECK(d.period_s == Approx(0.01));  // from the tick period
  const auto r = load_config_text(with_section("    home_stop_v: 0.512\n"
                                               "    tolerance_v: 0.04\n"
                                               "    capture_v: 0.25\n"
                                               "    compensate: true\n"),
                                  kExample);
  for (const auto& e : r.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(r.ok());
  const auto& p = r.config.pipeline.cam_reference;
  CHECK(p.home_stop_v == Approx(0.512));
  CHECK(p.tolerance_v == Approx(0.04));
  CHECK(p.capture_v == Approx(0.25));
  CHECK(p.compensate);
}

TEST_CASE("home-stop check mistakes are errors at their position", "[config][cam]") {
  const std::string unknown = with_section("    home_stop: 0.5\n");
  const auto e = one_error(unknown, "home_stop");
  CHECK(e.line == line_of(unknown, "    home_stop: 0.5"));
  one_error(with_section("    tolerance_v: -0.1\n"), "tolerance_v");
  const std::string narrow = with_section("    tolerance_v: 0.2\n    capture_v: 0.1\n");
  const auto n = one_error(narrow, "'estimators.cam_reference.capture_v' must exceed");
  CHECK(n.line == line_of(narrow, "    capture_v: 0.1"));
}
