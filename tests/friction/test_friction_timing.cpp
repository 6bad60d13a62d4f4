// The friction stage's estimators are indexed by sample, not by time (docs/friction.md "Ticks
// and gaps"): a hole in the ticks changes none of their updates.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "tcestd/estimators/friction/adaptive_table.hpp"
#include "tcestd/estimators/friction/mu_direct.hpp"
#include "tcestd/estimators/friction/torque_fusion.hpp"

using namespace tcestd::est;

namespace {

constexpr std::int64_t kTickNs = 10'000'000;

// The time of tick k, with a hole of `hole` ticks from tick 100 on (0: none).
std::int64_t tick_ns(int k, int hole) {
  return (k < 100 ? k : k + hole) * kTickNs;
}

}  // namespace

TEST_CASE("friction: a hole in the ticks changes no update", "[friction][gap]") {
  for (const int hole : {1, 5, 1000}) {
    CAPTURE(hole);
    AdaptiveTable table{AdaptiveTableParams{}}, table_gap{AdaptiveTableParams{}};
    MuDirect mu{MuDirectParams{}}, mu_gap{MuDirectParams{}};
    TorqueFusion fusion{TorqueFusionParams{}}, fusion_gap{TorqueFusionParams{}};
    const double arm = MuDirectParams{}.geometry.torque_arm_m();
    for (int k = 0; k < 300; ++k) {
      const double slip = 2.0 + 10.0 * std::fabs(std::sin(0.05 * k));
      const double f_n = 3000.0 + 500.0 * std::sin(0.03 * k);
      const double t_c = (0.1 + 0.001 * slip) * arm * f_n;
      const auto mu_in = [&](std::int64_t t) {
        return MuDirectInput{t, t_c, true, f_n, true, slip, true};
      };
      const MuDirectOutput m = mu.step(mu_in(tick_ns(k, 0)));
      const MuDirectOutput m_gap = mu_gap.step(mu_in(tick_ns(k, hole)));
      REQUIRE(m.fresh);
      CHECK(m.mu == m_gap.mu);
      // The table sees no time at all: the same samples, the same table.
      const AdaptiveTableOutput t = table.step(AdaptiveTableInput{slip, m.mu, true});
      const AdaptiveTableOutput t_gap = table_gap.step(AdaptiveTableInput{slip, m_gap.mu, true});
      CHECK(t.value == t_gap.value);
      CHECK(t.sd == t_gap.sd);
      const auto fu_in = [&](std::int64_t time) {
        return TorqueFusionInput{time, t_c, 40.0, true, arm * t.value * f_n, 30.0, true, f_n, slip};
      };
      const TorqueFusionOutput f = fusion.step(fu_in(tick_ns(k, 0)));
      const TorqueFusionOutput f_gap = fusion_gap.step(fu_in(tick_ns(k, hole)));
      CHECK(f.valid);
      CHECK(f.value_nm == f_gap.value_nm);
      CHECK(f.sd_nm == f_gap.sd_nm);
    }
    CHECK(table.state().updates == 300);
    CHECK(fusion.mean_square_disagreement() == fusion_gap.mean_square_disagreement());
  }
}
