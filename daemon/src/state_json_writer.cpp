// Writing a learned-state file as JSON (state_json.hpp).
#include <charconv>
#include <cmath>
#include <cstdio>

#include "tcestd/daemon/state_json.hpp"
#include "tcestd/estimators/friction/adaptive_table.hpp"

namespace tcestd::daemon {

std::string hex_string(const std::uint8_t* b, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t k = 0; k < n; ++k) {
    s += digits[b[k] >> 4];
    s += digits[b[k] & 15];
  }
  return s;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += static_cast<char>(ch);
    } else if (ch < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", ch);
      out += b;
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

namespace {

std::string hex64(std::uint64_t v) {
  std::uint8_t b[8];
  for (int k = 0; k < 8; ++k) b[k] = static_cast<std::uint8_t>(v >> (8 * (7 - k)));
  return hex_string(b, 8);
}

class Writer {
 public:
  bool ok = true;
  std::string why;
  std::string out;

  std::string num(double d, const char* name) {
    if (!std::isfinite(d)) {
      if (ok) why = std::string(name) + " is not finite: JSON has no number for it";
      ok = false;
      return "null";
    }
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, d);  // the shortest that reads back
    return std::string(b, r.ptr);
  }
  template <typename T>
  static std::string integer(T v) {
    return std::to_string(v);
  }
  std::string doubles(const double* v, std::size_t n, const char* name) {
    std::string s = "[";
    for (std::size_t k = 0; k < n; ++k) s += (k ? ", " : "") + num(v[k], name);
    return s + "]";
  }
};

}  // namespace

bool learned_state_to_json(const LearnedStateFile& f, std::string& out, std::string& why) {
  Writer w;
  const est::PipelineLearnedState& s = f.state;
  const est::AdaptiveTableState& t = s.table;
  const std::size_t n = t.node_count;
  std::string& o = w.out;
  o += "{\n";
  o += "  \"format\": \"tcestd learned state\",\n";
  o += "  \"format_version\": " + std::to_string(kStateJsonVersion) + ",\n";
  o += "  \"schema\": " + std::to_string(f.version) + ",\n";
  o += "  \"sequence\": " + std::to_string(f.sequence) + ",\n";
  o += "  \"vehicle_identity\": \"" + hex64(f.id.vehicle) + "\",\n";
  o += "  \"axis_identity\": \"" + hex64(f.id.axis) + "\",\n";
  if (f.version >= 5) {
    const LearnedStateProvenance& p = f.provenance;
    o += "  \"provenance\": {\n";
    o += std::string("    \"writer\": \"") + state_writer_name(p.writer) + "\",\n";
    o += "    \"learned_until_unix_ns\": " + std::to_string(p.learned_until_unix_ns) + ",\n";
    o += "    \"config_sha256\": \"" + hex_string(p.config_sha256.data(), 32) + "\",\n";
    o += "    \"tcestd_version\": " +
         json_string(std::string(p.tcestd_version.data(),
                                 strnlen(p.tcestd_version.data(), p.tcestd_version.size()))) +
         "\n";
    o += "  },\n";
  } else {
    o += "  \"provenance\": null,\n";
  }
  o += "  \"axis_rpm\": " + w.doubles(t.nodes_rpm.data(), n, "axis_rpm") + ",\n";
  if (s.has_touchpoint) {
    const auto& a = s.touchpoint;
    o += "  \"touchpoint\": {\n";
    o += "    \"adaptive\": {\"theta_nm\": " + w.num(a.theta_nm, "touchpoint.adaptive.theta_nm") +
         ", \"resid_var_nm2\": " + w.num(a.resid_var, "touchpoint.adaptive.resid_var_nm2") +
         ", \"decay\": " + w.num(a.decay, "touchpoint.adaptive.decay") +
         ", \"gain\": " + w.num(a.gain, "touchpoint.adaptive.gain") +
         ", \"samples\": " + std::to_string(a.samples) +
         ", \"valid\": " + (a.valid ? "true" : "false") + "},\n";
    if (s.has_backstepping) {
      const auto& b = s.backstepping;
      o += "    \"backstepping\": {\"theta_nm\": " +
           w.num(b.theta_nm, "touchpoint.backstepping.theta_nm") +
           ", \"p_cov\": " + w.num(b.p_cov, "touchpoint.backstepping.p_cov") +
           ", \"prior_gain\": " + w.num(b.prior_gain, "touchpoint.backstepping.prior_gain") +
           ", \"last_a\": " + w.num(b.last_a, "touchpoint.backstepping.last_a") +
           ",\n      \"coef_sum\": " +
           w.doubles(b.coef_sum.data(), 5, "touchpoint.backstepping.coef_sum") +
           ",\n      \"resid_cov\": " +
           w.doubles(b.resid_cov.data(), 5, "touchpoint.backstepping.resid_cov") +
           ",\n      \"samples\": " + std::to_string(b.samples) +
           ", \"valid\": " + (b.valid ? "true" : "false") + "}\n";
    } else {
      o += "    \"backstepping\": null\n";
    }
    o += "  },\n";
  } else {
    o += "  \"touchpoint\": null,\n";
  }
  if (s.has_table) {
    std::string counts = "[";
    for (std::size_t k = 0; k < n; ++k) counts += (k ? ", " : "") + std::to_string(t.counts[k]);
    counts += "]";
    o += "  \"table\": {\n";
    o += "    \"mu\": " + w.doubles(t.theta.data(), n, "table.mu") + ",\n";
    o += "    \"r_diag\": " + w.doubles(t.r_diag.data(), n, "table.r_diag") + ",\n";
    o += "    \"r_off\": " + w.doubles(t.r_off.data(), n, "table.r_off") + ",\n";
    o += "    \"counts\": " + counts + ",\n";
    o += "    \"residual_var\": " + w.num(t.residual_var, "table.residual_var") + ",\n";
    o += "    \"updates\": " + std::to_string(t.updates) + ",\n";
    o += "    \"engagements\": " + std::to_string(s.engagements) + "\n";
    o += "  },\n";
  } else {
    o += "  \"table\": null,\n";
  }
  if (std::isnan(s.fusion_mean_square_nm2))
    o += "  \"torque\": null\n";
  else
    o += "  \"torque\": {\"fusion_mean_square_nm2\": " +
         w.num(s.fusion_mean_square_nm2, "torque.fusion_mean_square_nm2") + "}\n";
  o += "}\n";
  if (!w.ok) {
    why = w.why;
    return false;
  }
  // What is exported must import to the same bytes, or it is not exported.
  LearnedStateFile back;
  std::string err;
  if (!learned_state_from_json(o, "export", back, err)) {
    why = "the state does not pass the import's checks (" + err + ")";
    return false;
  }
  if (encode_learned_state_file(back) != encode_learned_state_file(f)) {
    why =
        "the state would not import to the same bytes (a value outside what the layout "
        "names, e.g. backstepping values in a file that says it has none)";
    return false;
  }
  out = std::move(o);
  return true;
}

}  // namespace tcestd::daemon
