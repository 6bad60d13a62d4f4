// `tcestd state show`: the learned-state file as a person reads it, or as JSON.
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "state_subcommands.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/state_json.hpp"
#include "tcestd/estimators/friction/adaptive_table.hpp"
#include "tcestd/estimators/touchpoint/actuator_model.hpp"

namespace tcestd::daemon::state_cli {
namespace {

std::string utc(std::int64_t unix_ns) {
  const std::time_t t = static_cast<std::time_t>(unix_ns / 1000000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::int64_t now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// "3 d 4 h", "2 h 5 min", "42 s", "in the future" for a clock set back.
std::string age(std::int64_t then_ns, std::int64_t now) {
  const std::int64_t s = (now - then_ns) / 1000000000;
  if (s < 0) return "in the future (clock?)";
  char b[48];
  if (s < 120)
    std::snprintf(b, sizeof b, "%lld s ago", static_cast<long long>(s));
  else if (s < 7200)
    std::snprintf(b, sizeof b, "%lld min ago", static_cast<long long>(s / 60));
  else if (s < 2 * 86400)
    std::snprintf(b, sizeof b, "%lld h %lld min ago", static_cast<long long>(s / 3600),
                  static_cast<long long>(s % 3600 / 60));
  else
    std::snprintf(b, sizeof b, "%lld d %lld h ago", static_cast<long long>(s / 86400),
                  static_cast<long long>(s % 86400 / 3600));
  return b;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// SD of each node's value: sigma_e^2 (R^{-1})_kk, as the table's query at a node (6.11).
std::vector<double> node_sd(const est::AdaptiveTableState& t) {
  std::vector<double> sd(t.node_count, std::nan(""));
  for (std::size_t k = 0; k < t.node_count; ++k) {
    std::array<double, est::kMaxTableNodes> e{}, z{};
    e[k] = 1.0;
    if (!est::AdaptiveTable::solve_tridiagonal(t.node_count, t.r_diag.data(), t.r_off.data(),
                                               e.data(), z.data()))
      break;
    sd[k] = std::sqrt(t.residual_var * std::max(z[k], 0.0));
  }
  return sd;
}

// Noise part of the touchpoint's SD in N m, as AdaptiveTouchpoint::step computes it.
double touchpoint_noise_sd_nm(const est::AdaptiveTouchpoint::LearnedState& a) {
  const double v =
      a.gain > 0.0 && a.gain < 2.0 ? a.resid_var * a.gain / (2.0 - a.gain) : a.resid_var;
  return std::sqrt(v);
}

// x_ct and its SD from theta through the configuration's actuator model (2.16), with the
// prior's share (decay x the bound range / sqrt 12) as the estimator adds it.
struct Touchpoint {
  bool known = false;
  double x_ct_m = 0.0, sd_m = 0.0;
};
Touchpoint touchpoint_in_metres(const est::AdaptiveTouchpoint::LearnedState& a,
                                const config::Config* c) {
  Touchpoint t;
  if (c == nullptr) return t;
  const est::TouchpointParams& tp = c->pipeline.touchpoint;
  const est::ActuatorModel m(tp.actuator);
  const double d_lo = m.d_from_touchpoint(tp.touchpoint_max_m);
  const double d_hi = m.d_from_touchpoint(tp.touchpoint_min_m);
  const double prior = (d_hi - d_lo) / std::sqrt(12.0) * a.decay;
  const double noise = touchpoint_noise_sd_nm(a);
  t.known = true;
  t.x_ct_m = m.touchpoint_from_d(std::clamp(a.theta_nm, d_lo, d_hi));
  t.sd_m = std::sqrt(noise * noise + prior * prior) / m.d_per_touchpoint_nm_per_m();
  return t;
}

std::string provenance_line(const LearnedStateFile& f, std::int64_t now) {
  if (f.version < 5)
    return "not recorded (schema " + std::to_string(f.version) +
           " files do not say what wrote them)";
  const LearnedStateProvenance& p = f.provenance;
  const std::string version(p.tcestd_version.data(), strnlen(p.tcestd_version.data(), 16));
  std::string s = std::string("tcestd ") + state_writer_name(p.writer) + ", version " +
                  (version.empty() ? "unknown" : version) + ", configuration sha256 " +
                  hex_string(p.config_sha256.data(), 32);
  s += "\n          learned up to " +
       (p.learned_until_unix_ns > 0
            ? utc(p.learned_until_unix_ns) + " (" + age(p.learned_until_unix_ns, now) + ")"
            : std::string("an unknown time"));
  return s;
}

void print_text(const std::string& path, const ReadState& r, const config::Config* c) {
  const LearnedStateFile& f = r.d.file;
  const est::PipelineLearnedState& s = f.state;
  const std::int64_t now = now_ns();
  const std::int64_t mtime = r.mtime_ns;
  std::printf("file      %s\n", path.c_str());
  std::printf("          %zu bytes, written %s (%s)\n", r.bytes.size(), utc(mtime).c_str(),
              age(mtime, now).c_str());
  std::printf("schema    %u, sequence %llu (saves since the file was first written)\n", f.version,
              static_cast<unsigned long long>(f.sequence));
  std::printf("identity  vehicle %016llx, node axis %016llx",
              static_cast<unsigned long long>(f.id.vehicle),
              static_cast<unsigned long long>(f.id.axis));
  if (c) {
    const LearnedStateIdentity own =
        learned_state_identity(c->vehicle_name, c->pipeline.friction.table);
    std::printf(own.vehicle == f.id.vehicle && own.axis == f.id.axis
                    ? " (those of %s)\n"
                    : " (NOT those of %s: the daemon moves this file aside)\n",
                c->path.c_str());
  } else {
    std::printf("\n");
  }
  std::printf("written by %s\n", provenance_line(f, now).c_str());
  if (!s.has_touchpoint) {
    std::printf(
        "touchpoint cleared (tcestd state reset): the schemes start from the configuration\n");
  } else {
    const auto& a = s.touchpoint;
    std::printf("touchpoint adaptive (2.24): theta %s N·m, sigma %s N·m from the residual",
                num(a.theta_nm).c_str(), num(touchpoint_noise_sd_nm(a)).c_str());
    std::printf(", prior share left %s, gain %s, %u updates, %s\n", num(a.decay).c_str(),
                num(a.gain).c_str(), a.samples, a.valid ? "converged" : "not converged yet");
    const Touchpoint t = touchpoint_in_metres(a, c);
    if (t.known)
      std::printf("          x_ct %.4f mm, sigma %.4f mm (with the prior's share; %s's actuator)\n",
                  t.x_ct_m * 1e3, t.sd_m * 1e3, c->path.c_str());
    else
      std::printf(
          "          x_ct and its sigma in mm: give -c CONFIG (the actuator model, 2.16)\n");
    if (s.has_backstepping) {
      const auto& b = s.backstepping;
      std::printf(
          "          backstepping (3.13): theta %s N·m, P %s, prior share left %s, %u "
          "samples, %s\n",
          num(b.theta_nm).c_str(), num(b.p_cov).c_str(), num(b.prior_gain).c_str(), b.samples,
          b.valid ? "converged" : "not converged yet");
    } else {
      std::printf("          backstepping: none in the file (starts from its prior)\n");
    }
  }
  if (!s.has_table) {
    std::printf("table     cleared (tcestd state reset): starts from the configuration; axis");
    for (std::size_t k = 0; k < s.table.node_count; ++k)
      std::printf(" %s", num(s.table.nodes_rpm[k]).c_str());
    std::printf(" rpm\n");
  } else {
    const est::AdaptiveTableState& t = s.table;
    const std::vector<double> sd = node_sd(t);
    std::printf(
        "table     mu_c over slip (6.4), %zu nodes, %llu updates, %llu engagements, "
        "residual SD %s\n",
        t.node_count, static_cast<unsigned long long>(t.updates),
        static_cast<unsigned long long>(s.engagements), num(std::sqrt(t.residual_var)).c_str());
    std::printf("          %10s %10s %10s %8s\n", "slip rpm", "mu", "sigma", "samples");
    for (std::size_t k = 0; k < t.node_count; ++k)
      std::printf("          %10s %10.5f %10.5f %8u\n", num(t.nodes_rpm[k]).c_str(), t.theta[k],
                  sd[k], t.counts[k]);
  }
  if (std::isnan(s.fusion_mean_square_nm2))
    std::printf("torque    none (%s): the fusion starts from its prior\n",
                f.version < 2 ? "schema 1 has no m" : "cleared by tcestd state reset");
  else
    std::printf("torque    fused (F.2): m %s N²·m², RMS disagreement %s N·m\n",
                num(s.fusion_mean_square_nm2).c_str(),
                num(std::sqrt(s.fusion_mean_square_nm2)).c_str());
}

std::string json_num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

void print_json(const std::string& path, const ReadState& r, const config::Config* c) {
  const LearnedStateFile& f = r.d.file;
  const est::PipelineLearnedState& s = f.state;
  const std::int64_t now = now_ns();
  const std::int64_t mtime = r.mtime_ns;
  std::string o = "{\n";
  o += "  \"path\": " + json_string(path) + ",\n";
  o += "  \"bytes\": " + std::to_string(r.bytes.size()) + ",\n";
  o += "  \"written_utc\": \"" + utc(mtime) + "\",\n";
  o += "  \"written_age_s\": " + std::to_string((now - mtime) / 1000000000) + ",\n";
  const std::int64_t learned = f.version >= 5 ? f.provenance.learned_until_unix_ns : 0;
  o += "  \"learned_until_utc\": " +
       (learned > 0 ? "\"" + utc(learned) + "\"" : std::string("null")) + ",\n";
  o += "  \"learned_age_s\": " +
       (learned > 0 ? std::to_string((now - learned) / 1000000000) : std::string("null")) + ",\n";
  o += "  \"sigma\": {\n";
  if (s.has_touchpoint) {
    const Touchpoint t = touchpoint_in_metres(s.touchpoint, c);
    o += "    \"touchpoint_theta_residual_nm\": " + json_num(touchpoint_noise_sd_nm(s.touchpoint)) +
         ",\n";
    o += "    \"touchpoint_x_ct_m\": " + (t.known ? json_num(t.x_ct_m) : "null") + ",\n";
    o += "    \"touchpoint_x_ct_sd_m\": " + (t.known ? json_num(t.sd_m) : "null") + ",\n";
  } else {
    o += "    \"touchpoint_theta_residual_nm\": null,\n    \"touchpoint_x_ct_m\": null,\n"
         "    \"touchpoint_x_ct_sd_m\": null,\n";
  }
  if (s.has_table) {
    const std::vector<double> sd = node_sd(s.table);
    o += "    \"table_mu\": [";
    for (std::size_t k = 0; k < sd.size(); ++k) o += (k ? ", " : "") + json_num(sd[k]);
    o += "],\n";
  } else {
    o += "    \"table_mu\": null,\n";
  }
  o += "    \"torque_fusion_rms_nm\": " +
       (std::isnan(s.fusion_mean_square_nm2) ? std::string("null")
                                             : json_num(std::sqrt(s.fusion_mean_square_nm2))) +
       "\n  },\n";
  std::string doc, why;
  if (learned_state_to_json(f, doc, why)) {
    doc.pop_back();  // its newline
    std::string indented;
    for (const char ch : doc) {
      indented += ch;
      if (ch == '\n') indented += "  ";
    }
    o += "  \"state\": " + indented + "\n}\n";
  } else {
    o += "  \"state\": null,\n  \"state_error\": " + json_string(why) + "\n}\n";
  }
  std::fputs(o.c_str(), stdout);
}

}  // namespace

int cmd_show(const Args& a, const char* text) {
  const std::string path = target(a, 0);
  if (path.empty()) return usage(text, "state show needs FILE or --instance NAME");
  if (a.files.size() > (a.instance.empty() ? 1u : 0u))
    return usage(text, "state show takes one file");
  config::Config cfg;
  const config::Config* c = nullptr;
  if (!a.config.empty()) {
    config::LoadResult res = config::load_config(a.config);
    for (const auto& e : res.errors) log::located(log::Level::kError, e.to_string());
    if (!res.ok()) return kUsage;
    cfg = std::move(res.config);
    c = &cfg;
  }
  const ReadState r = read_state(path);
  if (!r.ok) {
    log::error("{}", r.why);
    return kFailed;
  }
  if (a.json)
    print_json(path, r, c);
  else
    print_text(path, r, c);
  return kOk;
}

}  // namespace tcestd::daemon::state_cli
