#include "tcestd/tcsim/scenario.hpp"

#include "tcestd/config/yaml_map.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace tcestd::sim {

namespace {

// The project's checked mappings: unknown keys and wrong shapes reported with their position.
using Ctx = config::yaml::ErrorSink;
using Map = config::yaml::MapView;

std::optional<double> number(Map& m, const char* key, double lo, double hi) {
  const YAML::Node n = m.take(key);
  if (!n) return std::nullopt;
  double v = 0.0;
  const bool ok = config::yaml::scalar_number(n, v);
  if (!ok || !std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << "expected a number in [" << lo << ", " << hi << "] for '" << m.where() << "." << key
      << "'";
    m.ctx().error(n.Mark(), s.str());
    return std::nullopt;
  }
  return v;
}

std::optional<std::string> text(Map& m, const char* key) {
  const YAML::Node n = m.take(key);
  if (!n) return std::nullopt;
  if (!n.IsScalar()) {
    m.ctx().error(n.Mark(), std::string("expected a string for '") + m.where() + "." + key + "'");
    return std::nullopt;
  }
  return n.Scalar();
}

std::optional<bool> flag(Map& m, const char* key) {
  const YAML::Node n = m.take(key);
  if (!n) return std::nullopt;
  if (n.IsScalar() && (n.Scalar() == "true" || n.Scalar() == "false")) return n.Scalar() == "true";
  m.ctx().error(n.Mark(),
                std::string("expected true or false for '") + m.where() + "." + key + "'");
  return std::nullopt;
}

void read_segment(const Ctx& ctx, const YAML::Node& n, std::size_t idx, Scenario& s) {
  Map m(ctx, n, "segments[" + std::to_string(idx) + "]");
  Segment seg;
  seg.line = n.Mark().line + 1;
  if (auto d = number(m, "duration_s", 1e-3, 1e6))
    seg.duration_s = *d;
  else if (!m.take("duration_s"))
    ctx.error(n.Mark(), "expected 'duration_s' in " + m.where());
  seg.pedal = number(m, "pedal", 0.0, 1.0);
  seg.pedal_end = number(m, "pedal_end", 0.0, 1.0);
  seg.speed_mps = number(m, "speed_mps", 0.0, 60.0);
  if (auto a = number(m, "accel_mps2", 0.05, 8.0)) seg.accel_mps2 = *a;
  if (auto b = number(m, "brake", 0.0, 1.0)) seg.brake = *b;
  seg.grade_pct = number(m, "grade_pct", -30.0, 30.0);
  seg.mu = number(m, "mu", 0.05, 1.5);
  seg.until_speed_above_mps = number(m, "until_speed_above_mps", 0.0, 60.0);
  seg.until_speed_below_mps = number(m, "until_speed_below_mps", 0.0, 60.0);
  if (seg.pedal && seg.speed_mps)
    ctx.error(n.Mark(), "expected either 'pedal' or 'speed_mps' in " + m.where() + ", not both");
  const YAML::Node c = m.take("clutch");
  if (c) {
    const std::string v = c.IsScalar() ? c.Scalar() : "";
    if (v == "open") {
      seg.clutch = ClutchRequest::kOpen;
    } else if (v == "lock") {
      seg.clutch = ClutchRequest::kLock;
    } else {
      double t = -1.0;
      try {
        t = c.IsScalar() ? c.as<double>() : -1.0;
      } catch (const YAML::Exception&) {
        t = -1.0;
      }
      if (!(t >= 0.0 && t <= 3000.0))
        ctx.error(c.Mark(), "expected 'open', 'lock' or a torque request in N*m (0..3000) for '" +
                                m.where() + ".clutch'");
      seg.clutch = ClutchRequest::kTorque;
      seg.clutch_nm = std::max(0.0, t);
    }
  }
  const YAML::Node g = m.take("gear");
  if (g) {
    const std::string v = g.IsScalar() ? g.Scalar() : "";
    if (v == "auto")
      seg.gear = 0;
    else if (v == "neutral")
      seg.gear = -1;
    else if (v.size() == 1 && v[0] >= '1' && v[0] <= '8')
      seg.gear = v[0] - '0';
    else
      ctx.error(g.Mark(), "expected 'auto', 'neutral' or a gear 1..8 for '" + m.where() + ".gear'");
  }
  m.finish();
  s.segments.push_back(seg);
}

}  // namespace

