// load_config_text: the configuration's sections read in order (sections.hpp) into one Config,
// then the values its parts share; load_config reads the file first.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>

#include "dbc_sources.hpp"
#include "readers.hpp"
#include "sections.hpp"
#include "tcestd/config/bounded_file.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/config/layers.hpp"

namespace tcestd::config {

std::string ConfigError::to_string() const {
  std::ostringstream s;
  s << file;
  if (line > 0) s << ':' << line << ':' << column;
  s << ": " << message;
  return s.str();
}

namespace {

using detail::Ctx;
using detail::LoadedDbc;
using detail::MapView;

// The touchpoint stage works on the actuator and the tick of this configuration.
void bind_touchpoint(const Ctx& ctx, const MapView& actuator, Config& c) {
  est::TouchpointParams& tpp = c.pipeline.touchpoint;
  tpp.actuator = c.actuator;
  tpp.period_s = static_cast<double>(c.tick.period_ns) * 1e-9;
  c.pipeline.cam_reference.period_s = tpp.period_s;
  if (!std::isfinite(tpp.initial_touchpoint_m) && tpp.touchpoint_min_m < tpp.touchpoint_max_m &&
      (c.actuator.nominal_touchpoint_m < tpp.touchpoint_min_m ||
       c.actuator.nominal_touchpoint_m > tpp.touchpoint_max_m))
    ctx.error(actuator.mark(),
              "'actuator.nominal_touchpoint_m' lies outside "
              "[estimators.touchpoint.touchpoint_min_m, touchpoint_max_m]; "
              "widen the bounds or set 'initial_touchpoint_m'");
}

}  // namespace

LoadResult load_config_text(const std::string& text, const std::string& path,
                            const LoadOptions& options) {
  LoadResult res;
  res.config.path = path;
  Ctx ctx{path, &res.errors, {}, &res.key_warnings};
  res.errors.reserve(1);
  if (text.size() > kMaxConfigBytes) {
    ctx.error(YAML::Mark::null_mark(), "is " + std::to_string(text.size()) + " bytes, above the " +
                                           format_byte_limit(kMaxConfigBytes) +
                                           " limit for a configuration file");
    return res;
  }
  try {
    LayeredDocument doc = read_layers(text, path, ctx);
    res.config.layers = std::move(doc.layers);
    const YAML::Node root = doc.root;
    if (!root.IsDefined()) return res;
    Config& c = res.config;
    MapView top(ctx, root, "configuration");
    bool strict_key = false;
    detail::boolean(top, "strict_dbc", strict_key);
    c.strict_dbc = options.strict_dbc || strict_key;
    const std::vector<LoadedDbc> dbcs = detail::load_dbcs(ctx, top.take("dbc"), c.strict_dbc);

    MapView can_view(ctx, top.take("can"), "can");
    detail::parse_can(can_view, c);
    MapView tick(ctx, top.take("tick"), "tick");
    detail::parse_tick(tick, dbcs, c.tick);
    detail::parse_inputs(ctx, root, top.take("inputs"), dbcs, c);
    detail::parse_integrity(ctx, top.take("integrity"), dbcs, c);

    MapView vehicle(ctx, top.take("vehicle"), "vehicle");
    detail::parse_vehicle(vehicle, c);
    MapView tires(ctx, top.take("tires"), "tires");
    detail::parse_tires(tires, c.pipeline);
    MapView actuator(ctx, top.take("actuator"), "actuator");
    detail::parse_actuator(actuator, c.actuator);
    MapView estimators(ctx, top.take("estimators"), "estimators");
    detail::parse_estimators(estimators, c.actuator, c.pipeline);
    MapView outputs(ctx, top.take("outputs"), "outputs");
    detail::parse_outputs(outputs, dbcs, c);
    MapView live(ctx, top.take("live"), "live");
    detail::parse_live(live, c.live);
    MapView logging(ctx, top.take("logging"), "logging");
    detail::parse_logging(logging, c.logging);
    top.finish();

    for (std::size_t r = 0; r < est::kRoleCount; ++r)
      if (c.inputs[r].configured) c.pipeline.configured_inputs |= 1u << r;
    detail::sort_dbc_problems(ctx, dbcs, res);
    for (const LoadedDbc& d : dbcs) {
      if (!d.failed) c.dbcs.push_back(d.db);
      c.dbc_paths.push_back(d.path);
    }
    detail::share_parameters(c);
    bind_touchpoint(ctx, actuator, c);
  } catch (const YAML::Exception& e) {
    // yaml-cpp throws on shapes the walk above did not anticipate; report, never crash.
    ctx.error(e.mark, std::string("unexpected structure: ") + e.what());
  } catch (const std::exception& e) {
    // std::bad_alloc above all (a document of many nodes): an error, and the partial
    // configuration is never used because errors is not empty.
    try {
      res.errors.push_back({path, 0, 0, std::string("cannot load the configuration: ") + e.what()});
    } catch (...) {
      // The slot reserved at the start takes an empty error without allocating: ok() stays
      // false.
      if (res.errors.empty()) res.errors.emplace_back();
    }
  }
  return res;
}

LoadResult load_config(const std::string& path, const LoadOptions& options) {
  const FileText file = read_regular_file(path, kMaxConfigBytes);
  if (!file.ok()) {
    using Outcome = FileText::Outcome;
    const bool system_reason =
        file.outcome == Outcome::kCannotOpen || file.outcome == Outcome::kCannotRead;
    LoadResult res;
    res.config.path = path;
    res.errors.push_back({path, 0, 0,
                          system_reason ? "cannot read configuration: " + file.why
                                        : file.why + (file.outcome == Outcome::kTooLarge
                                                          ? " for a configuration file"
                                                          : std::string())});
    return res;
  }
  return load_config_text(file.text, path, options);
}

}  // namespace tcestd::config
