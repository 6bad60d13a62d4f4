#include <array>
#include <cmath>
#include <string>

#include "sections.hpp"

namespace tcestd::config::detail {

namespace {

std::string cam_text(const std::array<double, 4>& h) {
  return "[" + format_bound(h[0]) + ", " + format_bound(h[1]) + ", " + format_bound(h[2]) + ", " +
         format_bound(h[3]) + "]";
}

// `estimators.touchpoint.backstepping.cam_poly_m`: the backstepping scheme's g of (3.3) is the
// actuator's cam, configured once in `actuator` (docs/configuration.md "Old keys"). The old key
// is read as an alias while it states that same cam (a warning), and refused otherwise.
void old_backstepping_cam(const Ctx& ctx, const YAML::Node& poly,
                          const est::ActuatorParams& actuator) {
  std::array<double, 4> h{};
  if (!cam_polynomial(poly, h)) {
    ctx.error(poly.Mark(),
              "expected four finite numbers [h0 (m), h1 (m/rad), h2 (m/rad^2), "
              "h3 (m/rad^3)] for 'estimators.touchpoint.backstepping.cam_poly_m'");
    return;
  }
  const std::array<double, 4> g = est::cam_polynomial(actuator);
  const std::string cam = std::isfinite(actuator.cam_poly_m[0])
                              ? "'actuator.cam_poly_m' " + cam_text(g)
                              : "'actuator.cam_poly_m' (absent: the affine cam " + cam_text(g) +
                                    " of 'actuator.cam_intercept_m' and 'cam_slope_m_per_rad')";
  if (h == g)
    ctx.warning(poly.Mark(),
                "'estimators.touchpoint.backstepping.cam_poly_m' is an old name of the cam of " +
                    cam + "; remove it");
  else
    ctx.error(poly.Mark(), "'estimators.touchpoint.backstepping.cam_poly_m' " + cam_text(h) +
                               " is the cam of " + cam +
                               ", which the backstepping scheme uses; set it there");
}

}  // namespace

// Touchpoint estimation, Ch. 2-3 (docs/touchpoint.md): scheme, friction, Table 2.1 trigger,
// and the parameters of each scheme.
void parse_touchpoint(MapView& t, const est::ActuatorParams& actuator, est::TouchpointParams& p) {
  const auto at = [](const MapView& m, const char* key) {
    return m.has(key) ? m.node()[key].Mark() : m.mark();
  };
  using est::BallRampFrictionModel;
  using est::TouchpointScheme;
  choice(t, "scheme",
         std::array<std::pair<const char*, TouchpointScheme>, 4>{
             {{"adaptive", TouchpointScheme::kAdaptive},
              {"backstepping", TouchpointScheme::kBackstepping},
              {"direct", TouchpointScheme::kDirect},
              {"off", TouchpointScheme::kOff}}},
         p.scheme);
  const bool has_min = number(t, "touchpoint_min_m", p.touchpoint_min_m, kTravelM);
  const bool has_max = number(t, "touchpoint_max_m", p.touchpoint_max_m, kTravelM);
  if (!(p.touchpoint_min_m < p.touchpoint_max_m))
    t.ctx().error(at(t, has_max ? "touchpoint_max_m" : "touchpoint_min_m"),
                  "'estimators.touchpoint.touchpoint_min_m' must be below 'touchpoint_max_m'");
  (void)has_min;
  if (number(t, "initial_touchpoint_m", p.initial_touchpoint_m, kTravelM) &&
      (p.initial_touchpoint_m < p.touchpoint_min_m || p.initial_touchpoint_m > p.touchpoint_max_m))
    t.ctx().error(t.node()["initial_touchpoint_m"].Mark(),
                  "'estimators.touchpoint.initial_touchpoint_m' must lie within "
                  "[touchpoint_min_m, touchpoint_max_m]");
  number(t, "velocity_filter_tau_s", p.velocity_filter_tau_s, kTimeConstantS);

  MapView f(t.ctx(), t.take("friction"), "estimators.touchpoint.friction");
  est::BallRampFrictionParams& fp = p.friction;
  choice(f, "model",
         std::array<std::pair<const char*, BallRampFrictionModel>, 4>{
             {{"none", BallRampFrictionModel::kNone},
              {"coulomb", BallRampFrictionModel::kCoulomb},
              {"gkf", BallRampFrictionModel::kGkf},
              {"mgkf", BallRampFrictionModel::kMgkf}}},
         fp.model);
  number(f, "coulomb_n", fp.coulomb_n, non_negative(1e6));
  number(f, "coulomb_per_load", fp.coulomb_per_load, kRelative);
  number(f, "stiction_n", fp.stiction_n, non_negative(1e6));
  number(f, "stiction_per_load", fp.stiction_per_load, kRelative);
  number(f, "efficiency_share", fp.efficiency_share, non_negative(1.0));
  number(f, "viscous_n_s_per_m", fp.viscous_n_s_per_m, non_negative(1e9));
  number(f, "stribeck_velocity_mps", fp.stribeck_velocity_mps, positive(10.0));
  number(f, "stribeck_exponent", fp.stribeck_exponent, positive(100.0));
  number(f, "static_velocity_mps", fp.static_velocity_mps, non_negative(10.0));
  f.finish();

  MapView g(t.ctx(), t.take("trigger"), "estimators.touchpoint.trigger");
  est::TriggerParams& tr = p.trigger;
  choice(
      g, "mode",
      std::array<std::pair<const char*, est::TriggerMode>, 2>{
          {{"table", est::TriggerMode::kTable}, {"release_slip", est::TriggerMode::kReleaseSlip}}},
      tr.mode);
  number(g, "min_vehicle_speed_mps", tr.min_vehicle_speed_mps, non_negative(100.0));
  number(g, "motor_voltage_min_v", tr.motor_voltage_min_v, kVoltageV);
  number(g, "motor_voltage_max_v", tr.motor_voltage_max_v, kVoltageV);
  if (tr.motor_voltage_min_v > tr.motor_voltage_max_v)
    t.ctx().error(at(g, "motor_voltage_max_v"),
                  "'estimators.touchpoint.trigger.motor_voltage_min_v' must not exceed "
                  "'motor_voltage_max_v'");
  number(g, "ball_velocity_min_mps", tr.ball_velocity_min_mps, closed(-10.0, 10.0));
  number(g, "ball_velocity_max_mps", tr.ball_velocity_max_mps, closed(-10.0, 10.0));
  if (tr.ball_velocity_min_mps > tr.ball_velocity_max_mps)
    t.ctx().error(at(g, "ball_velocity_max_mps"),
                  "'estimators.touchpoint.trigger.ball_velocity_min_mps' must not "
                  "exceed 'ball_velocity_max_mps'");
  number(g, "ball_beyond_nominal_m", tr.ball_beyond_nominal_m, closed(-0.1, 0.1));
  number(g, "max_steering_angle_deg", tr.max_steering_angle_deg, positive(360.0));
  number(g, "slip_min_rpm", tr.slip_min_rpm, closed(-100'000.0, 100'000.0));
  number(g, "slip_max_rpm", tr.slip_max_rpm, closed(-100'000.0, 100'000.0));
  if (!(tr.slip_min_rpm < tr.slip_max_rpm))
    t.ctx().error(at(g, "slip_max_rpm"),
                  "'estimators.touchpoint.trigger.slip_min_rpm' must be below 'slip_max_rpm'");
  number(g, "min_dwell_s", tr.min_dwell_s, kTimeConstantS);
  number(g, "min_release_speed_mps", tr.min_release_speed_mps, non_negative(1.0));
  number(g, "ball_beyond_estimate_m", tr.ball_beyond_estimate_m, closed(-5.0e-3, 5.0e-3));
  g.finish();

  MapView a(t.ctx(), t.take("adaptive"), "estimators.touchpoint.adaptive");
  est::AdaptiveParams& ap = p.adaptive;
  if (number(a, "gamma", ap.gamma, positive()) && !(ap.gamma < 2.0))
    t.ctx().error(a.node()["gamma"].Mark(),
                  "expected 'estimators.touchpoint.adaptive.gamma' in (0, 2) (eq. 2.24)");
  number(a, "tau_rad2_per_nm2", ap.tau, positive(1e6));
  number(a, "min_regressor_rad_per_nm", ap.min_regressor_rad_per_nm, non_negative(1e6));
  number(a, "converged_sd_m", ap.converged_sd_m, kTravelM);
  number(a, "settle_tau_s", ap.settle_tau_s, kTimeConstantS);
  std::uint64_t n = 0;
  if (integer(a, "min_samples", n, 1u << 30)) ap.min_samples = static_cast<std::uint32_t>(n);
  a.finish();

  MapView b(t.ctx(), t.take("backstepping"), "estimators.touchpoint.backstepping");
  est::BacksteppingParams& bp = p.backstepping;
  number(b, "kappa_rad2", bp.kappa, positive(1e6));
  number(b, "initial_covariance_nm2", bp.initial_covariance, positive(1e12));
  number(b, "forgetting", bp.forgetting, kUnitInterval);
  number(b, "converged_sd_m", bp.converged_sd_m, kTravelM);
  if (integer(b, "min_samples", n, 1u << 30)) bp.min_samples = static_cast<std::uint32_t>(n);
  number(b, "reference_filter_tau_s", bp.reference_filter_tau_s, kTimeConstantS);
  number(b, "command_limit_v", bp.command_limit_v, positive(1000.0));
  if (boolean(b, "control", p.control) && p.control && p.scheme != TouchpointScheme::kBackstepping)
    t.ctx().error(b.node()["control"].Mark(),
                  "'estimators.touchpoint.backstepping.control: true' needs "
                  "'estimators.touchpoint.scheme: backstepping'");
  const YAML::Node poly = b.take("cam_poly_m");
  if (poly) old_backstepping_cam(t.ctx(), poly, actuator);
  b.finish();

  MapView d(t.ctx(), t.take("direct"), "estimators.touchpoint.direct");
  est::DirectParams& dp = p.direct;
  number(d, "window_m", dp.window_m, kTravelM);
  number(d, "baseline_tau_s", dp.baseline_tau_s, kPositiveTimeS);
  number(d, "slip_drop_rpm", dp.slip_drop_rpm, positive(100'000.0));
  number(d, "min_ball_velocity_mps", dp.min_ball_velocity_mps, non_negative(10.0));
  number(d, "min_vehicle_speed_mps", dp.min_vehicle_speed_mps, non_negative(100.0));
  number(d, "detection_lag_s", dp.detection_lag_s, kTimeConstantS);
  number(d, "average_gain", dp.average_gain, kUnitInterval);
  d.finish();
  t.finish();
}

}  // namespace tcestd::config::detail
