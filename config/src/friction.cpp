#include <array>
#include <cmath>

#include "sections.hpp"

namespace tcestd::config::detail {

// Friction coefficient and the adaptive table, Ch. 6 (docs/friction.md).
void parse_friction(MapView& f, est::ClutchFrictionParams& p) {
  const auto at = [](const MapView& m, const char* key) {
    return m.node()[key] ? m.node()[key].Mark() : m.mark();
  };
  boolean(f, "enabled", p.enabled);
  est::ClutchGeometry& g = p.direct.geometry;
  number(f, "surfaces", g.surfaces, positive(1000.0));
  number(f, "inner_radius_m", g.inner_radius_m, kRadiusM);
  const bool has_outer = number(f, "outer_radius_m", g.outer_radius_m, kRadiusM);
  if (!(g.inner_radius_m < g.outer_radius_m))
    f.ctx().error(at(f, has_outer ? "outer_radius_m" : "inner_radius_m"),
                  "'estimators.friction.inner_radius_m' must be below 'outer_radius_m' (eq. 6.2)");
  number(f, "min_normal_force_n", p.direct.min_normal_force_n, non_negative(1e7));
  number(f, "min_slip_rpm", p.direct.min_slip_rpm, kSlipRpm);
  number(f, "min_mu", p.direct.min_mu, non_negative(10.0));
  const bool has_max_mu = number(f, "max_mu", p.direct.max_mu, positive(10.0));
  if (!(p.direct.min_mu < p.direct.max_mu))
    f.ctx().error(at(f, has_max_mu ? "max_mu" : "min_mu"),
                  "'estimators.friction.min_mu' must be below 'max_mu'");
  boolean(f, "fuse", p.fuse);
  number(f, "normal_force_sd_floor_n", p.normal_force_sd_floor_n, non_negative(1e7));

  MapView fu(f.ctx(), f.take("fusion"), "estimators.friction.fusion");
  est::TorqueFusionParams& fp = p.fusion;
  number(fu, "min_slip_rpm", fp.min_slip_rpm, kSlipRpm);
  number(fu, "initial_bias_sd_nm", fp.initial_bias_sd_nm, non_negative(100'000.0));
  number(fu, "min_bias_sd_nm", fp.min_bias_sd_nm, non_negative(100'000.0));
  number(fu, "bias_time_constant_samples", fp.bias_time_constant_samples, kSamples);
  number(fu, "shared_error_rel", fp.shared_error_rel, kRelative);
  if (fp.bias_time_constant_samples < 1.0)
    fu.ctx().error(at(fu, "bias_time_constant_samples"),
                   "'estimators.friction.fusion.bias_time_constant_samples' must be at least 1");
  fu.finish();

  MapView t(f.ctx(), f.take("table"), "estimators.friction.table");
  est::AdaptiveTableParams& tp = p.table;
  const YAML::Node nodes = t.take("nodes_rpm");
  if (nodes) {
    bool ok = nodes.IsSequence() && nodes.size() >= 2 && nodes.size() <= est::kMaxTableNodes;
    std::array<double, est::kMaxTableNodes> xs{};
    for (std::size_t i = 0; ok && i < nodes.size(); ++i) {
      try {
        xs[i] = nodes[i].as<double>();
        ok = std::isfinite(xs[i]) && kSlipRpm.contains(xs[i]) && (i == 0 || xs[i] > xs[i - 1]);
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok) {
      t.ctx().error(nodes.Mark(),
                    "expected 2 to 64 strictly increasing numbers in [0, 100000] "
                    "(rpm) for 'estimators.friction.table.nodes_rpm'");
    } else {
      tp.nodes_rpm = xs;
      tp.node_count = nodes.size();
    }
  }
  number(t, "initial_value", tp.initial_value, positive(10.0));
  number(t, "forgetting", tp.forgetting, kUnitInterval);
  if (!(tp.forgetting > 0.0))
    t.ctx().error(at(t, "forgetting"),
                  "expected 'estimators.friction.table.forgetting' in (0, 1] (beta of eq. 6.10)");
  number(t, "initial_information", tp.initial_information, positive(1e12));
  number(t, "floor_information", tp.floor_information, non_negative(1e12));
  number(t, "initial_residual_sd", tp.initial_residual_sd, positive(1000.0));
  number(t, "residual_time_constant_samples", tp.residual_time_constant_samples, kSamples);
  if (tp.residual_time_constant_samples < 1.0)
    t.ctx().error(at(t, "residual_time_constant_samples"),
                  "'estimators.friction.table.residual_time_constant_samples' must be at least 1");
  t.finish();
  f.finish();
}

}  // namespace tcestd::config::detail