ScenarioLoad load_scenario_text(const std::string& text_in, const std::string& path) {
  ScenarioLoad out;
  out.scenario.path = path;
  Ctx ctx{path, &out.errors};
  const YAML::Node root = config::yaml::parse(text_in, ctx);
  if (!root.IsDefined()) return out;
  if (!root || !root.IsMap()) {
    ctx.error(root ? root.Mark() : YAML::Mark::null_mark(),
              "expected a mapping at the top of the scenario");
    return out;
  }
  Scenario& s = out.scenario;
  Map top(ctx, root, "scenario");
  if (auto n = text(top, "name"))
    s.name = *n;
  else
    ctx.error(top.mark(), "expected 'name' in the scenario");
  if (auto d = text(top, "description")) s.description = *d;
  if (auto r = number(top, "repeat", 1, 10000)) {
    s.repeat = static_cast<int>(*r);
    if (*r != std::floor(*r))
      ctx.error(root["repeat"].Mark(), "expected a whole number for 'repeat'");
  }
  if (auto d = number(top, "max_duration_s", 1.0, 86400.0)) s.max_duration_s = *d;
  if (const YAML::Node n = top.take("initial")) {
    Map m(ctx, n, "initial");
    if (auto v = number(m, "speed_mps", 0.0, 50.0)) s.initial_speed_mps = *v;
    if (auto g = number(m, "gear", 1, 8)) s.initial_gear = static_cast<int>(*g);
    if (auto t = number(m, "clutch_temp_c", -30.0, 200.0)) s.initial_clutch_temp_c = *t;
    m.finish();
  }
  if (const YAML::Node n = top.take("road")) {
    Map m(ctx, n, "road");
    if (auto v = number(m, "grade_pct", -30.0, 30.0)) s.grade_pct = *v;
    if (auto v = number(m, "mu", 0.05, 1.5)) s.mu = *v;
    m.finish();
  }
  if (const YAML::Node n = top.take("sensors")) {
    Map m(ctx, n, "sensors");
    if (auto v = number(m, "cam_drift_v", -1.0, 1.0)) s.cam_drift_v = *v;
    if (auto v = number(m, "cam_drift_start_s", 0.0, 1e6)) s.cam_drift_start_s = *v;
    if (auto v = number(m, "cam_drift_ramp_s", 1e-3, 1e6)) s.cam_drift_ramp_s = *v;
    m.finish();
  }
  if (const YAML::Node n = top.take("plant")) {
    Map m(ctx, n, "plant");
    s.wear_per_engagement_um = number(m, "wear_per_engagement_um", 0.0, 100.0);
    s.home_at_start = flag(m, "home_at_start");
    m.finish();
  }
  const YAML::Node segs = top.take("segments");
  if (!segs || !segs.IsSequence() || segs.size() == 0) {
    ctx.error(segs ? segs.Mark() : top.mark(), "expected a non-empty list 'segments'");
  } else {
    for (std::size_t i = 0; i < segs.size(); ++i) read_segment(ctx, segs[i], i, s);
  }
  if (const YAML::Node ev = top.take("events")) {
    if (!ev.IsSequence()) {
      ctx.error(ev.Mark(), "expected a list for 'events'");
    } else {
      for (std::size_t i = 0; i < ev.size(); ++i) {
        Map m(ctx, ev[i], "events[" + std::to_string(i) + "]");
        Event e;
        e.line = ev[i].Mark().line + 1;
        if (auto t = number(m, "at_s", 0.0, 1e6))
          e.at_s = *t;
        else
          ctx.error(ev[i].Mark(), "expected 'at_s' in " + m.where());
        if (auto w = text(m, "pothole")) {
          static const char* names[] = {"fl", "fr", "rl", "rr"};
          const auto it = std::find(std::begin(names), std::end(names), *w);
          if (it == std::end(names))
            ctx.error(ev[i]["pothole"].Mark(), "expected fl, fr, rl or rr for 'pothole'");
          else
            e.pothole = static_cast<Wheel>(it - std::begin(names));
        } else {
          ctx.error(ev[i].Mark(), "expected 'pothole: fl|fr|rl|rr' in " + m.where());
        }
        m.finish();
        s.events.push_back(e);
      }
    }
  }
  top.finish();
  return out;
}

ScenarioLoad load_scenario(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    ScenarioLoad out;
    out.errors.push_back({path, 0, 0, "cannot read the scenario file"});
    return out;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  return load_scenario_text(ss.str(), path);
}

}  // namespace tcestd::sim
